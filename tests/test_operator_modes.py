"""The operator modes of a robot: the state machine alone, and a first
stand-up on the emulated robot from lying folded to trotting and back."""

import logging

import numpy as np
import pytest

from cheetah3.hardware.operator_modes import (
    ModeState,
    OperatorModeConfig,
    OperatorModes,
    lying_posture,
    smooth_step,
)
from cheetah3.hardware.safety_supervisor import JointMeasurements, SupervisorState
from cheetah3.operator_mode import OperatorMode
from cheetah3.robot.robot_state import RobotState


@pytest.fixture
def machine(description):
    return OperatorModes(description, OperatorModeConfig(stand_up_duration=1.0))


def measured(positions):
    positions = np.asarray(positions, dtype=float)
    return JointMeasurements(positions, np.zeros(12), np.zeros(12), np.zeros(12))


def test_the_smooth_step_starts_and_ends_at_rest():
    assert smooth_step(0.0) == 0.0 and smooth_step(1.0) == 1.0 and smooth_step(0.5) == pytest.approx(0.5)
    assert smooth_step(-1.0) == 0.0 and smooth_step(2.0) == 1.0
    h = 1e-6
    for end in (0.0 + h, 1.0 - h):  # zero slope at both ends
        assert abs(smooth_step(end + h) - smooth_step(end - h)) / (2 * h) < 1e-4


def test_the_lying_posture_folds_the_knees_inside_their_limit_with_the_feet_down(description):
    joints, height = lying_posture(description, fold_margin=0.1)
    assert joints[2::3] == pytest.approx(description.joint_upper_limits[2::3] - 0.1)
    assert 0.1 < height < 0.25
    np.testing.assert_allclose(joints, description.standing_joint_positions(height))


def test_passive_is_limp_and_stand_up_interpolates_on_the_motors_pd(machine, description):
    lying, _ = lying_posture(description)
    state = ModeState(OperatorMode.PASSIVE)
    passive, state = machine.commands(state, 0.0, np.full(12, 30.0), measured(lying))
    assert not passive.kp.any() and not passive.kd.any() and not passive.torque.any()
    state = machine.request(state, OperatorMode.STAND_UP, 1.0)
    assert state.mode == OperatorMode.STAND_UP
    start, state = machine.commands(state, 1.0, np.zeros(12), measured(lying))
    np.testing.assert_allclose(start.position, lying)
    assert np.all(start.kp == 300.0) and np.all(start.kd == 6.0) and not start.torque.any()
    halfway, state = machine.commands(state, 1.5, np.zeros(12), measured(lying))
    np.testing.assert_allclose(halfway.position, (lying + machine.standing) / 2)
    assert not state.stood_up
    done, state = machine.commands(state, 2.0, np.zeros(12), measured(machine.standing))
    np.testing.assert_allclose(done.position, machine.standing)
    assert state.stood_up
    # the machine keeps nothing: the state it was given, given again, gives the same
    again, _ = machine.commands(state, 2.0, np.zeros(12), measured(machine.standing))
    np.testing.assert_array_equal(again.position, done.position)


def test_requests_the_machine_cannot_take_are_refused_with_one_line(machine, description, caplog):
    lying, _ = lying_posture(description)
    state = ModeState(OperatorMode.PASSIVE)
    with caplog.at_level(logging.WARNING, logger="cheetah3.modes"):
        assert machine.request(state, OperatorMode.LOCOMOTION, 0.0) is state  # from passive
        state = machine.request(state, OperatorMode.STAND_UP, 0.0)
        _, state = machine.commands(state, 0.0, np.zeros(12), measured(lying))
        assert machine.request(state, OperatorMode.LOCOMOTION, 0.5) is state  # still standing up
    assert state.mode == OperatorMode.STAND_UP
    assert [record.getMessage() for record in caplog.records] == [
        "operator mode locomotion refused in mode passive",
        "operator mode locomotion refused before the stand-up has finished",
    ]
    _, state = machine.commands(state, 1.0, np.zeros(12), measured(machine.standing))
    state = machine.request(state, OperatorMode.LOCOMOTION, 1.0)
    assert state.mode == OperatorMode.LOCOMOTION
    torques = np.arange(12.0)
    walking, state = machine.commands(state, 1.1, torques, measured(machine.standing))
    np.testing.assert_allclose(walking.torque, torques)
    assert not walking.kp.any() and not walking.kd.any()


def test_lie_down_folds_the_legs_then_goes_limp_and_damped_stop_is_the_end(machine, description):
    lying, _ = lying_posture(description)
    state = machine.request(ModeState(OperatorMode.PASSIVE), OperatorMode.STAND_UP, 0.0)
    _, state = machine.commands(state, 0.0, np.zeros(12), measured(lying))
    _, state = machine.commands(state, 1.0, np.zeros(12), measured(machine.standing))
    state = machine.request(state, OperatorMode.LIE_DOWN, 1.0)
    assert state.mode == OperatorMode.LIE_DOWN
    _, state = machine.commands(state, 1.0, np.zeros(12), measured(machine.standing))
    down, state = machine.commands(state, 2.0, np.zeros(12), measured(lying))
    np.testing.assert_allclose(down.position, lying)
    assert state.mode == OperatorMode.PASSIVE
    state = machine.request(state, OperatorMode.DAMPED_STOP, 2.5)
    assert machine.request(state, OperatorMode.STAND_UP, 3.0) is state
    assert state.mode == OperatorMode.DAMPED_STOP


@pytest.mark.realtime  # the hardware loop paces itself by the wall clock
def test_a_first_stand_up_on_the_emulated_robot():
    """hardware_stand_up.yaml in emulation: lying folded and limp, up on the
    motors' PD, handed to the MPC, trotting at 0.5 m/s, down again, and the
    damped stop; on the emulated robot's ground truth."""
    from cheetah3.diagrams import SCENARIOS_DIR
    from cheetah3.diagrams.metrics import compute_metrics
    from cheetah3.diagrams.runner import build_diagram, run_diagram
    from cheetah3.diagrams.scenario import load_scenario

    scenario = load_scenario(SCENARIOS_DIR / "hardware_stand_up.yaml")
    diagram = build_diagram(scenario, hardware=True, emulate=True)
    run = run_diagram(diagram)
    heights = np.array([RobotState.from_vector(x).position[2] for x in run.robot_states])

    def height_at(t):
        return heights[np.searchsorted(run.times, t)]

    assert height_at(0.4) < 0.2  # lying
    assert height_at(2.4) > 0.38  # stood up on the motors' PD
    assert height_at(3.4) == pytest.approx(0.45, abs=0.02)  # standing on the MPC
    metrics = compute_metrics(scenario, run)
    assert not metrics["fell"]
    trot = next(segment for segment in metrics["segments"] if segment["command"]["vx"] == 0.5)
    assert trot["mean_vx"] == pytest.approx(0.5, rel=0.15)
    assert height_at(12.9) < 0.2  # down again
    assert run.hardware["supervisor_state"] == SupervisorState.STOPPED.value
    assert run.hardware["supervisor_fault"] is None
    assert run.hardware["operator_mode"] == OperatorMode.DAMPED_STOP.value
    assert not any(motor.motor_mode for board in diagram.station.rig.boards for motor in board.motors.values())
