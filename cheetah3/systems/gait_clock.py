"""GaitClock: the contact schedule of the current gait, now and over the MPC
horizon (Sec. II-C: fixed-timing foot placement and lift-off)."""

from __future__ import annotations

import math

import numpy as np
from pydrake.systems.framework import LeafSystem

from cheetah3 import _core
from cheetah3.controller_config import SwingConfig
from cheetah3.gait.gait_table import NUM_LEGS, GaitTable

# Layout of the leg_schedule output (4 entries each, legs FR, FL, HR, HL).
CONTACT = slice(0, 4)
PHASE = slice(4, 8)
STANCE_DURATION = slice(8, 12)
SWING_DURATION = slice(12, 16)
TIME_TO_TOUCHDOWN = slice(16, 20)
SWING_HEIGHT = 20
FOOTHOLD_OFFSETS = slice(21, 29)
SWING_HORIZONTAL_FRACTION = 29
LEG_SCHEDULE_SIZE = 30

# Layout of the gait_timing output (the core's gait_timing), by name.
GAIT_TIMING = _core.GAIT_TIMING_LAYOUT
GAIT_TIMING_SIZE = GAIT_TIMING["size"]


def boundary_grid(gaits: list[GaitTable], period: float) -> float:
    """The greatest common divisor of the gaits' periods (s), in whole
    control periods; the control period itself where a gait's period is not
    a whole number of them."""
    ticks = [gait.period / period for gait in gaits]
    if any(abs(n - round(n)) > 1e-6 for n in ticks):
        return period
    return math.gcd(*(round(n) for n in ticks)) * period


class GaitClock(LeafSystem):
    """Phases of the legs from time and the current gait table.

    A requested gait change waits for the end of the current gait's cycle,
    so that a new gait always starts at the beginning of its own cycle (for
    the trot family, with the feet that just landed carrying the body); the
    contact schedule over the horizon already shows the change.

    Input ports:
      gait_index (1): which of the `gaits` given at construction is requested.
    Output ports:
      leg_schedule (30): contact state (1 stance, 0 swing), phase within the
        current stance or swing [0, 1), stance and swing durations (s), time to
        the next touchdown (s), each for the 4 legs; then the swing apex
        height (m); then the gait's foothold offsets, (x, y) per leg (m);
        then the part of the swing in which the foot covers its horizontal
        travel.
      contact_schedule (4 k): contact of each leg at each of the k MPC steps
        starting now, step-major.
      active_gait (2): index of the gait being executed and the time its
        first cycle began.
      gait_timing (14, layout GAIT_TIMING): the active gait's timing for the
        1 kHz leg controller, which computes the schedule of each tick from
        it: its first cycle's start, period, offsets and duty factors, swing
        height and horizontal fraction, MPC step and index. It changes only
        when the gait does.
      mpc_dt (1): the MPC step for the active gait (s): `fixed_mpc_dt` when
        given, else the gait's period / segments.
    State: the active gait's index and the time its first cycle began. They
    change only at a cycle's end, which the clock checks on the grid of
    `boundary_grid` (so its outputs that depend on the state alone are
    computed only then).
    """

    def __init__(
        self,
        gaits: list[GaitTable],
        horizon: int,
        fixed_mpc_dt: float | None,
        default_swing_height: float,
        period: float,
        default_horizontal_fraction: float = SwingConfig.horizontal_fraction,
    ):
        super().__init__()
        if not gaits:
            raise ValueError("GaitClock needs at least one gait table")
        self._gaits = list(gaits)
        self._horizon = horizon
        self._fixed_mpc_dt = fixed_mpc_dt
        self._default_swing_height = default_swing_height
        self._default_horizontal_fraction = default_horizontal_fraction
        # each gait's leg_schedule with its constant entries filled in
        self._schedule_templates = [self._schedule_template(gait) for gait in self._gaits]
        self._gait_index = self.DeclareVectorInputPort("gait_index", 1)
        self._state_index = self.DeclareDiscreteState(2)  # active gait, cycle start time
        # A requested change takes effect at the end of the active gait's
        # cycle; every gait starts at such an end (the first at 0), so the
        # ends all lie on the grid of the greatest common divisor of the
        # gaits' periods: the clock checks there, not every control period.
        self.DeclarePeriodicDiscreteUpdateEvent(boundary_grid(self._gaits, period), 0.0, self._update_active_gait)
        prerequisites = {self.time_ticket(), self._gait_index.ticket(), self.discrete_state_ticket(self._state_index)}
        self.DeclareVectorOutputPort(
            "leg_schedule", LEG_SCHEDULE_SIZE, self._calc_leg_schedule, prerequisites_of_calc=prerequisites
        )
        self.DeclareVectorOutputPort(
            "contact_schedule", NUM_LEGS * horizon, self._calc_contact_schedule, prerequisites_of_calc=prerequisites
        )
        self.DeclareStateOutputPort("active_gait", self._state_index)
        self.DeclareVectorOutputPort(
            "gait_timing",
            GAIT_TIMING_SIZE,
            self._calc_gait_timing,
            prerequisites_of_calc={self.discrete_state_ticket(self._state_index)},
        )
        self.DeclareVectorOutputPort(
            "mpc_dt",
            1,
            lambda context, output: output.SetAtIndex(0, self._mpc_dt(context)),
            prerequisites_of_calc={self.discrete_state_ticket(self._state_index)},
        )

    def _schedule_template(self, gait: GaitTable) -> np.ndarray:
        template = np.zeros(LEG_SCHEDULE_SIZE)
        template[STANCE_DURATION] = gait.stance_durations
        template[SWING_DURATION] = gait.swing_durations
        template[SWING_HEIGHT] = self._default_swing_height if gait.swing_height is None else gait.swing_height
        template[FOOTHOLD_OFFSETS] = gait.foothold_offset_array.ravel()
        fraction = gait.swing_horizontal_fraction
        template[SWING_HORIZONTAL_FRACTION] = self._default_horizontal_fraction if fraction is None else fraction
        return template

    def _calc_gait_timing(self, context, output):
        active, start = self._active(context)
        gait = self._gaits[active]
        template = self._schedule_templates[active]
        timing = np.zeros(GAIT_TIMING_SIZE)
        period, offsets, duty_factors = gait.timing()
        timing[GAIT_TIMING["cycle_start"][0]] = start
        timing[GAIT_TIMING["period"][0]] = period
        timing[slice(*GAIT_TIMING["offsets"])] = offsets
        timing[slice(*GAIT_TIMING["duty_factors"])] = duty_factors
        timing[GAIT_TIMING["swing_height"][0]] = template[SWING_HEIGHT]
        timing[GAIT_TIMING["horizontal_fraction"][0]] = template[SWING_HORIZONTAL_FRACTION]
        timing[GAIT_TIMING["mpc_step"][0]] = self._mpc_dt(context)
        timing[GAIT_TIMING["gait_index"][0]] = active
        output.SetFromVector(timing)

    def _mpc_dt(self, context) -> float:
        if self._fixed_mpc_dt is not None:
            return self._fixed_mpc_dt
        return self._gaits[self._active(context)[0]].mpc_dt

    def _requested(self, context) -> int:
        index = int(self._gait_index.Eval(context)[0])
        if not 0 <= index < len(self._gaits):
            raise ValueError(f"gait_index {index} is not one of the {len(self._gaits)} gaits of this GaitClock")
        return index

    def _active(self, context) -> tuple[int, float]:
        active, start = context.get_discrete_state(self._state_index).get_value().tolist()
        return int(active), start

    def _next_boundary(self, context) -> float:
        """End of the active gait's current cycle (s)."""
        active, start = self._active(context)
        period = self._gaits[active].period
        return start + period * math.ceil((context.get_time() - start) / period - 1e-9)

    def _update_active_gait(self, context, discrete_state):
        active, _ = self._active(context)
        requested = self._requested(context)
        t = context.get_time()
        if requested != active and t >= self._next_boundary(context) - 1e-9:
            discrete_state.get_mutable_vector(self._state_index).set_value([requested, t])

    def _calc_leg_schedule(self, context, output):
        active, start = self._active(context)
        schedule = self._schedule_templates[active].copy()
        schedule[CONTACT], schedule[PHASE], schedule[TIME_TO_TOUCHDOWN] = self._gaits[active].leg_state(
            context.get_time() - start
        )
        output.SetFromVector(schedule)

    def _calc_contact_schedule(self, context, output):
        active, start = self._active(context)
        requested = self._requested(context)
        times = context.get_time() + self._mpc_dt(context) * (np.arange(self._horizon) + 0.5)
        schedule = self._gaits[active].contacts_at(times - start)
        if requested != active:
            boundary = self._next_boundary(context)
            later = times >= boundary
            schedule[later] = self._gaits[requested].contacts_at(times[later] - boundary)
        output.SetFromVector(schedule.ravel())
