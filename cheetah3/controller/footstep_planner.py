"""FootstepPlanner: where each foot lands next (eq. 33)."""

from __future__ import annotations

import numpy as np
from pydrake.systems.framework import LeafSystem

from cheetah3 import _core
from cheetah3.controller_config import SwingConfig
from cheetah3.robot.robot_description import RobotDescription
from cheetah3.robot.robot_state import ROBOT_STATE_SIZE
from cheetah3.signals import GaitTimingVector, LegStateVector, OperatorCommandVector
from cheetah3.witness_functions import WithoutWitnessFunctions


class FootstepPlanner(WithoutWitnessFunctions, LeafSystem):
    """Input ports:
      robot_state (RobotStateVector).
      command (OperatorCommandVector).
      gait_timing (GaitTimingVector, from GaitClock): the schedule of this
        instant (each leg's time to its next touchdown, its stance time) and
        the gait's foothold offsets, which shift the nominal footholds.
      leg_state (LegStateVector, from LegController): its ground plane
        (contact detection's z = a + b x + c y), where the footholds are put.
    Output ports:
      footholds (12): next touchdown point of each foot, world frame (m),
        foot-sphere centres (one foot radius above the ground).
    """

    def __init__(self, description: RobotDescription, config: SwingConfig):
        super().__init__()
        self._hips = description.leg_plane_origins.copy()
        if config.stance_width is not None:
            self._hips[:, 1] = np.sign(self._hips[:, 1]) * config.stance_width / 2
        self._footholds = _core.FootholdPlanner(
            self._hips,
            config.velocity_feedback_gain,
            config.max_footstep_offset,
            description.foot_radius - config.touchdown_depth,
        )
        self._robot_state = self.DeclareVectorInputPort("robot_state", ROBOT_STATE_SIZE)
        self._command = self.DeclareVectorInputPort("command", OperatorCommandVector.size())
        self._gait_timing = self.DeclareVectorInputPort("gait_timing", GaitTimingVector.size())
        self._leg_state = self.DeclareVectorInputPort("leg_state", LegStateVector.size())
        inputs = (self._robot_state, self._command, self._gait_timing, self._leg_state)
        self.DeclareVectorOutputPort(
            "footholds",
            12,
            self._calc_footholds,
            prerequisites_of_calc={self.time_ticket(), *(port.ticket() for port in inputs)},
        )

    def _calc_footholds(self, context, output):
        # one call of the core (FootholdsOfInstant): once a plan, its code
        # runs cold, where each Python step costs several times its warm time
        self._footholds.footholds(
            self._robot_state.Eval(context),
            self._command.Eval(context),
            self._gait_timing.Eval(context),
            self._leg_state.Eval(context),
            context.get_time(),
            output.get_mutable_value(),
        )
