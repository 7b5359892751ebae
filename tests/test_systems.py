"""Every controller LeafSystem exercised through a context with fixed inputs."""

import numpy as np
import pytest
from pydrake.multibody.tree import BodyIndex
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder, LeafSystem, System

from cheetah3.controller.convex_mpc import ConvexMpc
from cheetah3.controller.footstep_planner import FootstepPlanner
from cheetah3.controller.gait_clock import ActiveGait, GaitClock, entry_phase
from cheetah3.controller.leg_controller import initial_leg_state
from cheetah3.controller.operator_command import (
    CommandRateLimits,
    CommandSegment,
    OperatorCommandSource,
)
from cheetah3.controller.reference import ReferenceTrajectory
from cheetah3.controller_config import ControllerConfig, MpcConfig
from cheetah3.gait.gait_table import GAITS, GaitTable, gait_by_name
from cheetah3.mpc.force_planner import SolveStatus
from cheetah3.signals import GaitTimingVector, LegStateVector, MpcPlanVector, MpcSolveRecordVector
from cheetah3.world.body_wrench_schedule import BodyWrench, BodyWrenchSchedule
from tests.conftest import (
    apply_discrete_update,
    leg_controller_on,
    loaded_torques,
    standing_state,
    trot_gait_timing,
    uniform_plan,
)


def legs_on_ground_plane(plane) -> np.ndarray:
    """The legs' state standing, on the ground plane (a, b, c)."""
    legs = LegStateVector(initial_leg_state())
    legs.set_ground_plane(plane)
    return legs.value()


def test_operator_command_source_ramps_and_switches_gait():
    source = OperatorCommandSource(
        [CommandSegment(0.0, "stand"), CommandSegment(1.0, "trot", vx=1.0)], 0.45, initial_body_height=0.45
    )
    context = source.CreateDefaultContext()
    context.SetTime(0.5)
    np.testing.assert_allclose(source.GetOutputPort("command").Eval(context), [0, 0, 0, 0.45])
    assert [gait.name for gait in source.gaits] == ["stand", "trot"]
    assert source.GetOutputPort("gait_index").Eval(context) == 0
    context.SetTime(1.25)  # 2 m/s^2 for 0.25 s
    np.testing.assert_allclose(source.GetOutputPort("command").Eval(context), [0.5, 0, 0, 0.45])
    assert source.GetOutputPort("gait_index").Eval(context) == 1
    context.SetTime(3.0)
    np.testing.assert_allclose(source.GetOutputPort("command").Eval(context), [1.0, 0, 0, 0.45])
    with pytest.raises(ValueError, match="increasing order"):
        OperatorCommandSource([CommandSegment(2.0), CommandSegment(1.0)], 0.45)
    with pytest.raises(ValueError, match="unknown gait"):
        OperatorCommandSource([CommandSegment(0.0, "moonwalk")], 0.45)


def test_a_gait_tables_body_height_is_held_where_a_segment_names_none(monkeypatch):
    monkeypatch.setitem(GAITS, "low_trot", GaitTable("low_trot", 0.33, [0, 0.5, 0.5, 0], [0.5] * 4, body_height=0.4))
    schedule = [
        CommandSegment(0.0, "stand"),
        CommandSegment(1.0, "low_trot"),
        CommandSegment(2.0, "low_trot", body_height=0.5),
    ]
    nominal = 0.45  # the robot's standing height
    assert [segment.commanded_body_height(nominal) for segment in schedule] == [nominal, 0.4, 0.5]
    source = OperatorCommandSource(schedule, nominal, CommandRateLimits(height_rate=0.2))
    context = source.CreateDefaultContext()
    for time, height in [(0.5, nominal), (1.1, nominal - 0.02), (1.9, 0.4), (2.5, 0.5)]:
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
    clock.GetInputPort("gait_index").FixValue(context, 0)
    context.SetTime(0.2)
    timing = GaitTimingVector(clock.GetOutputPort("gait_timing").Eval(context))
    assert timing.period() == 0.33 and timing.cycle_start() == 0.0 and timing.mpc_step() == pytest.approx(0.033)
    np.testing.assert_array_equal(timing.offsets(), [0.0, 0.5, 0.5, 0.0])
    assert timing.swing_height() == 0.1 and timing.horizontal_fraction() == 0.75
    contacts = clock.GetOutputPort("contact_schedule").Eval(context).reshape(10, 4)
    np.testing.assert_array_equal(contacts[0], [0, 1, 1, 0])
    # the active gait is the clock's state in the context: set, it is used
    context.SetAbstractState(0, ActiveGait(1, 0.0))  # as after a switch to the high trot
    high = GaitTimingVector(clock.GetOutputPort("gait_timing").Eval(context))
    assert high.swing_height() == 0.2 and high.horizontal_fraction() == 0.9
    clock.GetInputPort("gait_index").FixValue(context, 2)
    with pytest.raises(ValueError, match="gait_index 2"):
        clock.GetOutputPort("contact_schedule").Eval(context)


def test_gait_clock_switches_at_the_end_of_a_cycle():
    trot, bound = gait_by_name("trot"), gait_by_name("bound")
    clock = GaitClock([trot, bound], 10, 0.033, default_swing_height=0.1, period=0.001)
    assert GaitTimingVector(clock.GetOutputPort("gait_timing").Eval(clock.CreateDefaultContext())).mpc_step() == 0.033
    simulator = Simulator(clock)
    context = simulator.get_mutable_context()
    clock.GetInputPort("gait_index").FixValue(context, 0)
    simulator.AdvanceTo(0.1)
    clock.GetInputPort("gait_index").FixValue(context, 1)  # bound requested during a trot
    simulator.AdvanceTo(0.2)
    assert clock.GetOutputPort("active_gait").Eval(context) == ActiveGait(0, 0.0)  # mid-cycle: still trotting
    schedule = clock.GetOutputPort("contact_schedule").Eval(context).reshape(10, 4)
    np.testing.assert_array_equal(schedule[0], trot.contact_state(0.2165))
    # steps after the cycle ends at 0.33 s already follow the bound from its start
    np.testing.assert_array_equal(schedule[4], bound.contact_state(0.2 + 4.5 * 0.033 - 0.33))
    simulator.AdvanceTo(0.34)
    active = clock.GetOutputPort("active_gait").Eval(context)
    assert active.index == 1 and active.cycle_start == pytest.approx(0.33)
    timing = GaitTimingVector(clock.GetOutputPort("gait_timing").Eval(context))
    assert timing.period() == bound.period and timing.cycle_start() == pytest.approx(0.33)


def test_the_gait_clocks_schedule_is_its_gaits_tables_over_the_horizon():
    """The contact schedule (the core's GaitSchedules, one call a plan)
    against the gait tables it is made of, on seeded random instants: the
    active gait's from its cycle's start and phase, and from the cycle's end
    on the requested gait's from where it enters; to the bit."""
    gaits = [gait_by_name(name) for name in ("trot", "bound", "gallop", "pronk")]
    horizon = 20
    clock = GaitClock(gaits, horizon, None, default_swing_height=0.1, period=0.001)
    context = clock.CreateDefaultContext()
    schedule = clock.GetOutputPort("contact_schedule")
    rng = np.random.default_rng(5)
    transitions = 0
    for _ in range(300):
        active = ActiveGait(int(rng.integers(4)), float(rng.uniform(0.0, 1.0)), float(rng.uniform(0.0, 1.0)))
        requested = int(rng.integers(4))
        context.SetAbstractState(0, active)
        clock.GetInputPort("gait_index").FixValue(context, requested)
        t = active.cycle_start + float(rng.uniform(0.0, 2.0))
        context.SetTime(t)
        gait = gaits[active.index]
        step = GaitTimingVector(clock.GetOutputPort("gait_timing").Eval(context)).mpc_step()
        times = t + step * (np.arange(horizon) + 0.5)
        expected = gait.contacts_at(times - active.cycle_start + active.phase * gait.period)
        if requested != active.index:
            transitions += 1
            end = active.cycle_start + gait.period * np.ceil((t - active.cycle_start) / gait.period - 1e-9)
            later = times >= end
            entered = end - entry_phase(gait, gaits[requested]) * gaits[requested].period
            expected[later] = gaits[requested].contacts_at(times[later] - entered)
        np.testing.assert_array_equal(schedule.Eval(context), expected.ravel())
    assert transitions > 200


def test_a_leg_held_up_swings_down_when_the_next_gait_puts_it_on_the_ground():
    """From the three-legged gait (its front-right foot held up) to the
    trot: the trot begins half-way through its table, where the raised foot
    and its diagonal partner swing and the other pair stands; its cycles
    count from the switch."""
    three_legged, trot = gait_by_name("three_legged"), gait_by_name("trot")
    assert entry_phase(three_legged, trot) == 0.5
    assert entry_phase(trot, three_legged) == entry_phase(trot, gait_by_name("bound")) == 0.0
    clock = GaitClock([three_legged, trot], 10, 0.033, default_swing_height=0.1, period=0.001)
    simulator = Simulator(clock)
    context = simulator.get_mutable_context()
    clock.GetInputPort("gait_index").FixValue(context, 0)
    simulator.AdvanceTo(0.1)
    clock.GetInputPort("gait_index").FixValue(context, 1)  # the trot requested mid-cycle
    simulator.AdvanceTo(0.3)
    # the steps after the cycle's end (0.4 s) already show the trot from its half-way point
    schedule = clock.GetOutputPort("contact_schedule").Eval(context).reshape(10, 4)
    np.testing.assert_array_equal(schedule[3], trot.contact_state(0.3 + 3.5 * 0.033 - 0.4 + 0.165))
    np.testing.assert_array_equal(schedule[3], [0, 1, 1, 0])  # FR swings, FL and HR stand
    simulator.AdvanceTo(0.41)
    assert clock.GetOutputPort("active_gait").Eval(context) == ActiveGait(1, pytest.approx(0.4), 0.5)
    timing = GaitTimingVector(clock.GetOutputPort("gait_timing").Eval(context))
    assert timing.cycle_start() == pytest.approx(0.4)
    np.testing.assert_allclose(timing.offsets(), [0.5, 0.0, 0.0, 0.5])
    np.testing.assert_array_equal(clock.GetOutputPort("contact_schedule").Eval(context)[:4], [0, 1, 1, 0])


def test_reference_trajectory_system(lumped_body, description):
    system = ReferenceTrajectory(lumped_body, horizon=10)
    context = system.CreateDefaultContext()
    system.GetInputPort("gait_timing").FixValue(context, GaitTimingVector.of(mpc_step=0.033).value())
    system.GetInputPort("robot_state").FixValue(context, standing_state(description))
    system.GetInputPort("command").FixValue(context, [1.0, 0.0, 0.5, 0.45])
    system.GetInputPort("leg_state").FixValue(context, legs_on_ground_plane([0.0, 0.0, 0.0]))
    reference = system.GetOutputPort("reference").Eval(context).reshape(10, 13)
    np.testing.assert_allclose(reference[:, 2], 0.5 * 0.033 * np.arange(1, 11))  # yaw integrates
    np.testing.assert_allclose(np.hypot(reference[:, 9], reference[:, 10]), 1.0)
    np.testing.assert_allclose(reference[:, 8], 0.5)
    assert reference[-1, 3] == pytest.approx(lumped_body.center_of_mass[0] + np.sum(0.033 * np.cos(reference[:, 2])))
    # on a stair 0.16 m up, the commanded height is above the stair
    level = reference[:, 5].copy()
    system.GetInputPort("leg_state").FixValue(context, legs_on_ground_plane([0.16, 0.0, 0.0]))
    np.testing.assert_allclose(system.GetOutputPort("reference").Eval(context).reshape(10, 13)[:, 5], level + 0.16)


def test_the_reference_turns_back_to_the_held_heading_at_its_filtered_error(lumped_body, description):
    """The held heading is the plan in use's turned at the commanded yaw
    rate since its stamp, never more than max_heading_error (0.2 rad) from
    the measured yaw; its error (held less measured) is low-passed from the
    plan in use's over one gait cycle (0.3 s here), and the reference's yaw
    turns from the measured one at the commanded rate plus the filtered
    error over heading_correction_time (0.5 s). Without a plan: the measured
    yaw, no error; without a previous error: the error itself."""
    system = ReferenceTrajectory(
        lumped_body, horizon=10, max_heading_error=0.2, heading_filter_cycles=1.0, heading_correction_time=0.5
    )
    context = system.CreateDefaultContext()
    timing = GaitTimingVector.of(mpc_step=0.033, period=0.3).value()
    system.GetInputPort("gait_timing").FixValue(context, timing)
    system.GetInputPort("robot_state").FixValue(context, standing_state(description))  # yaw 0
    system.GetInputPort("command").FixValue(context, [1.0, 0.0, 0.5, 0.45])
    system.GetInputPort("leg_state").FixValue(context, legs_on_ground_plane([0.0, 0.0, 0.0]))
    plan = MpcPlanVector(horizon=10)

    def heading(plan_heading: float, plan_time: float, plan_error: float = np.nan) -> tuple[float, float]:
        plan.set_heading(plan_heading)
        plan.set_time(plan_time)
        plan.set_heading_error(plan_error)
        system.GetInputPort("plan").FixValue(context, plan.value())
        value = system.GetOutputPort("heading").Eval(context)[0]
        error = system.GetOutputPort("heading_error").Eval(context)[0]
        reference = system.GetOutputPort("reference").Eval(context).reshape(10, 13)
        rate = 0.5 + error / 0.5
        np.testing.assert_allclose(reference[:, 2], rate * 0.033 * np.arange(1, 11), atol=1e-15)
        np.testing.assert_allclose(reference[:, 8], rate)
        return value, error

    context.SetTime(1.0)
    assert heading(-0.1, 0.9) == pytest.approx((-0.05, -0.05))  # turned on since the plan
    # a third of a cycle since the plan: a third of the way from its error
    assert heading(-0.1, 0.9, 0.1) == pytest.approx((-0.05, 0.1 + (-0.05 - 0.1) / 3.0))
    assert heading(-0.3, 0.5, 0.1) == pytest.approx((-0.05, -0.05))  # a cycle and more: all the way
    assert heading(-0.5, 0.9) == pytest.approx((-0.2, -0.2))  # kept within 0.2 rad of the measured yaw
    assert heading(2.0 * np.pi + 0.1, 1.0) == pytest.approx((0.1, 0.1))  # on the measured yaw's turn
    assert heading(np.nan, -np.inf, 0.1) == (0.0, 0.0)  # no plan yet


def _trot_timing() -> np.ndarray:
    return GaitTimingVector.of(period=0.33, offsets=[0.0, 0.5, 0.5, 0.0], duty_factors=[0.5] * 4).value()


def test_footstep_planner_system(description):
    system = FootstepPlanner(description, ControllerConfig().swing)
    context = system.CreateDefaultContext()
    system.GetInputPort("robot_state").FixValue(context, standing_state(description))
    system.GetInputPort("command").FixValue(context, [0.0, 0.0, 0.0, 0.45])
    system.GetInputPort("gait_timing").FixValue(context, _trot_timing())
    system.GetInputPort("leg_state").FixValue(context, legs_on_ground_plane([0.0, 0.0, 0.0]))
    footholds = system.GetOutputPort("footholds").Eval(context).reshape(4, 3)
    np.testing.assert_allclose(footholds[:, :2], description.hip_positions[:, :2])
    np.testing.assert_allclose(footholds[:, 2], description.foot_radius)
    # on a slope rising 0.2 m per m along x, the front feet land higher
    system.GetInputPort("leg_state").FixValue(context, legs_on_ground_plane([0.0, 0.2, 0.0]))
    sloped = system.GetOutputPort("footholds").Eval(context).reshape(4, 3)
    np.testing.assert_allclose(sloped[:, 2], description.foot_radius + 0.2 * footholds[:, 0])
    # moving at 1 m/s: a foot landing later lands further ahead (eq. 33)
    moving = standing_state(description, velocity=(1.0, 0.0, 0.0))
    system.GetInputPort("robot_state").FixValue(context, moving)
    system.GetInputPort("command").FixValue(context, [1.0, 0.0, 0.0, 0.45])
    system.GetInputPort("leg_state").FixValue(context, legs_on_ground_plane([0.0, 0.0, 0.0]))
    context.SetTime(0.0825)  # FR, HL mid-stance (land in 0.2475 s), FL, HR mid-swing (in 0.0825 s)
    ahead = system.GetOutputPort("footholds").Eval(context).reshape(4, 3)[:, 0] - description.hip_positions[:, 0]
    np.testing.assert_allclose(ahead[[0, 3]], 0.2475 + 0.165 / 2, rtol=1e-9)
    np.testing.assert_allclose(ahead[[1, 2]], 0.0825 + 0.165 / 2, rtol=1e-9)


def _fixed_mpc(description, lumped_body, solver="osqp"):
    config = MpcConfig(solver=solver)
    mpc = ConvexMpc(description, lumped_body, config, check_period=0.001)
    context = mpc.CreateDefaultContext()
    mpc.GetInputPort("gait_timing").FixValue(context, GaitTimingVector.of(mpc_step=0.033).value())
    state = standing_state(description)
    reference = ReferenceTrajectory(lumped_body, config.horizon)
    reference_context = reference.CreateDefaultContext()
    reference.GetInputPort("gait_timing").FixValue(reference_context, GaitTimingVector.of(mpc_step=0.033).value())
    reference.GetInputPort("robot_state").FixValue(reference_context, state)
    reference.GetInputPort("command").FixValue(reference_context, [0.0, 0.0, 0.0, 0.45])
    reference.GetInputPort("leg_state").FixValue(reference_context, initial_leg_state())
    mpc.GetInputPort("robot_state").FixValue(context, state)
    mpc.GetInputPort("reference").FixValue(context, reference.GetOutputPort("reference").Eval(reference_context))
    mpc.GetInputPort("contact_schedule").FixValue(context, np.ones(4 * config.horizon))
    mpc.GetInputPort("leg_state").FixValue(context, initial_leg_state())
    feet = np.array([[x, y, description.foot_radius] for x, y, _ in description.hip_positions])
    mpc.GetInputPort("footholds").FixValue(context, feet.ravel())
    return mpc, context


def _solve_record(mpc, context) -> MpcSolveRecordVector:
    return MpcSolveRecordVector(mpc.GetOutputPort("solve_record").Eval(context))


def test_convex_mpc_update_holds_the_weight(description, lumped_body):
    mpc, context = _fixed_mpc(description, lumped_body)
    apply_discrete_update(mpc, context)
    plan = MpcPlanVector(mpc.GetOutputPort("plan").Eval(context))
    forces = plan.forces().reshape(10, 4, 3)[0]
    assert forces[:, 2].sum() == pytest.approx(lumped_body.mass * 9.81, rel=0.02)
    assert plan.time() == 0.0 and plan.step() == pytest.approx(0.033)
    np.testing.assert_allclose(plan.footholds(), mpc.GetInputPort("footholds").Eval(context))
    record = _solve_record(mpc, context)
    assert record.updates() == 1 and record.status() == SolveStatus.SOLVED and record.solve_time() > 0
    assert record.num_variables() == 120
    context.SetTime(context.get_time() + 0.02)
    apply_discrete_update(mpc, context)
    assert _solve_record(mpc, context).updates() == 1  # not due yet
    # a foot down early (a contact surprise) is planned for at once, once
    surprised = LegStateVector(initial_leg_state())
    surprised.set_surprise([0.0, 1.0, 0.0, 0.0])
    mpc.GetInputPort("leg_state").FixValue(context, surprised.value())
    apply_discrete_update(mpc, context)
    apply_discrete_update(mpc, context)
    assert _solve_record(mpc, context).updates() == 2


def test_convex_mpc_warm_starts_from_the_plan_in_its_context(description, lumped_body):
    """The last plan is the MPC's state: a context given another plan makes
    the next solve start from it, and a solve with nothing finite to plan on
    keeps the context's plan, shifted (not one a Python attribute kept)."""
    mpc, context = _fixed_mpc(description, lumped_body)
    stored = MpcPlanVector(horizon=10)
    stored.set_forces(np.arange(120.0))
    stored.set_time(-0.033)  # one step ago
    stored.set_step(0.033)
    context.SetDiscreteState(0, stored.value())
    broken = standing_state(description)
    broken[4] = np.nan
    mpc.GetInputPort("robot_state").FixValue(context, broken)
    apply_discrete_update(mpc, context)
    plan = MpcPlanVector(mpc.GetOutputPort("plan").Eval(context))
    assert _solve_record(mpc, context).status() == SolveStatus.NON_FINITE
    np.testing.assert_array_equal(plan.forces()[:108], np.arange(12.0, 120.0))  # one step on
    # a second context of the same system is untouched by the first's plans
    other = mpc.CreateDefaultContext()
    assert MpcPlanVector(mpc.GetOutputPort("plan").Eval(other)).time() == -np.inf


def test_leg_controller_stance_and_swing(description, kinematics, lumped_body):
    # a trot a quarter cycle in: FR and HL mid-stance, FL and HR mid-swing
    half_weight = lumped_body.mass * 9.81 / 2
    forces = np.array([[0.0, 0.0, half_weight], [0.0, 0.0, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, half_weight]])
    plan = uniform_plan(description, forces)
    controller, context = leg_controller_on(description, kinematics, trot_gait_timing(), plan, forces[:, 2])
    context.SetTime(0.0825)
    apply_discrete_update(controller, context)
    legs = LegStateVector(controller.GetOutputPort("leg_state").Eval(context))
    np.testing.assert_array_equal(legs.contact(), [1, 0, 0, 1])
    np.testing.assert_allclose(legs.phase(), 0.5, atol=1e-9)
    np.testing.assert_array_equal(legs.surprise(), 0.0)
    torques = controller.GetOutputPort("joint_torques").Eval(context).reshape(4, 3)
    # stance knees push (about 233 N on a 0.43 m leg); swing legs lift the foot
    assert np.all(np.abs(torques[[0, 3], 2]) > 20.0)
    targets = controller.GetOutputPort("swing_targets").Eval(context).reshape(4, 3)
    np.testing.assert_allclose(targets[[1, 2], 2], description.foot_radius + 0.1, atol=1e-9)
    np.testing.assert_allclose(controller.GetOutputPort("foot_forces").Eval(context), forces.ravel())
    assert np.all(np.abs(torques) <= description.effort_limits.reshape(4, 3))
    # a gait that never puts HL down holds it below its hip
    controller, context = leg_controller_on(
        description, kinematics, trot_gait_timing([0.5, 0.5, 0.5, 0.0]), plan, [half_weight, 0, 0, 0]
    )
    context.SetTime(0.0825)
    apply_discrete_update(controller, context)
    raised = controller.GetOutputPort("swing_targets").Eval(context).reshape(4, 3)[3]
    np.testing.assert_allclose(raised, description.hip_positions[3] + [0.0, 0.0, 0.45 - 0.25], atol=1e-9)


def test_leg_controller_sends_a_foot_that_left_the_ground_early_down(description, kinematics, lumped_body):
    config = ControllerConfig()
    # standing, every foot loaded: all in stance, the ground plane at z = 0
    loads = np.full(4, lumped_body.mass * 9.81 / 4)
    forces = np.column_stack([np.zeros((4, 2)), loads])
    timing = trot_gait_timing([1.0] * 4)
    controller, context = leg_controller_on(description, kinematics, timing, uniform_plan(description, forces), loads)
    apply_discrete_update(controller, context)
    before = controller.GetOutputPort("swing_targets").Eval(context).reshape(4, 3).copy()
    np.testing.assert_array_equal(LegStateVector(controller.GetOutputPort("leg_state").Eval(context)).contact(), 1.0)
    # the body 6 cm up and nothing under the feet: they left the ground
    # early, are late for their stance, and go on down from where they stood
    lifted = standing_state(description)
    lifted[6] += 0.06
    controller.GetInputPort("robot_state").FixValue(context, lifted)
    controller.GetInputPort("measured_torques").FixValue(context, loaded_torques(kinematics, description, 0.0))
    for _ in range(11):
        apply_discrete_update(controller, context)
    legs = LegStateVector(controller.GetOutputPort("leg_state").Eval(context))
    np.testing.assert_array_equal(legs.contact(), 0.0)
    np.testing.assert_array_equal(legs.surprise(), -1.0)
    after = controller.GetOutputPort("swing_targets").Eval(context).reshape(4, 3)
    speed = config.contact_detection.late_touchdown_speed
    np.testing.assert_allclose(after[:, 2], before[:, 2] - 11 * 0.001 * speed, atol=1e-12)
    np.testing.assert_allclose(after[:, :2], before[:, :2], atol=1e-12)


def test_body_wrench_schedule():
    kicker = BodyWrenchSchedule(BodyIndex(1), [BodyWrench(1.0, 0.1, np.array([0, 300.0, 0]), np.zeros(3))])
    context = kicker.CreateDefaultContext()
    context.SetTime(0.5)
    assert kicker.get_output_port().Eval(context) == []
    context.SetTime(1.05)
    (push,) = kicker.get_output_port().Eval(context)
    np.testing.assert_allclose(push.F_Bq_W.translational(), [0, 300.0, 0])


def test_euler_angles_from_a_quaternion_match_the_rotation_matrix(rng):
    from cheetah3.robot.robot_state import (
        roll_pitch_from_quaternion,
        roll_pitch_yaw,
        rotation_from_quaternion,
        yaw_from_quaternion,
    )

    for _ in range(20):
        quaternion = rng.normal(size=4)
        angles = roll_pitch_yaw(rotation_from_quaternion(quaternion))
        # roll and pitch from an unnormalised quaternion too
        np.testing.assert_allclose(roll_pitch_from_quaternion(quaternion), angles[:2], rtol=0, atol=1e-12)
        quaternion /= np.linalg.norm(quaternion)
        assert yaw_from_quaternion(quaternion) == pytest.approx(angles[2])


def test_gait_foothold_offsets_move_the_footholds(description):
    three_legged = gait_by_name("three_legged")
    clock = GaitClock([three_legged], 10, None, default_swing_height=0.1, period=0.001)
    clock_context = clock.CreateDefaultContext()
    clock.GetInputPort("gait_index").FixValue(clock_context, 0)
    timing = clock.GetOutputPort("gait_timing").Eval(clock_context)
    np.testing.assert_allclose(GaitTimingVector(timing).foothold_offsets(), three_legged.foothold_offsets)
    planner = FootstepPlanner(description, ControllerConfig().swing)
    context = planner.CreateDefaultContext()
    planner.GetInputPort("robot_state").FixValue(context, standing_state(description))
    planner.GetInputPort("command").FixValue(context, [0.0, 0.0, 0.0, 0.45])
    planner.GetInputPort("leg_state").FixValue(context, initial_leg_state())
    planner.GetInputPort("gait_timing").FixValue(context, timing)
    footholds = planner.GetOutputPort("footholds").Eval(context).reshape(4, 3)
    assert footholds[1, 1] == pytest.approx(description.hip_positions[1, 1] - 0.17)
    np.testing.assert_allclose(footholds[[0, 2, 3], :2], description.hip_positions[[0, 2, 3], :2])


def test_skew_products_are_cross_products(rng):
    from cheetah3.robot.robot_state import skew

    vector, rows = rng.normal(size=3), rng.normal(size=(4, 3))
    np.testing.assert_allclose(rows @ skew(vector).T, np.cross(vector, rows), atol=1e-15)
    np.testing.assert_allclose(skew(vector), -skew(vector).T)


def test_gait_changes_are_checked_on_the_grid_of_the_gaits_periods():
    from cheetah3.controller.gait_clock import boundary_grid

    trot, bound, gallop = gait_by_name("trot"), gait_by_name("bound"), gait_by_name("gallop")
    assert boundary_grid([trot], 0.001) == pytest.approx(0.33)
    assert boundary_grid([trot, bound], 0.001) == pytest.approx(0.03)  # gcd(330, 300) ms
    assert boundary_grid([trot, bound, gallop], 0.001) == pytest.approx(0.03)  # and 270 ms
    assert boundary_grid([trot], 0.002) == pytest.approx(0.33)
    # a period that is no whole number of control periods: every period
    odd = GaitTable("odd", 0.3333, [0.0, 0.5, 0.5, 0.0], [0.5] * 4)
    assert boundary_grid([trot, odd], 0.001) == 0.001


def test_solve_records_take_one_record_per_update_from_a_log():
    from cheetah3.controller.convex_mpc import solve_records

    rows = [MpcSolveRecordVector.of(updates=0).value()]
    for updates, time in ((1, 0.0), (1, 0.0), (2, 0.033), (2, 0.033), (2, 0.033), (3, 0.05)):
        rows.append(MpcSolveRecordVector.of(updates=updates, time=time, num_variables=12 * updates).value())
    records = solve_records(np.array(rows))
    assert [record.time for record in records] == [0.0, 0.033, 0.05]
    assert [record.num_variables for record in records] == [12, 24, 36]


def test_every_python_system_answers_the_witness_query_in_compiled_code():
    # the simulator asks again after every unrestricted update (the sensors'
    # RandomSources: every tick); a class that names the compiled
    # System.GetWitnessFunctions is remembered by pybind11 as not
    # overriding it, one without fails an attribute lookup each time
    import importlib
    import pkgutil
    from pathlib import Path

    import cheetah3
    import cheetah3.diagrams

    packages = [
        ([str(Path(cheetah3.__file__).parent)], "cheetah3."),
        (cheetah3.diagrams.__path__, "cheetah3.diagrams."),
    ]
    systems = set()
    for module_info in (info for path, prefix in packages for info in pkgutil.walk_packages(path, prefix)):
        if module_info.name.startswith("cheetah3.linearization"):
            continue  # systems templated for AutoDiff, linearised, not simulated tick by tick
        module = importlib.import_module(module_info.name)
        systems |= {
            value
            for value in vars(module).values()
            if isinstance(value, type) and issubclass(value, LeafSystem) and value.__module__ == module.__name__
        }
    names = {system.__name__ for system in systems}
    assert {"LegController", "StateEstimator", "GaitClock", "ConvexMpc", "MujocoPlant", "CanLegHardware"} <= names
    for system_class in systems:
        assert system_class.DoGetWitnessFunctions is System.GetWitnessFunctions, system_class.__name__
    builder = DiagramBuilder()
    builder.AddSystem(GaitClock([gait_by_name("trot")], 10, None, default_swing_height=0.1, period=0.001))
    diagram = builder.Build()
    assert diagram.GetWitnessFunctions(diagram.CreateDefaultContext()) == []
