"""What the MPC plans on besides the robot's state, from the compiled core
(core/src/reference_trajectory.cpp, core/src/footstep_placement.cpp) against
their Python transcriptions (tests/planning_targets_oracle.py) on seeded
random cases: the same values to the bit on level ground (the controller's
runs there are the ones the numpy laws made), within an ulp of the pitch on
a slope (numpy's arctan and the C library's differ there in the last bit)."""

import numpy as np
import pytest

from cheetah3 import _core
from cheetah3.controller.footstep_planner import FootstepPlanner
from cheetah3.controller_config import SwingConfig
from cheetah3.legs.footstep_planner import footstep_targets
from cheetah3.mpc.reference_trajectory import reference_trajectory
from cheetah3.robot.robot_state import LINEAR_VELOCITY, POSITION, QUATERNION, ROBOT_STATE_SIZE, yaw_from_quaternion
from cheetah3.signals import GaitTimingVector, LegStateVector, OperatorCommandVector
from tests import planning_targets_oracle as oracle

CASES = 500


def _reference_case(rng, sloped: bool) -> tuple:
    x0 = rng.normal(size=13)
    command = OperatorCommandVector(rng.normal(size=4))
    ground = {
        "ground_height": rng.normal(0.0, 0.1),
        "com_height_offset": rng.normal(0.0, 0.05),
        "ground_slope": tuple(rng.normal(0.0, 0.3, 2)) if sloped else (0.0, 0.0),
        "yaw_rate_correction": rng.normal(0.0, 0.2),
    }
    return x0, command, rng.uniform(0.01, 0.05), int(rng.integers(1, 21)), ground


@pytest.mark.parametrize("sloped", [False, True])
def test_the_cores_reference_is_the_transcriptions(sloped):
    rng = np.random.default_rng(7 + sloped)
    for _ in range(CASES):
        x0, command, dt, horizon, ground = _reference_case(rng, sloped)
        core = reference_trajectory(x0, command, dt, horizon, **ground)
        expected = oracle.reference_trajectory(x0, command, dt, horizon, **ground)
        assert core.shape == (horizon, 13)
        if sloped:
            np.testing.assert_allclose(core, expected, rtol=0.0, atol=1e-15)
        else:
            np.testing.assert_array_equal(core, expected)


def test_a_reference_of_no_steps_is_refused_in_one_line():
    x0, command, dt, _, ground = _reference_case(np.random.default_rng(1), sloped=False)
    with pytest.raises(ValueError, match="the horizon must be at least one step"):
        reference_trajectory(x0, command, dt, 0, **ground)


def test_the_cores_footholds_are_the_transcriptions():
    rng = np.random.default_rng(11)
    for _ in range(CASES):
        arguments = (
            rng.normal(size=3),  # body position
            rng.uniform(-4.0, 4.0),  # yaw
            rng.normal(size=3),  # body velocity
            rng.normal(size=2),  # commanded velocity
            rng.normal(),  # commanded yaw rate
            rng.normal(0.0, 0.3, (4, 3)),  # hips
            rng.uniform(0.0, 0.3, 4),  # time to touchdown
            rng.uniform(0.05, 0.3, 4),  # stance durations
            rng.uniform(0.0, 0.1),  # k
            rng.uniform(0.02, 0.3),  # the clamp
            rng.normal(),  # ground height
        )
        np.testing.assert_array_equal(footstep_targets(*arguments), oracle.footstep_targets(*arguments))


def test_footholds_of_a_wrong_sized_argument_are_refused_naming_it():
    good = (np.zeros(3), 0.0, np.zeros(3), np.zeros(2), 0.0, np.zeros((4, 3)), np.zeros(4), np.ones(4), 0.03, 0.1)
    with pytest.raises(ValueError, match="hip_positions"):
        footstep_targets(*good[:5], np.zeros((3, 3)), *good[6:])


def test_the_footstep_planners_footholds_are_its_inputs_through_the_transcription(description):
    """FootstepPlanner's output (the core's FootholdsOfInstant: one call a
    plan) against eq. 33's transcription on the same instant: the yaw from
    the robot state's quaternion, each leg's time to touchdown at the gait's
    time, the hips moved by the gait's foothold offsets, the targets put on
    the leg state's ground plane a foot's height above it; to the bit."""
    config = SwingConfig(stance_width=0.3)
    planner = FootstepPlanner(description, config)
    context = planner.CreateDefaultContext()
    output = planner.GetOutputPort("footholds")
    hips = description.leg_plane_origins.copy()
    hips[:, 1] = np.sign(hips[:, 1]) * 0.15
    foot_height = description.foot_radius - config.touchdown_depth
    rng = np.random.default_rng(13)
    for _ in range(200):
        state = rng.normal(size=ROBOT_STATE_SIZE)
        state[QUATERNION] /= np.linalg.norm(state[QUATERNION])
        command = rng.normal(size=OperatorCommandVector.size())
        timing = GaitTimingVector.of(
            cycle_start=rng.uniform(0.0, 2.0),
            period=rng.uniform(0.2, 0.6),
            offsets=rng.uniform(0.0, 1.0, 4),
            duty_factors=rng.uniform(0.2, 1.0, 4),
            foothold_offsets=rng.normal(0.0, 0.05, 8),
        )
        legs = LegStateVector.of(ground_plane=rng.normal(0.0, 0.2, 3))
        t = float(rng.uniform(2.0, 4.0))
        for port, value in zip(
            ("robot_state", "command", "gait_timing", "leg_state"), (state, command, timing.value(), legs.value())
        ):
            planner.GetInputPort(port).FixValue(context, value)
        context.SetTime(t)
        period, duty = timing.period(), timing.duty_factors()
        _, _, time_to_touchdown = _core.gait_leg_state(period, timing.offsets(), duty, t - timing.cycle_start())
        moved = hips.copy()
        moved[:, :2] += timing.foothold_offsets().reshape(4, 2)
        expected = oracle.footstep_targets(
            state[POSITION],
            yaw_from_quaternion(state[QUATERNION]),
            state[LINEAR_VELOCITY],
            command[:2],
            command[2],
            moved,
            time_to_touchdown,
            duty * period,
            config.velocity_feedback_gain,
            config.max_footstep_offset,
            0.0,
        )
        a, b, c = legs.ground_plane()
        expected[:, 2] = a + b * expected[:, 0] + c * expected[:, 1] + foot_height
        np.testing.assert_array_equal(output.Eval(context), expected.ravel())
