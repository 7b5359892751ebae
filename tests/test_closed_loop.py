"""Closed-loop runs of the shipped scenarios: the robot really stands and
trots (tracking, distance, orientation, not fallen)."""

import numpy as np
import pytest

from cheetah3.diagrams import SCENARIOS_DIR
from cheetah3.diagrams.metrics import compute_metrics
from cheetah3.diagrams.runner import build_diagram, run_diagram
from cheetah3.diagrams.scenario import load_scenario
from cheetah3.signals import MpcPlanVector, MpcSolveRecordVector

pytestmark = pytest.mark.closed_loop


def _run(name, duration=None, **controller_overrides):
    scenario = load_scenario(SCENARIOS_DIR / f"{name}.yaml")
    if duration is not None:
        scenario.duration = duration
    for key, value in controller_overrides.items():
        setattr(scenario.controller.mpc, key, value)
    run = run_diagram(build_diagram(scenario))
    return compute_metrics(scenario, run), run


@pytest.fixture(scope="module")
def stand():
    return _run("stand")


@pytest.fixture(scope="module")
def trot():
    return _run("trot")


def test_stand_holds_height_and_level(stand):
    metrics, run = stand
    assert not metrics["fell"] and metrics["duration"] == pytest.approx(10.0)
    heights = run.robot_states[:, 6]
    assert np.max(np.abs(heights[run.times > 1.0] - 0.45)) < 0.01
    assert np.degrees(metrics["max_abs_roll"]) < 1.0
    assert np.degrees(metrics["max_abs_pitch"]) < 1.0
    assert np.linalg.norm(metrics["final_position"][:2]) < 0.02  # no creeping away
    assert metrics["rms_height_error"] < 0.005
    assert metrics["segments"][0]["mean_height"] == pytest.approx(0.45, abs=0.005)


def test_trot_tracks_every_segment(trot):
    metrics, _ = trot
    assert not metrics["fell"] and metrics["duration"] == pytest.approx(20.0)
    forward, sideways, turning = metrics["segments"][1:]
    assert forward["mean_vx"] == pytest.approx(1.0, abs=0.1)
    assert abs(forward["mean_vy"]) < 0.1
    assert sideways["mean_vy"] == pytest.approx(0.5, abs=0.05)
    assert abs(sideways["mean_vx"]) < 0.05
    assert turning["mean_yaw_rate"] == pytest.approx(np.pi / 2, abs=0.157)
    assert np.hypot(turning["mean_vx"], turning["mean_vy"]) < 0.1
    # 7 s at about 1 m/s, then 6 s at 0.5 m/s sideways
    assert 6.5 < metrics["final_position"][0] < 8.0
    assert 2.5 < metrics["final_position"][1] < 3.5
    assert np.degrees(max(metrics["max_abs_roll"], metrics["max_abs_pitch"])) < 10.0
    assert metrics["mpc_failures"] == 0


def test_short_trot_with_clarabel():
    metrics, _ = _run("trot", duration=4.0, solver="clarabel")
    assert not metrics["fell"]
    assert metrics["segments"][1]["mean_vx"] == pytest.approx(1.0, abs=0.1)


def test_the_first_plan_is_made_on_the_first_estimate():
    """At Initialize() the estimator's (unrestricted) initialisation runs
    before the MPC's: its first plan is made on the robot's estimated
    start, standing, and carries its weight."""
    from cheetah3.diagrams.runner import start_simulator

    simulation = build_diagram(load_scenario(SCENARIOS_DIR / "stand.yaml"))
    context = start_simulator(simulation).get_mutable_context()
    estimator = simulation.estimator
    estimate = estimator.get_output_port().Eval(estimator.GetMyContextFromRoot(context))
    assert estimate[6] == pytest.approx(0.45, abs=0.005)  # the body's height from the legs
    mpc = simulation.controller.mpc
    mpc_context = mpc.GetMyContextFromRoot(context)
    record = MpcSolveRecordVector(mpc.GetOutputPort("solve_record").Eval(mpc_context))
    assert record.updates() == 1 and record.time() == 0.0
    plan = MpcPlanVector(mpc.GetOutputPort("plan").Eval(mpc_context)).forces().reshape(-1, 4, 3)
    assert plan[0, :, 2].sum() == pytest.approx(simulation.controller.body.mass * 9.81, rel=0.05)
