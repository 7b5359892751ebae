"""AsynchronousMpc: the MPC as the paper's Fig. 2 runs it on the robot, its
plans made beside the 1 kHz loop by a planner process (PlannerProcess),
never inside a tick.

At each tick it takes in the plans that have arrived (the newest is put in
use at once; the leg controller indexes it by time into its horizon, so a
plan that arrives late is used from the step the robot is in by then), and
at a due tick (MpcCadence: the gait's step, a contact surprise, the first
tick in locomotion) it samples that instant (an MpcSnapshotVector: the
estimate, the command, the gait's timing and schedule, the legs' state, the
plan in use) and sends it, without waiting. The planner (SnapshotPlanner)
makes the reference and the footholds of that instant itself, with the
same systems the loop would (ReferenceTrajectory, FootstepPlanner: 0.3 and
0.2 ms of the tick's Python they took), then the plan (ForcePlanUpdate).
The first plan, at initialisation, is waited for: the robot does not move
yet.

When the planner stops answering, the run must end safely: a planner
process that has ended, or a plan asked for and not delivered within one
horizon (k steps: by then the plan in use has run out), sets the fault, no
more plans are asked for, and `planner_fault` names it in one line, for the
safety supervisor (CanLegHardware's `controller_fault`) to begin its damped
stop.

Ports: MpcCadence's (the reference and the footholds are the planner's own
to make: none come in), and
  command (OperatorCommandVector, in): the operator's command, which the
    planner's reference and footholds follow.
  planner_link (PlannerLinkVector): plans requested, delivered, late
    (arrived after their own first step had ended) and dropped (never used:
    skipped by the planner for a newer request, which it plans on when
    requests come faster than it plans, or arrived after a newer plan); the
    last and longest latency (arrival tick minus stamp, s); the oldest plan
    pending; the fault code. requested - delivered - dropped are pending.
  planner_fault (abstract str): "" while the planner answers, else the
    fault in one line, within FAULT_MESSAGE_PERIOD of the fault (a state
    output: the supervisor reads it every tick, and no Python runs then).
State: MpcCadence's, the link (PlannerLinkVector), the stamps of the
plans pending (NaN: a free slot) and the fault's message. Times are the context's: on a robot's
paced loop, the wall clock's.
"""

from __future__ import annotations

import enum
import math

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import EventStatus

from cheetah3.controller.mpc_cadence import MpcCadence
from cheetah3.controller_config import MpcConfig
from cheetah3.mpc.planner_process import PlannerProcess, PlannerStopped
from cheetah3.signals import (
    MpcPlanVector,
    MpcSnapshotVector,
    OperatorCommandVector,
    PlannerLinkVector,
)

FIRST_PLAN_TIMEOUT = 30.0  # s the initialisation waits for the first plan
FAULT_MESSAGE_PERIOD = 0.01  # s: how often planner_fault is brought up to date with the link's fault code


class PlannerFault(enum.IntEnum):
    """PlannerLinkVector's fault codes."""

    NONE = 0
    STOPPED = 1  # the planner process has ended
    NO_PLAN = 2  # a plan asked for was not delivered within one horizon


class AsynchronousMpc(MpcCadence):
    """See the module docstring. `planner`: the planner process, started,
    of the same horizon as `config`; `check_period`: the loop's tick (s)."""

    def __init__(self, planner: PlannerProcess, config: MpcConfig, check_period: float):
        super().__init__(config, check_period)
        if planner.horizon != config.horizon:
            raise ValueError(f"AsynchronousMpc: the planner plans {planner.horizon} steps, the MPC {config.horizon}")
        self._planner = planner
        self._command = self.DeclareVectorInputPort("command", OperatorCommandVector.size())
        # a horizon's worth of regular plans, and as many made on contact surprises
        self._capacity = 2 * config.horizon
        link = PlannerLinkVector.of(oldest_pending=np.nan)
        self._link_index = self.declare_discrete_state("planner_link", link, "record", {"oldest_pending": "decision"})
        # the stamps of the plans asked for and not yet arrived (NaN: none)
        self._pending_index = self.declare_discrete_state("pending", np.full(self._capacity, np.nan), "decision")
        self._oldest_pending = PlannerLinkVector.slice("oldest_pending").start
        self._fault = PlannerLinkVector.slice("fault").start
        self._plan_time = MpcPlanVector.slice("time", config.horizon).start
        self._plan_step = MpcPlanVector.slice("step", config.horizon).start
        self.DeclareStateOutputPort("planner_link", self._link_index)
        self._fault_message = self.declare_abstract_state("planner_fault", AbstractValue.Make(""), "record")
        self.DeclarePeriodicUnrestrictedUpdateEvent(FAULT_MESSAGE_PERIOD, 0.0, self._update_fault_message)
        self.DeclareStateOutputPort("planner_fault", self._fault_message)

    @property
    def planner(self) -> PlannerProcess:
        return self._planner

    def _tick(self, context, discrete_state):
        link = context.get_discrete_state(self._link_index).get_value()
        # int first: a numpy scalar compared with an IntEnum costs 5 us
        if int(link[self._fault]) != PlannerFault.NONE:
            return EventStatus.DidNothing()
        arrived = self._take_arrived_plans(context, discrete_state)
        status = self._update_plan_when_due(context, discrete_state)
        return None if arrived else status

    def _take_arrived_plans(self, context, discrete_state) -> bool:
        """Puts the newest arrived plan in use and counts the others; sets a
        fault for a planner that has ended or is a horizon late. Whether the
        state changed."""
        t = context.get_time()
        try:
            replies = self._planner.arrived()
        except PlannerStopped:
            discrete_state.get_mutable_value(self._link_index)[self._fault] = PlannerFault.STOPPED
            return True
        if not replies:
            oldest = context.get_discrete_state(self._link_index).get_value()[self._oldest_pending]
            if math.isnan(oldest):
                return False
            in_use = context.get_discrete_state(self._plan_index).get_value()
            if t - oldest <= self._config.horizon * in_use[self._plan_step] + 1e-9:
                return False
            discrete_state.get_mutable_value(self._link_index)[self._fault] = PlannerFault.NO_PLAN
            return True
        link = PlannerLinkVector(discrete_state.get_mutable_value(self._link_index))
        pending = discrete_state.get_mutable_value(self._pending_index)
        for plan, record in replies:
            stamp = plan[self._plan_time]
            # answered in order: the earlier requests pending were skipped for a newer one
            link.set_dropped(link.dropped() + int(np.count_nonzero(pending < stamp)))
            pending[pending <= stamp] = np.nan
            if stamp <= discrete_state.get_value(self._plan_index)[self._plan_time]:
                link.set_dropped(link.dropped() + 1)
                continue
            self._publish(
                discrete_state,
                plan,
                record.solve_time(),
                int(record.status()),
                int(record.num_variables()),
                record.update_time(),
            )
            latency = t - stamp
            link.set_delivered(link.delivered() + 1)
            link.set_late(link.late() + (1 if latency > plan[self._plan_step] + 1e-9 else 0))
            link.set_last_latency(latency)
            link.set_max_latency(max(link.max_latency(), latency))
        link.set_oldest_pending(np.nanmin(pending) if not np.isnan(pending).all() else np.nan)
        return True

    def _sample_request(self, context) -> tuple[MpcSnapshotVector, np.ndarray]:
        """The snapshot of this instant (what SnapshotPlanner plans from),
        and the contact surprises it holds."""
        snapshot = MpcSnapshotVector(horizon=self._config.horizon)
        surprise = self._sample_instant(context, snapshot)
        snapshot.set_command(self._command.Eval(context))
        snapshot.set_gait_timing(self._gait_timing.Eval(context))
        snapshot.set_leg_state(self._leg_state.Eval(context))
        return snapshot, surprise

    def _make_plan(self, context, discrete_state, request: MpcSnapshotVector, started: float) -> None:
        link = PlannerLinkVector(discrete_state.get_mutable_value(self._link_index))
        pending = discrete_state.get_mutable_value(self._pending_index)
        free = np.flatnonzero(np.isnan(pending))
        if len(free) == 0:
            link.set_fault(PlannerFault.NO_PLAN)  # a horizon's plans pending: the planner has fallen behind
            return
        if not self._planner.request(request.value()):
            link.set_fault(PlannerFault.STOPPED)
            return
        pending[free[0]] = request.time()
        link.set_requested(link.requested() + 1)
        link.set_oldest_pending(np.nanmin(pending))

    def _initialize_plan(self, context, discrete_state):
        # the first plan, before the robot moves, is waited for
        self._update_plan(context, discrete_state)
        self._wait_for_first_plan(context, discrete_state)

    def _wait_for_first_plan(self, context, discrete_state) -> None:
        try:
            replies = self._planner.arrived(timeout=FIRST_PLAN_TIMEOUT)
        except PlannerStopped:
            replies = []
        if not replies:
            raise PlannerStopped(f"the MPC planner process gave no first plan within {FIRST_PLAN_TIMEOUT:.0f} s")
        link = PlannerLinkVector(discrete_state.get_mutable_value(self._link_index))
        plan, record = replies[-1]
        self._publish(discrete_state, plan, record.solve_time(), int(record.status()), int(record.num_variables()), 0.0)
        link.set_delivered(len(replies))
        discrete_state.get_mutable_value(self._pending_index)[:] = np.nan
        link.set_oldest_pending(np.nan)

    def _update_fault_message(self, context, state):
        # a fault is for good (no tick acts after it): its message is written once
        values = context.get_discrete_state(self._link_index).get_value()
        fault = int(values[self._fault])
        if fault == PlannerFault.NONE or context.get_abstract_state(self._fault_message).get_value():
            return EventStatus.DidNothing()
        if fault == PlannerFault.STOPPED:
            message = f"the MPC planner process has stopped (exit code {self._planner.exit_code})"
        else:
            link = PlannerLinkVector(values)
            in_use = MpcPlanVector(context.get_discrete_state(self._plan_index).get_value())
            message = (
                f"no MPC plan within a horizon ({self._config.horizon * in_use.step():.3f} s) of the one asked "
                f"for at t = {link.oldest_pending():.3f} s: the planner has stopped answering"
            )
        state.get_mutable_abstract_state(self._fault_message).set_value(message)
        return EventStatus.Succeeded()


__all__ = ["AsynchronousMpc", "PlannerFault"]
