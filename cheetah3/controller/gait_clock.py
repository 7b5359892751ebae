"""GaitClock: the contact schedule of the current gait, now and over the MPC
horizon (Sec. II-C: fixed-timing foot placement and lift-off)."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import EventStatus, LeafSystem

from cheetah3 import _core
from cheetah3.controller_config import SwingConfig
from cheetah3.gait.gait_table import NUM_LEGS, GaitTable
from cheetah3.signals import GaitTimingVector
from cheetah3.state_groups import DeclaresState
from cheetah3.witness_functions import WithoutWitnessFunctions


@dataclasses.dataclass(frozen=True)
class ActiveGait:
    """The gait being executed: its index in the clock's gaits, when its
    first cycle began (s), and the phase of its table it began at (a
    fraction of its period; 0: the table's start, see GaitClock)."""

    index: int
    cycle_start: float
    phase: float = 0.0


def boundary_grid(gaits: list[GaitTable], period: float) -> float:
    """The greatest common divisor of the gaits' periods (s), in whole
    control periods; the control period itself where a gait's period is not
    a whole number of them."""
    ticks = [gait.period / period for gait in gaits]
    if any(abs(n - round(n)) > 1e-6 for n in ticks):
        return period
    return math.gcd(*(round(n) for n in ticks)) * period


def entry_phase(outgoing: GaitTable, incoming: GaitTable) -> float:
    """The phase (a fraction of its period) `incoming` begins at after
    `outgoing`: where its swing begins for the first leg that `outgoing`
    holds up (duty factor 0) and `incoming` puts down; else 0, the start of
    its table."""
    _, _, held = outgoing.timing()
    _, offsets, duty_factors = incoming.timing()
    for leg in range(NUM_LEGS):
        if held[leg] <= 0.0 < duty_factors[leg]:
            return float(np.mod(offsets[leg] + duty_factors[leg], 1.0))
    return 0.0


class GaitClock(DeclaresState, WithoutWitnessFunctions, LeafSystem):
    """Phases of the legs from time and the current gait table.

    A requested gait change waits for the end of the current gait's cycle,
    so that a new gait always starts at the beginning of its own cycle (for
    the trot family, with the feet that just landed carrying the body); the
    contact schedule over the horizon already shows the change. A leg that
    the current gait holds up (it never touches down: the three-legged
    gait's) cannot be on the ground at once: the new gait then begins at
    the phase of its table where that leg's swing begins (`entry_phase`),
    so that it swings down to its foothold (from the three-legged gait to
    the trot: the raised foot and the one lifting off swing, the two that
    carry the body stand on). Its cycles still count from the switch.

    Input ports:
      gait_index (abstract int): which of the `gaits` given at construction
        is requested.
    Output ports:
      gait_timing (GaitTimingVector): the active gait's timing, from which
        the 1 kHz leg controller and the footstep planner compute each
        instant's schedule: its first cycle's start, period, offsets and
        duty factors, swing height and horizontal fraction, MPC step and
        foothold offsets. It changes only when the gait does.
      contact_schedule (4 k): contact of each leg at each of the k MPC steps
        starting now (each sampled at its middle), step-major.
      active_gait (abstract ActiveGait): the gait being executed.
    State (abstract): the ActiveGait. It changes only at a cycle's end,
    which the clock checks on the grid of `boundary_grid` (so its outputs
    that depend on the state alone are computed only then).
    """

    def __init__(
        self,
        gaits: list[GaitTable],
        horizon: int,
        fixed_mpc_step: float | None,
        default_swing_height: float,
        period: float,
        default_horizontal_fraction: float = SwingConfig.horizontal_fraction,
        default_mpc_steps: int | None = None,
    ):
        super().__init__()
        if not gaits:
            raise ValueError("GaitClock needs at least one gait table")
        self._gaits = list(gaits)
        self._horizon = horizon
        self._fixed_mpc_step = fixed_mpc_step
        # each gait's timing with its constant entries filled in
        default_mpc_steps = horizon if default_mpc_steps is None else default_mpc_steps
        for gait in gaits:
            if fixed_mpc_step is None and gait.horizon is not None and gait.horizon > horizon:
                raise ValueError(f"gait {gait.name}: its horizon of {gait.horizon} steps exceeds the MPC's {horizon}")
        self._timings = [
            self._timing_template(gait, default_swing_height, default_horizontal_fraction, default_mpc_steps)
            for gait in gaits
        ]
        self._entry_phases = [[entry_phase(outgoing, incoming) for incoming in gaits] for outgoing in gaits]
        periods, offsets, duty_factors = zip(*(gait.timing() for gait in gaits), strict=True)
        self._schedules = _core.GaitSchedules(np.array(periods), np.concatenate(offsets), np.concatenate(duty_factors))
        self._gait_index = self.DeclareAbstractInputPort("gait_index", AbstractValue.Make(0))
        self._active_index = self.declare_abstract_state("active_gait", AbstractValue.Make(ActiveGait(0, 0.0)))
        # A requested change takes effect at the end of the active gait's
        # cycle; every gait starts at such an end (the first at 0), so the
        # ends all lie on the grid of the greatest common divisor of the
        # gaits' periods: the clock checks there, not every control period.
        self.DeclarePeriodicUnrestrictedUpdateEvent(boundary_grid(self._gaits, period), 0.0, self._update_active_gait)
        state_ticket = {self.abstract_state_ticket(self._active_index)}
        prerequisites = {self.time_ticket(), self._gait_index.ticket(), *state_ticket}
        self.DeclareVectorOutputPort(
            "gait_timing", GaitTimingVector.size(), self._calc_gait_timing, prerequisites_of_calc=state_ticket
        )
        self.DeclareVectorOutputPort(
            "contact_schedule", NUM_LEGS * horizon, self._calc_contact_schedule, prerequisites_of_calc=prerequisites
        )
        self.DeclareStateOutputPort("active_gait", self._active_index)

    def _timing_template(
        self, gait: GaitTable, swing_height: float, horizontal_fraction: float, mpc_steps: int
    ) -> GaitTimingVector:
        timing = GaitTimingVector()
        # a fixed MPC step (mpc.step) is every gait's, and so is the horizon then
        own = gait.horizon is not None and self._fixed_mpc_step is None
        timing.set_mpc_steps(gait.horizon if own else mpc_steps)
        period, offsets, duty_factors = gait.timing()
        timing.set_period(period)
        timing.set_offsets(offsets)
        timing.set_duty_factors(duty_factors)
        timing.set_swing_height(swing_height if gait.swing_height is None else gait.swing_height)
        fraction = gait.swing_horizontal_fraction
        timing.set_horizontal_fraction(horizontal_fraction if fraction is None else fraction)
        timing.set_foothold_offsets(gait.foothold_offset_array.ravel())
        return timing

    def _calc_gait_timing(self, context, output):
        active = self._active(context)
        timing = GaitTimingVector(self._timings[active.index].value().copy())
        timing.set_cycle_start(active.cycle_start)
        if active.phase:  # begun part-way through its table: every leg's offset moves back by that
            timing.set_offsets(np.mod(timing.offsets() - active.phase, 1.0))
        timing.set_mpc_step(self._mpc_step(active.index))
        output.SetFromVector(timing.value())

    def _mpc_step(self, index: int) -> float:
        return self._gaits[index].mpc_step if self._fixed_mpc_step is None else self._fixed_mpc_step

    def _requested(self, context) -> int:
        index = self._gait_index.Eval(context)
        if not 0 <= index < len(self._gaits):
            raise ValueError(f"gait_index {index} is not one of the {len(self._gaits)} gaits of this GaitClock")
        return index

    def _active(self, context) -> ActiveGait:
        return context.get_abstract_state(self._active_index).get_value()

    def _next_boundary(self, context) -> float:
        """End of the active gait's current cycle (s)."""
        active = self._active(context)
        period = self._gaits[active.index].period
        return active.cycle_start + period * math.ceil((context.get_time() - active.cycle_start) / period - 1e-9)

    def _update_active_gait(self, context, state):
        requested = self._requested(context)
        t = context.get_time()
        if requested == self._active(context).index or t < self._next_boundary(context) - 1e-9:
            return EventStatus.DidNothing()
        phase = self._entry_phases[self._active(context).index][requested]
        state.get_mutable_abstract_state(self._active_index).set_value(ActiveGait(requested, t, phase))
        return EventStatus.Succeeded()

    def _calc_contact_schedule(self, context, output):
        # one call of the core (GaitSchedules): once a plan, its code runs
        # cold, where each Python step costs several times its warm time
        active = self._active(context)
        requested = self._requested(context)
        incoming, boundary, entered = -1, math.inf, 0.0
        if requested != active.index:
            incoming, boundary = requested, self._next_boundary(context)
            entered = boundary - self._entry_phases[active.index][requested] * self._gaits[requested].period
        self._schedules.contact_schedule(
            active.index,
            active.cycle_start,
            active.phase * self._gaits[active.index].period,
            incoming,
            boundary,
            entered,
            context.get_time(),
            self._mpc_step(active.index),
            output.get_mutable_value(),
        )


__all__ = ["ActiveGait", "GaitClock", "boundary_grid", "entry_phase"]
