"""ConvexMpc: the predictive ground-reaction-force controller of Sec. IV as a
periodic discrete update that holds its force plan in discrete state."""

from __future__ import annotations

import dataclasses
import time

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import BasicVector, EventStatus, LeafSystem

from cheetah3.config_fields import validate
from cheetah3.controller_config import MpcConfig
from cheetah3.mpc.force_planner import NUM_FEET, CondensedForcePlanner, SolveStatus, TorqueBounds
from cheetah3.mpc.lumped_body import LumpedBody
from cheetah3.mpc.single_rigid_body import COM_POSITION, STATE_SIZE
from cheetah3.operator_mode import OperatorMode
from cheetah3.robot.actuator_model import ActuatorConfig, torque_limits
from cheetah3.robot.leg_kinematics import LegKinematics
from cheetah3.robot.robot_state import ROBOT_STATE_SIZE, RobotState
from cheetah3.signals import GaitTimingVector, LegStateVector, MpcCadenceVector, MpcPlanVector, MpcSolveRecordVector


@dataclasses.dataclass
class MpcSolveRecord:
    """One MPC update: time (s), solve_time (s: the planner's model,
    condensing and solve), status, num_variables, update_time (s: the whole
    update, with its inputs' evaluation, the reference included, and the leg
    kinematics)."""

    time: float
    solve_time: float
    status: int
    num_variables: int
    update_time: float = float("nan")


def solve_records(log: np.ndarray) -> list[MpcSolveRecord]:
    """The updates in a log of ConvexMpc's `solve_record` output, (n,
    MpcSolveRecordVector): one record per update seen, in order. A log
    sampled at the MPC's check period sees every update; one sampled more
    slowly (a run's log period) misses an update followed by another within
    a sample, which the record's counts (updates, failures, non_finite) and
    its max_solve_time still hold."""
    records, last = [], 0
    for row in log:
        entry = MpcSolveRecordVector(row)
        if entry.updates() > last:
            last = entry.updates()
            records.append(
                MpcSolveRecord(
                    entry.time(),
                    entry.solve_time(),
                    int(entry.status()),
                    int(entry.num_variables()),
                    entry.update_time(),
                )
            )
    return records


def horizon_foot_positions(
    foot_positions_world: np.ndarray,
    footholds: np.ndarray,
    contact_schedule: np.ndarray,
    com_positions: np.ndarray,
) -> np.ndarray:
    """(k, 4, 3) r_i per MPC step: from the CoM of that step to foot i.

    A foot in stance from now until step j pushes where it stands now; a foot
    that lands later in the horizon pushes at its planned foothold.

    Args:
      foot_positions_world: (4, 3) feet now. footholds: (4, 3) next touchdowns.
      contact_schedule: (k, 4). com_positions: (k, 3) CoM at the start of each step.
    """
    in_stance_since_now = np.cumprod(contact_schedule > 0.5, axis=0).astype(bool)
    feet = np.where(in_stance_since_now[:, :, None], foot_positions_world[None], footholds[None])
    return feet - com_positions[:, None, :]


class ConvexMpc(LeafSystem):
    """Plans ground reaction forces once per MPC step.

    The step comes from the gait's timing (the gait's step, or the fixed one
    of the configuration); the system checks every `check_period` seconds
    (the leg-control period) whether a step has elapsed since the last plan,
    or a new gait's first cycle has begun since, so that the plans fall on
    the gait's step boundaries.

    The reference, the contact schedule and the footholds are read only
    when a plan is made (their systems compute them then, from the state of
    that instant); the footholds are published with the plan, for the swing
    legs until the next.

    Input ports:
      robot_state (RobotStateVector).
      reference (13 k): from ReferenceTrajectory.
      contact_schedule (4 k): from GaitClock; its first step is corrected for
        the feet the leg controller found down early or late.
      footholds (12): from FootstepPlanner, world frame (m).
      gait_timing (GaitTimingVector): from GaitClock: its MPC step and when
        the active gait's first cycle began.
      leg_state (LegStateVector): from LegController; its contact surprises
        (+1 a foot down early, -1 late): a change from the surprises of the
        last plan (a new early or late foot, or a late foot landing) triggers
        a new plan at once (event-based replanning); the regular plans keep
        their gait-aligned times.
      operator_mode (abstract OperatorMode, optional): on a robot, the
        operator's mode; no plans are made outside locomotion, and the first
        one in it at once. Unconnected: walking.
    Output ports:
      plan (MpcPlanVector of the horizon k): the published plan: the forces
        of its k steps, its footholds, the time it was sampled and its step
        (for the leg controller, which applies the forces of the step it is
        in).
      solve_record (MpcSolveRecordVector): the last update (its count, time,
        status, size and timings) and the counts of every update, failed
        and non-finite one, with the longest solve, for a logger
        (solve_records() turns its log into records).

    State: the plan; the cadence (MpcCadenceVector: the surprises of the last
    plan, the time of the last regular plan); the solve record. The last plan
    is also the next solve's warm start, and the one kept when a solve has
    nothing finite to plan on; nothing changes outside the context.
    """

    def __init__(
        self,
        description,
        body: LumpedBody,
        config: MpcConfig,
        check_period: float,
        actuators: ActuatorConfig | None = None,
    ):
        super().__init__()
        self._effort_limits = description.effort_limits
        self._actuators = ActuatorConfig() if actuators is None else actuators
        validate(config, "mpc")
        self._config = config
        self._body = body
        self._kinematics = LegKinematics(description)
        self._planner = CondensedForcePlanner(config, body.mass, body.inertia, body.gravity)
        k = config.horizon
        self._robot_state = self.DeclareVectorInputPort("robot_state", ROBOT_STATE_SIZE)
        self._reference = self.DeclareVectorInputPort("reference", STATE_SIZE * k)
        self._contact_schedule = self.DeclareVectorInputPort("contact_schedule", NUM_FEET * k)
        self._footholds = self.DeclareVectorInputPort("footholds", 12)
        self._gait_timing = self.DeclareVectorInputPort("gait_timing", GaitTimingVector.size())
        self._mpc_step = GaitTimingVector.slice("mpc_step").start
        self._cycle_start = GaitTimingVector.slice("cycle_start").start
        self._leg_state = self.DeclareVectorInputPort("leg_state", LegStateVector.size())
        self._operator_mode = self.DeclareAbstractInputPort(
            "operator_mode", AbstractValue.Make(OperatorMode.LOCOMOTION)
        )
        self._surprise = LegStateVector.slice("surprise")
        plan = MpcPlanVector(horizon=k)
        plan.set_time(-np.inf)
        plan.set_step(1.0)
        self._plan_index = self.DeclareDiscreteState(BasicVector(plan.value()))
        cadence = MpcCadenceVector.of(regular_time=-np.inf)
        self._cadence_index = self.DeclareDiscreteState(BasicVector(cadence.value()))
        self._record_index = self.DeclareDiscreteState(MpcSolveRecordVector.size())
        self._regular_time = MpcCadenceVector.slice("regular_time").start
        self._cadence_surprise = MpcCadenceVector.slice("surprise")
        self.DeclarePeriodicDiscreteUpdateEvent(check_period, 0.0, self._update_plan_when_due)
        self.DeclareInitializationDiscreteUpdateEvent(self._update_plan)
        self.DeclareStateOutputPort("plan", self._plan_index)
        self.DeclareStateOutputPort("solve_record", self._record_index)

    @property
    def planner(self) -> CondensedForcePlanner:
        return self._planner

    def _update_plan_when_due(self, context, discrete_state):
        # runs every leg-control tick: a few binding calls and no numpy
        # ufuncs (a 4-vector's `(a != b).any()` costs 13 us inside the
        # loop, comparing the two as lists 4 us)
        cadence = context.get_discrete_state(self._cadence_index).get_value()
        regular_time = cadence[self._regular_time]
        if self._operator_mode.HasValue(context) and self._operator_mode.Eval(context) != OperatorMode.LOCOMOTION:
            # not walking (lying, standing up): no plan; the first one in
            # locomotion is due at once
            if regular_time == -np.inf:
                return EventStatus.DidNothing()
            discrete_state.get_mutable_value(self._cadence_index)[self._regular_time] = -np.inf
            return None
        # a foot down early, one late, or a late one landing at last
        surprise = self._leg_state.Eval(context)[self._surprise]
        new_surprise = surprise.tolist() != cadence[self._cadence_surprise].tolist()
        timing = self._gait_timing.Eval(context)
        t = context.get_time()
        # a step since the last regular plan, or a new gait begun since
        due = t >= regular_time + timing[self._mpc_step] - 1e-9 or regular_time < timing[self._cycle_start] - 1e-9
        if due or new_surprise:
            self._update_plan(context, discrete_state, regular=due)
            return None
        return EventStatus.DidNothing()

    def _update_plan(self, context, discrete_state, regular: bool = True):
        start = time.perf_counter()
        k = self._config.horizon
        dt = float(self._gait_timing.Eval(context)[self._mpc_step])
        robot = RobotState.from_vector(self._robot_state.Eval(context))
        x0 = self._body.state(robot)
        reference = self._reference.Eval(context).reshape(k, STATE_SIZE)
        schedule = self._contact_schedule.Eval(context).reshape(k, NUM_FEET).copy()
        # the feet down early or late change the first step; the clock
        # samples its steps at their middles, which the others keep
        surprise = self._leg_state.Eval(context)[self._surprise]
        schedule[0, surprise > 0.5] = 1.0
        schedule[0, surprise < -0.5] = 0.0
        if self._config.torque_limits:
            legs = self._kinematics.evaluate(robot.joint_positions, robot.joint_velocities, robot.gravity_in_body)
            feet_body = legs.foot_positions
        else:
            feet_body = self._kinematics.foot_positions(robot.joint_positions)
        feet_now = robot.position + feet_body @ robot.rotation.T
        footholds = self._footholds.Eval(context)
        com_positions = np.vstack([x0[COM_POSITION], reference[:-1, COM_POSITION]])
        relative = horizon_foot_positions(feet_now, footholds.reshape(NUM_FEET, 3), schedule, com_positions)
        last = MpcPlanVector(context.get_discrete_state(self._plan_index).get_value())
        t = context.get_time()
        first_plan = not np.isfinite(last.time())
        shift = 0 if first_plan else int(round((t - last.time()) / last.step()))
        bounds = self._torque_bounds(robot, legs, schedule) if self._config.torque_limits else None
        solution = self._planner.solve(
            x0,
            reference,
            schedule,
            relative,
            dt,
            previous_forces=None if first_plan else last.forces().reshape(k, NUM_FEET, 3),
            steps_since_last_solve=shift,
            torque_bounds=bounds,
        )
        plan = MpcPlanVector(discrete_state.get_mutable_value(self._plan_index))
        plan.set_forces(solution.forces.ravel())
        plan.set_footholds(footholds)
        plan.set_time(t)
        plan.set_step(dt)
        cadence = MpcCadenceVector(discrete_state.get_mutable_value(self._cadence_index))
        cadence.set_surprise(surprise)
        if regular:
            # the regular plans keep to the gait's steps (multiples of dt):
            # a first plan off them (walking begins mid-step) is anchored to
            # the step it falls in
            first = not np.isfinite(cadence.regular_time())
            cadence.set_regular_time(np.floor(t / dt + 1e-9) * dt if first else t)
        record = MpcSolveRecordVector(discrete_state.get_mutable_value(self._record_index))
        record.set_updates(record.updates() + 1)
        record.set_time(t)
        record.set_solve_time(solution.solve_time)
        record.set_status(solution.status)
        if solution.status == SolveStatus.FAILED:
            record.set_failures(record.failures() + 1)
        elif solution.status == SolveStatus.NON_FINITE:
            record.set_non_finite(record.non_finite() + 1)
        record.set_max_solve_time(max(record.max_solve_time(), solution.solve_time))
        record.set_num_variables(solution.num_variables)
        record.set_update_time(time.perf_counter() - start)

    def _torque_bounds(self, robot: RobotState, legs, schedule: np.ndarray) -> TorqueBounds:
        """Eq. 4, tau_i = C_i qdot_i + G_i - J_i^T R^T f_i, kept within what
        the actuators deliver at the present joint speeds, for the feet in
        stance from now on (their Jacobians hold while they stay down)."""
        lower, upper = torque_limits(self._actuators, robot.joint_velocities, self._effort_limits)
        margin = self._config.torque_margin
        lower, upper = margin * lower.reshape(NUM_FEET, 3), margin * upper.reshape(NUM_FEET, 3)
        maps = legs.jacobians.transpose(0, 2, 1) @ robot.rotation.T  # J_i^T R^T
        bias = legs.coriolis_gravity
        applies = np.cumprod(schedule > 0.5, axis=0).astype(bool)
        return TorqueBounds(maps, bias - upper, bias - lower, applies)


__all__ = ["ConvexMpc", "MpcSolveRecord", "SolveStatus", "horizon_foot_positions", "solve_records"]
