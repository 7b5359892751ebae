"""MpcCadence: what every MPC system of the controller shares, whether it
plans inside the control loop (ConvexMpc) or has a planner beside it plan
(AsynchronousMpc): the ports, the plan, cadence and solve-record state, when
a plan is due, and the request a plan is made from (MpcRequestVector: the
inputs of the instant it is due, and the plan in use for its warm start).

The MPC's step comes from the gait's timing (the gait's step, or the fixed
one of the configuration); the system checks every `check_period` seconds
(the leg-control period) whether a step has elapsed since the last regular
plan, or a new gait's first cycle has begun since, so that the plans fall on
the gait's step boundaries. The inputs are read only when a plan is due
(their systems compute them then, from the state of that instant).

Input ports (ConvexMpc adds the reference, heading and footholds it plans
on; AsynchronousMpc's planner makes its own):
  robot_state (RobotStateVector).
  contact_schedule (4 k): from GaitClock; its first step is corrected for
    the feet the leg controller found down early or late.
  gait_timing (GaitTimingVector): from GaitClock: its MPC step and when the
    active gait's first cycle began.
  leg_state (LegStateVector): from LegController; its contact surprises (+1
    a foot down early, -1 late): a change from the surprises of the last
    plan (a new early or late foot, or a late foot landing) makes a new plan
    due at once (event-based replanning); the regular plans keep their
    gait-aligned times.
  operator_mode (abstract OperatorMode, optional): on a robot, the
    operator's mode; no plans are made outside locomotion, and the first one
    in it is due at once. Unconnected: walking.
Output ports:
  plan (MpcPlanVector of the horizon k): the plan in use: the forces of its k
    steps, its footholds, the time it was sampled at and its step (the leg
    controller applies the forces of the step it is in).
  solve_record (MpcSolveRecordVector): the last update (its count, time,
    status, size and timings) and the counts of every update, failed and
    non-finite one, with the longest solve, for a logger.
"""

from __future__ import annotations

import time

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import EventStatus, LeafSystem

from cheetah3.config_fields import validate
from cheetah3.controller_config import MpcConfig
from cheetah3.mpc.force_planner import NUM_FEET, SolveStatus
from cheetah3.operator_mode import OperatorMode
from cheetah3.robot.robot_state import ROBOT_STATE_SIZE
from cheetah3.signals import (
    GaitTimingVector,
    LegStateVector,
    MpcCadenceVector,
    MpcPlanVector,
    MpcRequestVector,
    MpcSnapshotVector,
    MpcSolveRecordVector,
)
from cheetah3.state_groups import DeclaresState, Held
from cheetah3.witness_functions import WithoutWitnessFunctions

# a tick's answer when no plan is due (made once: the binding's call costs
# as much as the check's arithmetic)
_DID_NOTHING = EventStatus.DidNothing()

# what a plan in use holds (cheetah3.state_groups): its world forces and
# footholds, which the MPC replaces at each update, the held heading and the
# filtered heading error the next plan's reference continues from; its stamp
# and step are decisions
PLAN_HELD = {
    "forces": Held("world_vectors", carried=False),
    "footholds": Held("world_points", carried=False),
    "heading": "heading",
    "heading_error": "angle",
}


class MpcCadence(DeclaresState, WithoutWitnessFunctions, LeafSystem):
    """See the module docstring. A subclass makes the plans: `_make_plan`
    (at a due tick, and at initialisation)."""

    def __init__(self, config: MpcConfig, check_period: float):
        super().__init__()
        validate(config, "mpc")
        self._config = config
        k = config.horizon
        self._robot_state = self.DeclareVectorInputPort("robot_state", ROBOT_STATE_SIZE)
        self._contact_schedule = self.DeclareVectorInputPort("contact_schedule", NUM_FEET * k)
        self._gait_timing = self.DeclareVectorInputPort("gait_timing", GaitTimingVector.size())
        self._mpc_step = GaitTimingVector.slice("mpc_step").start
        self._mpc_steps = GaitTimingVector.slice("mpc_steps").start
        self._cycle_start = GaitTimingVector.slice("cycle_start").start
        self._leg_state = self.DeclareVectorInputPort("leg_state", LegStateVector.size())
        self._operator_mode = self.DeclareAbstractInputPort(
            "operator_mode", AbstractValue.Make(OperatorMode.LOCOMOTION)
        )
        self._surprise = LegStateVector.slice("surprise")
        plan = MpcPlanVector(horizon=k)
        plan.set_time(-np.inf)
        plan.set_step(1.0)
        plan.set_heading(np.nan)
        plan.set_heading_error(np.nan)
        self._plan_heading = MpcPlanVector.slice("heading", k).start
        self._plan_heading_error = MpcPlanVector.slice("heading_error", k).start
        self._plan_index = self.declare_discrete_state("plan", plan, "decision", PLAN_HELD)
        cadence = MpcCadenceVector.of(regular_time=-np.inf)
        self._cadence_index = self.declare_discrete_state("cadence", cadence, "decision")
        self._record_index = self.declare_discrete_state("solve_record", MpcSolveRecordVector(), "record")
        self._regular_time = MpcCadenceVector.slice("regular_time").start
        self._cadence_surprise = MpcCadenceVector.slice("surprise")
        self.DeclarePeriodicDiscreteUpdateEvent(check_period, 0.0, self._tick)
        self.DeclareInitializationDiscreteUpdateEvent(self._initialize_plan)
        self.DeclareStateOutputPort("plan", self._plan_index)
        self.DeclareStateOutputPort("solve_record", self._record_index)

    @property
    def horizon(self) -> int:
        return self._config.horizon

    def _initialize_plan(self, context, discrete_state):
        self._update_plan(context, discrete_state)

    def _walking(self, context) -> bool:
        mode = self._operator_mode
        return not mode.HasValue(context) or mode.Eval(context) == OperatorMode.LOCOMOTION

    def _update_plan_when_due(self, context, discrete_state):
        # runs every leg-control tick: a few binding calls, and the rest on
        # Python floats and lists (numpy's scalars and ufuncs cost several
        # times more inside the loop: a 4-vector's `(a != b).any()` 13 us);
        # the cadence is read from `discrete_state`, which Drake fills with
        # the context's before the event (one binding call, not two)
        cadence = discrete_state.get_value(self._cadence_index).tolist()
        regular_time = cadence[self._regular_time]
        if not self._walking(context):
            # not walking (lying, standing up): no plan; the first one in
            # locomotion is due at once
            if regular_time == -np.inf:
                return _DID_NOTHING
            discrete_state.get_mutable_value(self._cadence_index)[self._regular_time] = -np.inf
            # and the next walk's reference starts from the measured yaw
            plan = discrete_state.get_mutable_value(self._plan_index)
            plan[self._plan_heading] = plan[self._plan_heading_error] = np.nan
            return None
        # a foot down early, one late, or a late one landing at last
        new_surprise = self._leg_state.Eval(context)[self._surprise].tolist() != cadence[self._cadence_surprise]
        timing = self._gait_timing.Eval(context).tolist()
        t = context.get_time()
        # a step since the last regular plan, or a new gait begun since
        due = t >= regular_time + timing[self._mpc_step] - 1e-9 or regular_time < timing[self._cycle_start] - 1e-9
        if due or new_surprise:
            self._update_plan(context, discrete_state, regular=due)
            return None
        return _DID_NOTHING

    # the leg-control tick's event (a subclass may do more at it)
    _tick = _update_plan_when_due

    def _update_plan(self, context, discrete_state, regular: bool = True):
        """A plan is due: its request sampled now, the cadence advanced, and
        the plan made (`_make_plan`, told when the update began: perf_counter s)."""
        started = time.perf_counter()
        request, surprise = self._sample_request(context)
        cadence = MpcCadenceVector(discrete_state.get_mutable_value(self._cadence_index))
        cadence.set_surprise(surprise)
        if regular:
            # the regular plans keep to the gait's steps (multiples of dt):
            # a first plan off them (walking begins mid-step) is anchored to
            # the step it falls in
            t, dt = request.time(), request.step()
            first = not np.isfinite(cadence.regular_time())
            cadence.set_regular_time(np.floor(t / dt + 1e-9) * dt if first else t)
        self._make_plan(context, discrete_state, request, started)

    def _make_plan(self, context, discrete_state, request, started: float) -> None:
        """Makes (or has made) the plan of `request`, what `_sample_request`
        sampled."""
        raise NotImplementedError

    def _sample_request(self, context) -> tuple[MpcRequestVector | MpcSnapshotVector, np.ndarray]:
        """What a plan of this instant is made from (ConvexMpc's request,
        AsynchronousMpc's snapshot), and the contact surprises it holds."""
        raise NotImplementedError

    def _sample_instant(self, context, sample) -> np.ndarray:
        """Sets what every sample of an instant holds (an MpcRequestVector or
        an MpcSnapshotVector: its time, step, robot state, contact schedule
        and the plan in use); returns the contact surprises."""
        # written through the layouts' slices (a plan's few fields: each
        # named accessor is a Python call)
        horizon = self._config.horizon
        values, fields = sample.value(), type(sample).slices(horizon)
        values[fields["time"].start] = context.get_time()
        values[fields["step"].start] = self._gait_timing.Eval(context)[self._mpc_step]
        values[fields["robot_state"]] = self._robot_state.Eval(context)
        # the feet down early or late change the first step; the clock
        # samples its steps at their middles, which the others keep
        surprise = self._leg_state.Eval(context)[self._surprise]
        schedule = values[fields["contact_schedule"]]
        schedule[:] = self._contact_schedule.Eval(context)
        schedule[:NUM_FEET][surprise > 0.5] = 1.0
        schedule[:NUM_FEET][surprise < -0.5] = 0.0
        in_use = context.get_discrete_state(self._plan_index).get_value()
        plan = MpcPlanVector.slices(horizon)
        values[fields["previous_forces"]] = in_use[plan["forces"]]
        values[fields["previous_time"].start] = in_use[plan["time"].start]
        values[fields["previous_step"].start] = in_use[plan["step"].start]
        if "previous_heading" in fields:  # a planner beside the loop continues its heading (MpcSnapshotVector)
            values[fields["previous_heading"].start] = in_use[plan["heading"].start]
            values[fields["previous_heading_error"].start] = in_use[plan["heading_error"].start]
        return surprise

    def _publish(
        self,
        discrete_state,
        plan: np.ndarray,
        solve_time: float,
        status: int,
        num_variables: int,
        update_time: float,
    ) -> None:
        """Puts `plan` (MpcPlanVector values) in use and counts its update."""
        discrete_state.get_mutable_value(self._plan_index)[:] = plan
        record = MpcSolveRecordVector(discrete_state.get_mutable_value(self._record_index))
        record.set_updates(record.updates() + 1)
        record.set_time(plan[MpcPlanVector.slices(self._config.horizon)["time"].start])
        record.set_solve_time(solve_time)
        record.set_status(status)
        if status == SolveStatus.FAILED:
            record.set_failures(record.failures() + 1)
        elif status == SolveStatus.NON_FINITE:
            record.set_non_finite(record.non_finite() + 1)
        record.set_max_solve_time(max(record.max_solve_time(), solve_time))
        record.set_num_variables(num_variables)
        record.set_update_time(update_time)


__all__ = ["MpcCadence"]
