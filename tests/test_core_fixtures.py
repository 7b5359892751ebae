"""The per-tick laws reproduce the golden data of tests/data/core_fixtures.npz
(analysis/record_core_fixtures.py: every tick of 2 s of trot and of bound,
recorded from closed-loop runs): the leg controller's torques, swing targets
and memory, the contact detector's state, the state estimator's estimate,
filter state and covariance on the seeded noisy sensors, and the footstep
planner's footholds; and a 2 s trot on ground truth reproduces its states.

Each stateful law is replayed from its state when the window opened, on the
recorded inputs, so an error anywhere in it shows at the tick it first
matters and in every tick after."""

from pathlib import Path

import numpy as np
import pytest
from cheetah3.diagrams import SCENARIOS_DIR
from cheetah3.diagrams.runner import build_diagram, run_diagram
from cheetah3.diagrams.scenario import load_scenario

from cheetah3 import _core
from cheetah3.controller.footstep_planner import FootstepPlanner
from cheetah3.controller.leg_controller import initial_leg_state, leg_control_law
from cheetah3.controller_config import ControllerConfig
from cheetah3.core_structs import core_struct
from cheetah3.gait.gait_table import gait_by_name
from cheetah3.robot.leg_kinematics import LegKinematics
from cheetah3.robot.robot_description import GRAVITY
from cheetah3.robot.robot_state import ROBOT_STATE_SIZE
from cheetah3.signals import GaitTimingVector, LegStateVector

FIXTURE = np.load(Path(__file__).parent / "data" / "core_fixtures.npz")
SCENARIOS = ["trot", "bound"]
TOLERANCE = 1e-9  # the same arithmetic, up to the order of floating-point operations


# The recorded `leg_schedule` (30 per tick): the layout of the gait clock's
# output of that name when the fixture was recorded (the clock now publishes
# the gait's timing alone, GaitTimingVector, from which each tick's schedule
# follows).
RECORDED_SCHEDULE = {
    "contact": slice(0, 4),
    "phase": slice(4, 8),
    "stance_duration": slice(8, 12),
    "swing_duration": slice(12, 16),
    "time_to_touchdown": slice(16, 20),
    "swing_height": 20,
    "foothold_offsets": slice(21, 29),
    "horizontal_fraction": 29,
}


def _data(scenario: str, key: str) -> np.ndarray:
    return FIXTURE[f"{scenario}/{key}"]


def _schedule(scenario: str, field: str) -> np.ndarray:
    return _data(scenario, "leg_schedule")[:, RECORDED_SCHEDULE[field]]


def _recorded_gait_timing(scenario: str) -> tuple[np.ndarray, np.ndarray]:
    """The GaitTimingVector of the gait that ran through the recorded window:
    the scenario's gait, from the cycle start (on the 1 ms grid) whose
    schedule is the recorded one at every tick but its event ticks; and
    those ticks (a mask): where the recording's rounding counted an event's
    own instant (a touchdown, a lift-off) as the last tick of the phase
    before it, the core counts it as the new phase's first, the same every
    cycle (core/src/gait_schedule.cpp)."""
    gait = gait_by_name(scenario)
    period, offsets, duty_factors = gait.timing()
    times = _data(scenario, "time")
    recorded = np.hstack([_schedule(scenario, name) for name in ("contact", "phase", "time_to_touchdown")])
    at_event = np.any(np.isclose(_schedule(scenario, "phase"), 0.0) | np.isclose(_schedule(scenario, "phase"), 1.0), 1)

    def differing(start: float) -> np.ndarray:
        schedule = [np.concatenate(_core.gait_leg_state(period, offsets, duty_factors, t - start)) for t in times]
        return ~np.all(np.isclose(schedule, recorded, rtol=0, atol=1e-12), axis=1)

    starts = [
        (start, differing(start))
        for start in np.round(np.arange(0.0, times[0] + 1e-9, 0.001), 6)
        if not differing(start)[~at_event].any()
    ]
    start, events = starts[0]  # the earliest (one a whole cycle later schedules alike)
    timing = GaitTimingVector.of(period=period, offsets=offsets, duty_factors=duty_factors, cycle_start=start)
    timing.set_foothold_offsets(_data(scenario, "leg_schedule")[0, RECORDED_SCHEDULE["foothold_offsets"]])
    return timing.value(), events


@pytest.mark.parametrize("scenario", SCENARIOS)
def test_leg_controller_reproduces_every_tick(scenario, description):
    law = leg_control_law(description, load_scenario(SCENARIOS_DIR / f"{scenario}.yaml").controller)
    memory = _data(scenario, "leg_controller/initial_memory").copy()
    targets = _data(scenario, "leg_controller/initial_swing_targets").copy()
    schedule = {name: _data(scenario, "leg_schedule")[:, part] for name, part in RECORDED_SCHEDULE.items()}
    contact = _data(scenario, "leg_controller/contact")
    torques, memories, swing_targets = [], [], []
    for tick, robot_state in enumerate(_data(scenario, "robot_state")):
        torques.append(
            law.update(
                robot_state,
                schedule["contact"][tick],
                schedule["phase"][tick],
                schedule["stance_duration"][tick],
                schedule["swing_duration"][tick],
                schedule["swing_height"][tick],
                schedule["horizontal_fraction"][tick],
                _data(scenario, "leg_controller/foot_forces")[tick],
                _data(scenario, "leg_controller/footholds")[tick],
                contact[tick],
                memory,
                targets,
            )
        )
        memories.append(memory.copy())
        swing_targets.append(targets.copy())
    torques = np.array(torques)
    np.testing.assert_allclose(torques, _data(scenario, "leg_controller/torques"), rtol=0, atol=TOLERANCE * 1e3)
    np.testing.assert_allclose(memories, _data(scenario, "leg_controller/memory"), rtol=0, atol=TOLERANCE)
    np.testing.assert_allclose(swing_targets, _data(scenario, "leg_controller/swing_targets"), rtol=0, atol=TOLERANCE)
    # the window holds swings and stances of every leg, and torques well away from zero
    assert contact.min(axis=0).max() == 0.0 and contact.max(axis=0).min() == 1.0
    assert np.abs(torques).max() > 50.0


@pytest.mark.parametrize("scenario", SCENARIOS)
def test_contact_detector_reproduces_every_tick(scenario, description):
    config = ControllerConfig()
    detector = _core.ContactDetector(
        LegKinematics(description).core,
        core_struct(config.contact_detection),
        description.foot_radius,
        config.leg_control_period,
        GRAVITY,
    )
    velocity = slice(27, 39)  # the detector's copy of the joint speeds, not in the fixture
    state = _data(scenario, "contact_detector/initial_state").copy()
    states = []
    for tick, robot_state in enumerate(_data(scenario, "robot_state")):
        detector.update(
            state,
            robot_state,
            _schedule(scenario, "contact")[tick],
            _schedule(scenario, "phase")[tick],
            _schedule(scenario, "stance_duration")[tick],
            _data(scenario, "contact_detector/joint_torques")[tick],
        )
        states.append(state.copy())
    states = np.array(states)
    np.testing.assert_allclose(
        np.delete(states, velocity, axis=1), _data(scenario, "contact_detector/state"), rtol=0, atol=TOLERANCE
    )
    # the window has feet landing and lifting off, loaded and not
    contact = states[:, 0:4]
    assert contact.min(axis=0).max() == 0.0 and contact.max(axis=0).min() == 1.0


@pytest.mark.parametrize("scenario", SCENARIOS)
def test_state_estimator_reproduces_every_tick(scenario, description):
    config = ControllerConfig()
    estimator = _core.StateEstimator(
        LegKinematics(description).core,
        description.foot_radius,
        config.leg_control_period,
        core_struct(config.estimator),
        GRAVITY,
    )
    state = _data(scenario, "state_estimator/initial_state").copy()
    phase = _schedule(scenario, "phase")
    contact = _data(scenario, "state_estimator/detected_contact")
    states = []
    legs = LegStateVector(initial_leg_state())
    published = np.zeros(ROBOT_STATE_SIZE)
    for tick, imu in enumerate(_data(scenario, "state_estimator/imu")):
        legs.set_contact(contact[tick])
        legs.set_phase(phase[tick])
        encoders = _data(scenario, "state_estimator/joint_encoders")[tick]
        estimator.update(state, published, imu, encoders, legs.value())
        np.testing.assert_array_equal(published, state[:ROBOT_STATE_SIZE])
        states.append(state.copy())
    states = np.array(states)
    estimate = states[:, :37]
    filter_size = 18
    x = states[:, 37 : 37 + filter_size]
    covariance = states[:, 37 + filter_size : 37 + filter_size + filter_size**2].reshape(-1, filter_size, filter_size)
    np.testing.assert_allclose(estimate[:-1], _data(scenario, "robot_state")[1:], rtol=0, atol=TOLERANCE)
    np.testing.assert_allclose(
        estimate[-1], _data(scenario, "state_estimator/last_robot_state"), rtol=0, atol=TOLERANCE
    )
    np.testing.assert_allclose(x, _data(scenario, "state_estimator/filter_state"), rtol=0, atol=TOLERANCE)
    np.testing.assert_allclose(
        np.diagonal(covariance, axis1=1, axis2=2), _data(scenario, "state_estimator/covariance_diagonal"), rtol=1e-9
    )
    np.testing.assert_array_equal(states[:, -2:], _data(scenario, "state_estimator/counters"))


@pytest.mark.parametrize("scenario", SCENARIOS)
def test_footstep_planner_reproduces_every_tick(scenario, description):
    config = load_scenario(SCENARIOS_DIR / f"{scenario}.yaml").controller
    system = FootstepPlanner(description, config.swing)
    context = system.CreateDefaultContext()
    port = system.GetOutputPort("footholds")
    legs = LegStateVector(initial_leg_state())
    inputs = {
        "robot_state": _data(scenario, "robot_state"),
        "command": _data(scenario, "footstep_planner/command"),
    }
    timing, event_ticks = _recorded_gait_timing(scenario)
    system.GetInputPort("gait_timing").FixValue(context, timing)
    footholds = []
    for tick, t in enumerate(_data(scenario, "time")):
        context.SetTime(t)
        for name, values in inputs.items():
            system.GetInputPort(name).FixValue(context, values[tick])
        legs.set_ground_plane(_data(scenario, "footstep_planner/ground_plane")[tick])
        system.GetInputPort("leg_state").FixValue(context, legs.value())
        footholds.append(port.Eval(context).copy())
    # every tick but the few event ticks the recording counted to the phase before
    assert event_ticks.sum() <= 0.01 * len(event_ticks)
    recorded = _data(scenario, "footstep_planner/footholds")
    np.testing.assert_allclose(np.array(footholds)[~event_ticks], recorded[~event_ticks], rtol=0, atol=TOLERANCE)


def test_ground_truth_trot_reproduces_its_states():
    """2 s of trot on ground truth, the whole closed loop: the states agree
    with the recorded ones to 1e-6."""
    scenario = load_scenario(SCENARIOS_DIR / "trot.yaml")
    scenario.duration = 2.0
    scenario.state_source = "ground_truth"
    run = run_diagram(build_diagram(scenario), stop_on_fall=False)
    np.testing.assert_array_equal(run.times, FIXTURE["ground_truth_trot/times"])
    np.testing.assert_allclose(run.robot_states, FIXTURE["ground_truth_trot/robot_states"], rtol=0, atol=1e-6)
    assert run.robot_states[-1, 4] > 0.3  # it trotted forward


def _cases(kind: str, field: str) -> np.ndarray:
    return FIXTURE[f"cases/{kind}/{field}"]


def test_footsteps_far_off_the_hips_match_the_recorded_cases():
    from cheetah3.legs.footstep_planner import footstep_targets

    swing = ControllerConfig().swing
    inputs, hips, timing = _cases("footstep", "inputs"), _cases("footstep", "hips"), _cases("footstep", "timing")

    def plan(max_offset):
        targets = []
        for row, hip, times in zip(inputs, hips, timing):
            position, yaw, velocity, command, yaw_rate, ground = row[0:3], row[3], row[4:7], row[7:9], row[9], row[10]
            targets.append(
                footstep_targets(
                    position,
                    yaw,
                    velocity,
                    command,
                    yaw_rate,
                    hip,
                    times[:4],
                    times[4:],
                    swing.velocity_feedback_gain,
                    max_offset,
                    ground,
                )
            )
        return np.array(targets)

    recorded = _cases("footstep", "targets")
    np.testing.assert_allclose(plan(swing.max_footstep_offset), recorded, rtol=0, atol=TOLERANCE)
    # the cases reach the offset clamp: without it, most footholds land elsewhere
    unclamped = plan(np.inf)
    assert np.mean(np.abs(unclamped - recorded).max(axis=(1, 2)) > 1e-3) > 0.5


def test_kinematics_across_the_legs_range_match_the_recorded_cases(kinematics):
    fields = (
        "foot_positions",
        "foot_velocities",
        "jacobians",
        "operational_space_inertias",
        "bias_accelerations",
        "coriolis_gravity",
        "foot_angular_velocities",
    )
    q, qd, gravity = _cases("kinematics", "q"), _cases("kinematics", "qd"), _cases("kinematics", "gravity")
    for index in range(len(q)):
        legs = kinematics.evaluate(q[index], qd[index], gravity[index])
        for field in fields:
            recorded = _cases("kinematics", field)[index]
            scale = max(1.0, np.abs(recorded).max())
            np.testing.assert_allclose(getattr(legs, field), recorded, rtol=0, atol=TOLERANCE * scale, err_msg=field)


def test_actuator_model_matches_the_recorded_cases(description):
    from cheetah3.robot.actuator_model import ActuatorConfig, delivered_torques, torque_limits

    for index, voltage in enumerate(_cases("actuator", "voltage")[:, 0]):
        config = ActuatorConfig(voltage=float(voltage))
        commanded, speeds = _cases("actuator", "commanded")[index], _cases("actuator", "speeds")[index]
        delivered = delivered_torques(config, commanded, speeds)
        lower, upper = torque_limits(config, speeds, description.effort_limits)
        np.testing.assert_allclose(delivered, _cases("actuator", "delivered")[index], rtol=0, atol=TOLERANCE)
        np.testing.assert_allclose(lower, _cases("actuator", "lower")[index], rtol=0, atol=TOLERANCE)
        np.testing.assert_allclose(upper, _cases("actuator", "upper")[index], rtol=0, atol=TOLERANCE)
    # the cases reach past the knee of the torque-speed curve at both voltages
    assert np.mean(np.abs(_cases("actuator", "delivered")) < np.abs(_cases("actuator", "commanded")) - 1) > 0.3
