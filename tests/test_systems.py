"""Every controller LeafSystem exercised through a context with fixed inputs."""

import numpy as np
import pytest
from pydrake.multibody.tree import BodyIndex

from cheetah3.controller_config import ControllerConfig, MpcConfig
from cheetah3.gait.gait_table import GAITS, GaitTable, gait_by_name
from cheetah3.robot.robot_state import ROBOT_STATE_SIZE
from cheetah3.systems import gait_clock
from cheetah3.systems.body_wrench_schedule import BodyWrench, BodyWrenchSchedule
from cheetah3.systems.convex_mpc import ConvexMpc
from cheetah3.systems.footstep_planner import FootstepPlanner
from cheetah3.systems.gait_clock import GaitClock
from cheetah3.systems.leg_controller import LegController
from cheetah3.systems.operator_command import (
    DEFAULT_BODY_HEIGHT,
    CommandRateLimits,
    CommandSegment,
    OperatorCommandSource,
)
from cheetah3.systems.reference import ReferenceTrajectory


def apply_discrete_update(system, context):
    """Runs the system's periodic discrete update once and stores the result."""
    context.SetDiscreteState(system.EvalUniquePeriodicDiscreteUpdate(context).Clone())


def standing_state(description, height=0.45, velocity=(0.0, 0.0, 0.0)):
    x = np.zeros(ROBOT_STATE_SIZE)
    x[0] = 1.0
    x[4:7] = [0.0, 0.0, height]
    x[7:19] = description.standing_joint_positions(height)
    x[22:25] = velocity
    return x


def test_operator_command_source_ramps_and_switches_gait():
    source = OperatorCommandSource(
        [CommandSegment(0.0, "stand"), CommandSegment(1.0, "trot", vx=1.0)], initial_body_height=0.45
    )
    context = source.CreateDefaultContext()
    context.SetTime(0.5)
    np.testing.assert_allclose(source.GetOutputPort("command").Eval(context), [0, 0, 0, 0.45])
    assert [gait.name for gait in source.gaits] == ["stand", "trot"]
    assert source.GetOutputPort("gait_index").Eval(context)[0] == 0
    context.SetTime(1.25)  # 2 m/s^2 for 0.25 s
    np.testing.assert_allclose(source.GetOutputPort("command").Eval(context), [0.5, 0, 0, 0.45])
    assert source.GetOutputPort("gait_index").Eval(context)[0] == 1 and source.gait_at(1.25).name == "trot"
    context.SetTime(3.0)
    np.testing.assert_allclose(source.GetOutputPort("command").Eval(context), [1.0, 0, 0, 0.45])
    with pytest.raises(ValueError, match="increasing order"):
        OperatorCommandSource([CommandSegment(2.0), CommandSegment(1.0)])
    with pytest.raises(ValueError, match="unknown gait"):
        OperatorCommandSource([CommandSegment(0.0, "moonwalk")])


def test_a_gait_tables_body_height_is_held_where_a_segment_names_none(monkeypatch):
    monkeypatch.setitem(GAITS, "low_trot", GaitTable("low_trot", 0.33, [0, 0.5, 0.5, 0], [0.5] * 4, body_height=0.4))
    schedule = [
        CommandSegment(0.0, "stand"),
        CommandSegment(1.0, "low_trot"),
        CommandSegment(2.0, "low_trot", body_height=0.5),
    ]
    assert [segment.commanded_body_height() for segment in schedule] == [DEFAULT_BODY_HEIGHT, 0.4, 0.5]
    source = OperatorCommandSource(schedule, CommandRateLimits(height_rate=0.2))
    context = source.CreateDefaultContext()
    for time, height in [(0.5, DEFAULT_BODY_HEIGHT), (1.1, DEFAULT_BODY_HEIGHT - 0.02), (1.9, 0.4), (2.5, 0.5)]:
        context.SetTime(time)
        assert source.GetOutputPort("command").Eval(context)[3] == pytest.approx(height)


def test_gait_clock_outputs():
    high_trot = GaitTable("high", 0.33, [0, 0.5, 0.5, 0], [0.5] * 4, 0.2, swing_horizontal_fraction=0.9)
    clock = GaitClock(
        [gait_by_name("trot"), high_trot],
        10,
        None,
        default_swing_height=0.1,
        period=0.001,
        default_horizontal_fraction=0.75,
    )
    context = clock.CreateDefaultContext()
    clock.GetInputPort("gait_index").FixValue(context, [0])
    assert clock.GetOutputPort("mpc_dt").Eval(context)[0] == pytest.approx(0.033)
    context.SetTime(0.2)
    schedule = clock.GetOutputPort("leg_schedule").Eval(context)
    np.testing.assert_array_equal(schedule[gait_clock.CONTACT], [0, 1, 1, 0])
    assert schedule[gait_clock.SWING_HEIGHT] == 0.1
    assert schedule[gait_clock.SWING_HORIZONTAL_FRACTION] == 0.75
    np.testing.assert_allclose(schedule[gait_clock.SWING_DURATION], 0.165)
    contacts = clock.GetOutputPort("contact_schedule").Eval(context).reshape(10, 4)
    np.testing.assert_array_equal(contacts[0], [0, 1, 1, 0])
    context.SetDiscreteState([1, 0.0])  # as after a switch to the high trot
    high_schedule = clock.GetOutputPort("leg_schedule").Eval(context)
    assert high_schedule[gait_clock.SWING_HEIGHT] == 0.2
    assert high_schedule[gait_clock.SWING_HORIZONTAL_FRACTION] == 0.9
    clock.GetInputPort("gait_index").FixValue(context, [2])
    with pytest.raises(ValueError, match="gait_index 2"):
        clock.GetOutputPort("contact_schedule").Eval(context)


def test_gait_clock_switches_at_the_end_of_a_cycle():
    trot, bound = gait_by_name("trot"), gait_by_name("bound")
    clock = GaitClock([trot, bound], 10, 0.033, default_swing_height=0.1, period=0.001)
    assert clock.GetOutputPort("mpc_dt").Eval(clock.CreateDefaultContext())[0] == 0.033
    context = clock.CreateDefaultContext()
    clock.GetInputPort("gait_index").FixValue(context, [1])  # bound requested during a trot
    context.SetTime(0.2)
    apply_discrete_update(clock, context)
    assert clock.GetOutputPort("active_gait").Eval(context)[0] == 0  # mid-cycle: still trotting
    schedule = clock.GetOutputPort("contact_schedule").Eval(context).reshape(10, 4)
    np.testing.assert_array_equal(schedule[0], trot.contact_state(0.2165))
    # steps after the cycle ends at 0.33 s already follow the bound from its start
    np.testing.assert_array_equal(schedule[4], bound.contact_state(0.2 + 4.5 * 0.033 - 0.33))
    context.SetTime(0.33)
    apply_discrete_update(clock, context)
    assert list(clock.GetOutputPort("active_gait").Eval(context)) == [1, pytest.approx(0.33)]
    context.SetTime(0.34)
    np.testing.assert_array_equal(clock.GetOutputPort("leg_schedule").Eval(context)[:4], bound.contact_state(0.01))


def test_reference_trajectory_system(lumped_body, description):
    system = ReferenceTrajectory(lumped_body, horizon=10)
    context = system.CreateDefaultContext()
    system.GetInputPort("mpc_dt").FixValue(context, [0.033])
    system.GetInputPort("robot_state").FixValue(context, standing_state(description))
    system.GetInputPort("command").FixValue(context, [1.0, 0.0, 0.5, 0.45])
    system.GetInputPort("ground_plane").FixValue(context, [0.0, 0.0, 0.0])
    reference = system.GetOutputPort("reference").Eval(context).reshape(10, 13)
    np.testing.assert_allclose(reference[:, 2], 0.5 * 0.033 * np.arange(1, 11))  # yaw integrates
    np.testing.assert_allclose(np.hypot(reference[:, 9], reference[:, 10]), 1.0)
    np.testing.assert_allclose(reference[:, 8], 0.5)
    assert reference[-1, 3] == pytest.approx(lumped_body.center_of_mass[0] + np.sum(0.033 * np.cos(reference[:, 2])))
    # on a stair 0.16 m up, the commanded height is above the stair
    level = reference[:, 5].copy()
    system.GetInputPort("ground_plane").FixValue(context, [0.16, 0.0, 0.0])
    np.testing.assert_allclose(system.GetOutputPort("reference").Eval(context).reshape(10, 13)[:, 5], level + 0.16)


def test_footstep_planner_system(description):
    system = FootstepPlanner(description, ControllerConfig().swing)
    context = system.CreateDefaultContext()
    system.GetInputPort("robot_state").FixValue(context, standing_state(description))
    system.GetInputPort("command").FixValue(context, [0.0, 0.0, 0.0, 0.45])
    schedule = np.zeros(gait_clock.LEG_SCHEDULE_SIZE)
    schedule[gait_clock.STANCE_DURATION] = 0.165
    system.GetInputPort("leg_schedule").FixValue(context, schedule)
    system.GetInputPort("ground_plane").FixValue(context, [0.0, 0.0, 0.0])
    footholds = system.GetOutputPort("footholds").Eval(context).reshape(4, 3)
    np.testing.assert_allclose(footholds[:, :2], description.hip_positions[:, :2])
    np.testing.assert_allclose(footholds[:, 2], description.foot_radius)
    # on a slope rising 0.2 m per m along x, the front feet land higher
    system.GetInputPort("ground_plane").FixValue(context, [0.0, 0.2, 0.0])
    sloped = system.GetOutputPort("footholds").Eval(context).reshape(4, 3)
    np.testing.assert_allclose(sloped[:, 2], description.foot_radius + 0.2 * footholds[:, 0])


def _fixed_mpc(description, lumped_body, solver="osqp"):
    config = MpcConfig(solver=solver)
    mpc = ConvexMpc(description, lumped_body, config, check_period=0.001)
    context = mpc.CreateDefaultContext()
    mpc.GetInputPort("mpc_dt").FixValue(context, [0.033])
    state = standing_state(description)
    reference = ReferenceTrajectory(lumped_body, config.horizon)
    reference_context = reference.CreateDefaultContext()
    reference.GetInputPort("mpc_dt").FixValue(reference_context, [0.033])
    reference.GetInputPort("robot_state").FixValue(reference_context, state)
    reference.GetInputPort("command").FixValue(reference_context, [0.0, 0.0, 0.0, 0.45])
    reference.GetInputPort("ground_plane").FixValue(reference_context, [0.0, 0.0, 0.0])
    mpc.GetInputPort("robot_state").FixValue(context, state)
    mpc.GetInputPort("reference").FixValue(context, reference.GetOutputPort("reference").Eval(reference_context))
    mpc.GetInputPort("contact_schedule").FixValue(context, np.ones(4 * config.horizon))
    mpc.GetInputPort("contact_surprise").FixValue(context, np.zeros(4))
    feet = np.array([[x, y, description.foot_radius] for x, y, _ in description.hip_positions])
    mpc.GetInputPort("footholds").FixValue(context, feet.ravel())
    return mpc, context


def test_convex_mpc_update_holds_the_weight(description, lumped_body):
    mpc, context = _fixed_mpc(description, lumped_body)
    apply_discrete_update(mpc, context)
    forces = mpc.GetOutputPort("foot_forces").Eval(context).reshape(4, 3)
    assert forces[:, 2].sum() == pytest.approx(lumped_body.mass * 9.81, rel=0.02)
    assert mpc.GetOutputPort("status").Eval(context)[0] == 0
    assert mpc.GetOutputPort("solve_time").Eval(context)[0] > 0
    assert mpc.GetOutputPort("force_plan").size() == 120
    assert len(mpc.records) == 1
    # the plan is held: later in the step the same forces come out
    context.SetTime(context.get_time() + 0.02)
    np.testing.assert_allclose(mpc.GetOutputPort("foot_forces").Eval(context).reshape(4, 3), forces)
    apply_discrete_update(mpc, context)
    assert len(mpc.records) == 1  # not due yet
    # a foot down early (a contact surprise) is planned for at once, once
    mpc.GetInputPort("contact_surprise").FixValue(context, [0.0, 1.0, 0.0, 0.0])
    apply_discrete_update(mpc, context)
    apply_discrete_update(mpc, context)
    assert len(mpc.records) == 2


def test_leg_controller_stance_and_swing(description, lumped_body):
    controller = LegController(description, ControllerConfig())
    context = controller.CreateDefaultContext()
    controller.GetInputPort("robot_state").FixValue(context, standing_state(description))
    schedule = np.zeros(gait_clock.LEG_SCHEDULE_SIZE)
    schedule[gait_clock.CONTACT] = [1, 0, 0, 1]
    schedule[gait_clock.PHASE] = [0.5, 0.5, 0.5, 0.5]
    schedule[gait_clock.SWING_DURATION] = 0.165
    schedule[gait_clock.STANCE_DURATION] = [0.165, 0.165, 0.165, 0.0]  # HL would be a raised leg
    schedule[gait_clock.SWING_HEIGHT] = 0.1
    schedule[gait_clock.SWING_HORIZONTAL_FRACTION] = 0.75
    controller.GetInputPort("leg_schedule").FixValue(context, schedule)
    controller.GetInputPort("contact").FixValue(context, schedule[gait_clock.CONTACT])
    forces = np.tile([0.0, 0.0, lumped_body.mass * 9.81 / 2], 4)
    controller.GetInputPort("foot_forces").FixValue(context, forces)
    feet = np.array([[x, y, description.foot_radius] for x, y, _ in description.hip_positions])
    controller.GetInputPort("footholds").FixValue(context, feet.ravel())
    apply_discrete_update(controller, context)
    torques = controller.GetOutputPort("joint_torques").Eval(context).reshape(4, 3)
    # stance knees push (about 233 N on a 0.43 m leg); swing legs lift the foot
    assert np.all(np.abs(torques[[0, 3], 2]) > 20.0)
    targets = controller.GetOutputPort("swing_targets").Eval(context).reshape(4, 3)
    np.testing.assert_allclose(targets[[1, 2], 2], description.foot_radius + 0.1, atol=1e-9)
    # HL is in stance now, so it pushes; raise it and it is held below its hip
    schedule[gait_clock.CONTACT] = [1, 0, 0, 0]
    controller.GetInputPort("leg_schedule").FixValue(context, schedule)
    controller.GetInputPort("contact").FixValue(context, schedule[gait_clock.CONTACT])
    apply_discrete_update(controller, context)
    raised = controller.GetOutputPort("swing_targets").Eval(context).reshape(4, 3)[3]
    np.testing.assert_allclose(raised, description.hip_positions[3] + [0.0, 0.0, 0.45 - 0.25], atol=1e-9)
    assert np.all(np.abs(torques) <= description.effort_limits.reshape(4, 3))


def test_leg_controller_late_and_early_touchdown(description, lumped_body):
    config = ControllerConfig()
    controller = LegController(description, config)
    context = controller.CreateDefaultContext()
    controller.GetInputPort("robot_state").FixValue(context, standing_state(description))
    schedule = np.zeros(gait_clock.LEG_SCHEDULE_SIZE)
    schedule[gait_clock.CONTACT] = [1, 0, 1, 0]
    schedule[gait_clock.PHASE] = 0.9
    schedule[gait_clock.SWING_DURATION] = 0.165
    schedule[gait_clock.STANCE_DURATION] = 0.165
    schedule[gait_clock.SWING_HEIGHT] = 0.1
    schedule[gait_clock.SWING_HORIZONTAL_FRACTION] = 0.75
    controller.GetInputPort("leg_schedule").FixValue(context, schedule)
    controller.GetInputPort("foot_forces").FixValue(context, np.zeros(12))
    feet = np.array([[x, y, description.foot_radius] for x, y, _ in description.hip_positions])
    controller.GetInputPort("footholds").FixValue(context, feet.ravel())
    controller.GetInputPort("contact").FixValue(context, [1, 0, 1, 0])
    apply_discrete_update(controller, context)
    before = controller.GetOutputPort("swing_targets").Eval(context).reshape(4, 3).copy()
    # FR is scheduled down but has not touched: its target keeps going down;
    # FL touched early: it is in stance, its target is where the foot is
    controller.GetInputPort("contact").FixValue(context, [0, 1, 1, 0])
    for _ in range(10):
        apply_discrete_update(controller, context)
    after = controller.GetOutputPort("swing_targets").Eval(context).reshape(4, 3)
    speed = config.contact_detection.late_touchdown_speed
    assert after[0, 2] == pytest.approx(before[0, 2] - 10 * 0.001 * speed)
    np.testing.assert_allclose(after[0, :2], before[0, :2])
    np.testing.assert_allclose(after[1], feet[1], atol=1e-6)  # standing: the foot is on the ground
    assert before[1, 2] > feet[1, 2] + 0.01  # it was in swing, above the ground


def test_body_wrench_schedule():
    kicker = BodyWrenchSchedule(BodyIndex(1), [BodyWrench(1.0, 0.1, np.array([0, 300.0, 0]), np.zeros(3))])
    context = kicker.CreateDefaultContext()
    context.SetTime(0.5)
    assert kicker.get_output_port().Eval(context) == []
    context.SetTime(1.05)
    (push,) = kicker.get_output_port().Eval(context)
    np.testing.assert_allclose(push.F_Bq_W.translational(), [0, 300.0, 0])


def test_yaw_from_quaternion_matches_the_rotation_matrix(rng):
    from cheetah3.robot.robot_state import roll_pitch_yaw, rotation_from_quaternion, yaw_from_quaternion

    for _ in range(20):
        quaternion = rng.normal(size=4)
        quaternion /= np.linalg.norm(quaternion)
        assert yaw_from_quaternion(quaternion) == pytest.approx(roll_pitch_yaw(rotation_from_quaternion(quaternion))[2])


def test_gait_foothold_offsets_move_the_footholds(description):
    three_legged = gait_by_name("three_legged")
    clock = GaitClock([three_legged], 10, None, default_swing_height=0.1, period=0.001)
    clock_context = clock.CreateDefaultContext()
    clock.GetInputPort("gait_index").FixValue(clock_context, [0])
    schedule = clock.GetOutputPort("leg_schedule").Eval(clock_context)
    np.testing.assert_allclose(schedule[gait_clock.FOOTHOLD_OFFSETS], three_legged.foothold_offsets)
    planner = FootstepPlanner(description, ControllerConfig().swing)
    context = planner.CreateDefaultContext()
    planner.GetInputPort("robot_state").FixValue(context, standing_state(description))
    planner.GetInputPort("command").FixValue(context, [0.0, 0.0, 0.0, 0.45])
    planner.GetInputPort("ground_plane").FixValue(context, [0.0, 0.0, 0.0])
    schedule[gait_clock.TIME_TO_TOUCHDOWN] = 0.0
    planner.GetInputPort("leg_schedule").FixValue(context, schedule)
    footholds = planner.GetOutputPort("footholds").Eval(context).reshape(4, 3)
    assert footholds[1, 1] == pytest.approx(description.hip_positions[1, 1] - 0.17)
    np.testing.assert_allclose(footholds[[0, 2, 3], :2], description.hip_positions[[0, 2, 3], :2])


def test_skew_products_are_cross_products(rng):
    from cheetah3.robot.robot_state import skew

    vector, rows = rng.normal(size=3), rng.normal(size=(4, 3))
    np.testing.assert_allclose(rows @ skew(vector).T, np.cross(vector, rows), atol=1e-15)
    np.testing.assert_allclose(skew(vector), -skew(vector).T)
