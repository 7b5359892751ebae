"""GaitClock: the contact schedule of the current gait, now and over the MPC
horizon (Sec. II-C: fixed-timing foot placement and lift-off)."""

from __future__ import annotations

import numpy as np
from pydrake.systems.framework import LeafSystem

from cheetah3.gait.gait_table import NUM_LEGS, GaitTable

# Layout of the leg_schedule output (4 entries each, legs FR, FL, HR, HL).
CONTACT = slice(0, 4)
PHASE = slice(4, 8)
STANCE_DURATION = slice(8, 12)
SWING_DURATION = slice(12, 16)
TIME_TO_TOUCHDOWN = slice(16, 20)
SWING_HEIGHT = 20
LEG_SCHEDULE_SIZE = 21


class GaitClock(LeafSystem):
    """Phases of the legs from time and the current gait table.

    Input ports:
      gait_index (1): which of the `gaits` given at construction is active.
    Output ports:
      leg_schedule (21): contact state (1 stance, 0 swing), phase within the
        current stance or swing [0, 1), stance and swing durations (s), time to
        the next touchdown (s), each for the 4 legs; then the swing apex
        height (m).
      contact_schedule (4 k): contact of each leg at each of the k MPC steps
        starting now, step-major.
    """

    def __init__(self, gaits: list[GaitTable], horizon: int, mpc_dt: float, default_swing_height: float):
        super().__init__()
        if not gaits:
            raise ValueError("GaitClock needs at least one gait table")
        self._gaits = list(gaits)
        self._horizon = horizon
        self._mpc_dt = mpc_dt
        self._default_swing_height = default_swing_height
        self._gait_index = self.DeclareVectorInputPort("gait_index", 1)
        prerequisites = {self.time_ticket(), self._gait_index.ticket()}
        self.DeclareVectorOutputPort(
            "leg_schedule", LEG_SCHEDULE_SIZE, self._calc_leg_schedule, prerequisites_of_calc=prerequisites
        )
        self.DeclareVectorOutputPort(
            "contact_schedule", NUM_LEGS * horizon, self._calc_contact_schedule, prerequisites_of_calc=prerequisites
        )

    def _gait(self, context) -> GaitTable:
        index = int(self._gait_index.Eval(context)[0])
        if not 0 <= index < len(self._gaits):
            raise ValueError(f"gait_index {index} is not one of the {len(self._gaits)} gaits of this GaitClock")
        return self._gaits[index]

    def _calc_leg_schedule(self, context, output):
        gait = self._gait(context)
        contact, phase, time_to_touchdown = gait.leg_state(context.get_time())
        height = self._default_swing_height if gait.swing_height is None else gait.swing_height
        output.SetFromVector(
            np.concatenate([contact, phase, gait.stance_durations, gait.swing_durations, time_to_touchdown, [height]])
        )

    def _calc_contact_schedule(self, context, output):
        gait = self._gait(context)
        output.SetFromVector(gait.contact_schedule(context.get_time(), self._mpc_dt, self._horizon).ravel())
