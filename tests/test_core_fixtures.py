"""The per-tick laws reproduce the golden data of tests/data/core_fixtures.npz
(analysis/record_core_fixtures.py, which replays them and re-records the
fixture when a law changes on purpose: `make fixtures`): every tick of 2 s
of trot and of bound, recorded from closed-loop runs: the leg controller's
torques, swing targets and memory, the contact detector's state, the state
estimator's estimate, filter state and covariance on the seeded noisy
sensors, and the footstep planner's footholds; seeded cases of the footstep
clamp, the kinematics and the actuator model; and a 2 s trot on ground truth
reproduces its states.

Each stateful law is replayed from its state when the window opened, on the
recorded inputs, so an error anywhere in it shows at the tick it first
matters and in every tick after."""

import contextlib
import io
import re

import numpy as np
import pytest

from analysis import record_core_fixtures
from analysis.record_core_fixtures import (
    FIXTURE,
    SCENARIOS,
    replay_actuator_cases,
    replay_contact_detector,
    replay_footstep_cases,
    replay_kinematics_cases,
    replay_leg_controller,
    replay_state_estimator,
)

TOLERANCE = 1e-9  # the same arithmetic, up to the order of floating-point operations


@pytest.fixture
def fixture(core_fixtures):
    return core_fixtures


def assert_reproduces(fixture, replayed: dict, atol: float = TOLERANCE) -> None:
    for key, value in replayed.items():
        np.testing.assert_allclose(value, fixture[key], rtol=0, atol=atol, err_msg=key)


# the dear replays (the footstep planner's system, tick by tick, and the
# search for the recorded gait's timing it runs under; the closed loop),
# kept from the script's run for the tests that hold them to the fixture
KEPT = ("replay_footstep_planner", "recorded_gait_timing", "record_ground_truth_trot")


@pytest.fixture(scope="module")
def check():
    """analysis/record_core_fixtures.py --check, its own command line, run
    once: its exit status, what it printed, whether the fixture file stayed
    as it was, and the outputs of the KEPT replays it ran (by function and
    scenario), as replay_all ran them (the laws on the estimator's replayed
    estimates)."""
    kept = {}

    def keeping(name, replay):
        def run(*args):
            outputs = replay(*args)
            kept[(name, *args[1:2])] = dict(outputs) if isinstance(outputs, dict) else outputs
            return outputs

        return run

    before = FIXTURE.read_bytes()
    with pytest.MonkeyPatch.context() as patch, contextlib.redirect_stdout(io.StringIO()) as printed:
        for name in KEPT:
            patch.setattr(record_core_fixtures, name, keeping(name, getattr(record_core_fixtures, name)))
        status = record_core_fixtures.main(["--check"])
    return {"status": status, "printed": printed.getvalue(), "unchanged": FIXTURE.read_bytes() == before, **kept}


@pytest.mark.closed_loop
def test_the_script_checks_the_fixture_against_the_current_code_and_writes_nothing(check):
    """--check replays every law and the closed loop: nothing moved beyond
    what the tests below allow (here, on this build, nothing at all; the
    order of floating-point operations elsewhere may move an array by
    rounding, which it names with its largest change)."""
    assert check["status"] == 0 and check["unchanged"]
    lines = check["printed"].splitlines()
    if lines != ["nothing moved: the fixture is what the current code computes"]:
        changes = [re.fullmatch(r"(\S+): moved by up to (\S+) \(.*\)", line) for line in lines]
        assert all(changes), lines  # no array new or reshaped
        assert max(float(change[2]) for change in changes) < 1e-6, lines
    replayed = {key for key in check if isinstance(key, tuple)}
    laws = {(name, scenario) for name in ("replay_footstep_planner", "recorded_gait_timing") for scenario in SCENARIOS}
    assert replayed == laws | {("record_ground_truth_trot",)}


@pytest.mark.parametrize("scenario", SCENARIOS)
def test_leg_controller_reproduces_every_tick(fixture, scenario, description):
    replayed = replay_leg_controller(fixture, scenario, description)
    torques = replayed.pop(f"{scenario}/leg_controller/torques")
    np.testing.assert_allclose(torques, fixture[f"{scenario}/leg_controller/torques"], rtol=0, atol=TOLERANCE * 1e3)
    assert_reproduces(fixture, replayed)
    # the window holds swings and stances of every leg, and torques well away from zero
    contact = fixture[f"{scenario}/leg_controller/contact"]
    assert contact.min(axis=0).max() == 0.0 and contact.max(axis=0).min() == 1.0
    assert np.abs(torques).max() > 50.0


@pytest.mark.parametrize("scenario", SCENARIOS)
def test_contact_detector_reproduces_every_tick(fixture, scenario, description):
    replayed = replay_contact_detector(fixture, scenario, description)
    assert_reproduces(fixture, replayed)
    # the window has feet landing and lifting off, loaded and not
    contact = replayed[f"{scenario}/contact_detector/state"][:, 0:4]
    assert contact.min(axis=0).max() == 0.0 and contact.max(axis=0).min() == 1.0


@pytest.mark.parametrize("scenario", SCENARIOS)
def test_state_estimator_reproduces_every_tick(fixture, scenario, description):
    replayed = replay_state_estimator(fixture, scenario, description)
    covariance = replayed.pop(f"{scenario}/state_estimator/covariance_diagonal")
    np.testing.assert_allclose(covariance, fixture[f"{scenario}/state_estimator/covariance_diagonal"], rtol=1e-9)
    counters = replayed.pop(f"{scenario}/state_estimator/counters")
    np.testing.assert_array_equal(counters, fixture[f"{scenario}/state_estimator/counters"])
    assert_reproduces(fixture, replayed)


@pytest.mark.closed_loop  # its replay is the script's check's (with the closed loop)
@pytest.mark.parametrize("scenario", SCENARIOS)
def test_footstep_planner_reproduces_every_tick(fixture, scenario, check):
    (footholds,) = check[("replay_footstep_planner", scenario)].values()
    # every tick but the few event ticks the recording counted to the phase before
    _, event_ticks = check[("recorded_gait_timing", scenario)]
    assert event_ticks.sum() <= 0.01 * len(event_ticks)
    recorded = fixture[f"{scenario}/footstep_planner/footholds"]
    np.testing.assert_allclose(footholds[~event_ticks], recorded[~event_ticks], rtol=0, atol=TOLERANCE)


@pytest.mark.closed_loop
def test_ground_truth_trot_reproduces_its_states(fixture, check):
    """2 s of trot on ground truth, the whole closed loop (record_ground_truth_trot,
    run by the script's check): the states agree with the recorded ones to 1e-6."""
    recorded = check[("record_ground_truth_trot",)]
    np.testing.assert_array_equal(recorded["ground_truth_trot/times"], fixture["ground_truth_trot/times"])
    assert_reproduces(fixture, {"ground_truth_trot/robot_states": recorded["ground_truth_trot/robot_states"]}, 1e-6)
    assert recorded["ground_truth_trot/robot_states"][-1, 4] > 0.3  # it trotted forward


def test_footsteps_far_off_the_hips_match_the_recorded_cases(fixture):
    replayed = replay_footstep_cases(fixture)
    assert_reproduces(fixture, replayed)
    # the cases reach the offset clamp: without it, most footholds land elsewhere
    (unclamped,) = replay_footstep_cases(fixture, max_offset=np.inf).values()
    recorded = fixture["cases/footstep/targets"]
    assert np.mean(np.abs(unclamped - recorded).max(axis=(1, 2)) > 1e-3) > 0.5


def test_kinematics_across_the_legs_range_match_the_recorded_cases(fixture, kinematics):
    # each case to 1e-9 of its own largest entry
    for key, value in replay_kinematics_cases(fixture, kinematics).items():
        for index in range(len(value)):
            scale = max(1.0, np.abs(fixture[key][index]).max())
            np.testing.assert_allclose(value[index], fixture[key][index], rtol=0, atol=TOLERANCE * scale, err_msg=key)


def test_actuator_model_matches_the_recorded_cases(fixture, description):
    assert_reproduces(fixture, replay_actuator_cases(fixture, description))
    # the cases reach past the knee of the torque-speed curve at both voltages
    delivered, commanded = fixture["cases/actuator/delivered"], fixture["cases/actuator/commanded"]
    assert np.mean(np.abs(delivered) < np.abs(commanded) - 1) > 0.3
