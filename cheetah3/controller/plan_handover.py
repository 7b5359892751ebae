"""PlanHandover: the MPC's plans reach the leg controller `latency` seconds
after the instant they were sampled at, as on a robot whose MPC computes
beside the 1 kHz loop (the paper's Fig. 2: plans at 25-50 Hz, legs at
1 kHz). A plan is stamped with its sample time (MpcPlanVector's time); the
leg controller indexes it by time into the horizon, so that a plan that
arrives late is used from the step the robot is in by then.

A plan sampled at t is used from the first leg-control tick at or after
t + latency, and never before t + 2 ticks (without a handover, a plan is
used from the tick after it is made). Deterministic: the plans in flight
are discrete state. The first plan (made at initialisation, before the
robot moves) is in use from the start.

Input port:
  plan (MpcPlanVector, horizon k): the MPC's newest plan.
Output port:
  plan (MpcPlanVector, horizon k): the newest plan that has arrived.
Discrete state: the plan in use, and a ring of the plans in flight (their
arrival times and values), as many as one a tick for `latency` can hold.
"""

from __future__ import annotations

import math

import numpy as np
from pydrake.systems.framework import EventStatus, LeafSystem

from cheetah3.controller.mpc_cadence import PLAN_HELD
from cheetah3.signals import MpcPlanVector
from cheetah3.state_groups import DeclaresState, Held
from cheetah3.witness_functions import WithoutWitnessFunctions


class PlanHandover(DeclaresState, WithoutWitnessFunctions, LeafSystem):
    """See the module docstring. `period`: the leg controller's tick (s), at
    which plans are taken in and handed over."""

    def __init__(self, horizon: int, latency: float, period: float):
        super().__init__()
        if not latency > 0:
            raise ValueError(f"mpc.latency: a handover needs a positive latency, got {latency}")
        self._latency = float(latency)
        self._period = float(period)
        size = MpcPlanVector.size(horizon)
        self._size = size
        self._capacity = int(math.ceil(latency / period - 1e-9)) + 1
        self._input = self.DeclareVectorInputPort("plan", size)
        in_use = MpcPlanVector(np.full(size, np.nan), horizon=horizon)
        self._in_use = self.declare_discrete_state("plan", in_use, "decision", PLAN_HELD)
        # per slot: arrival time (NaN: empty), then the plan; replaced as the MPC plans
        in_flight = np.full(self._capacity * (1 + size), np.nan)
        self._in_flight = self.declare_discrete_state("in_flight", in_flight, Held("value", carried=False))
        self._time = MpcPlanVector.slice("time", horizon)
        self.DeclareInitializationDiscreteUpdateEvent(self._take_first_plan)
        self.DeclarePeriodicDiscreteUpdateEvent(period, 0.0, self._hand_over)
        self.DeclareStateOutputPort("plan", self._in_use)

    @property
    def latency(self) -> float:
        return self._latency

    def _slots(self, values: np.ndarray) -> np.ndarray:
        return values.reshape(self._capacity, 1 + self._size)

    def _take_first_plan(self, context, discrete_state):
        discrete_state.get_mutable_value(self._in_use)[:] = self._input.Eval(context)

    def _hand_over(self, context, discrete_state):
        plan = self._input.Eval(context)
        t = context.get_time()
        in_use = context.get_discrete_state(self._in_use).get_value()
        slots = self._slots(context.get_discrete_state(self._in_flight).get_value())
        stamp = plan[self._time][0]
        known = (stamp == in_use[self._time][0]) or bool(np.any(slots[:, 1 + self._time.start] == stamp))
        # released a tick before its arrival: the leg controller reads it at
        # its next tick, the arrival
        due = slots[:, 0] <= t + self._period + 1e-9
        if (known or not np.isfinite(stamp)) and not due.any():
            return EventStatus.DidNothing()
        new_slots = self._slots(discrete_state.get_mutable_value(self._in_flight))
        if not known and np.isfinite(stamp):
            free = np.flatnonzero(np.isnan(slots[:, 0]))
            if len(free) == 0:
                raise RuntimeError("PlanHandover: more plans in flight than one a tick for the latency")
            new_slots[free[0], 0] = stamp + self._latency
            new_slots[free[0], 1:] = plan
            due = new_slots[:, 0] <= t + self._period + 1e-9
        if due.any():
            newest = int(np.flatnonzero(due)[np.argmax(new_slots[due, 1 + self._time.start])])
            discrete_state.get_mutable_value(self._in_use)[:] = new_slots[newest, 1:]
            new_slots[due] = np.nan
        return None
