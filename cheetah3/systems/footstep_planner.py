"""FootstepPlanner: where each foot lands next (eq. 33)."""

from __future__ import annotations

import numpy as np
from pydrake.systems.framework import LeafSystem

from cheetah3.controller_config import SwingConfig
from cheetah3.estimation.contact_detection import plane_height
from cheetah3.legs.footstep_planner import footstep_targets
from cheetah3.robot.robot_description import RobotDescription
from cheetah3.robot.robot_state import LINEAR_VELOCITY, POSITION, QUATERNION, ROBOT_STATE_SIZE, yaw_from_quaternion
from cheetah3.systems import gait_clock


class FootstepPlanner(LeafSystem):
    """Input ports:
      robot_state (37), command (4), leg_schedule (30, from GaitClock; its
        foothold offsets shift the nominal footholds), ground_plane (3,
        LegController's contact detection: z = a + b x + c y, where the footholds are put).
    Output ports:
      footholds (12): next touchdown point of each foot, world frame (m),
        foot-sphere centres (one foot radius above the ground).
    """

    def __init__(self, description: RobotDescription, config: SwingConfig):
        super().__init__()
        self._hips = description.leg_plane_origins.copy()
        if config.stance_width is not None:
            self._hips[:, 1] = np.sign(self._hips[:, 1]) * config.stance_width / 2
        self._config = config
        self._foot_height = description.foot_radius - config.touchdown_depth
        self._robot_state = self.DeclareVectorInputPort("robot_state", ROBOT_STATE_SIZE)
        self._command = self.DeclareVectorInputPort("command", 4)
        self._leg_schedule = self.DeclareVectorInputPort("leg_schedule", gait_clock.LEG_SCHEDULE_SIZE)
        self._ground_plane = self.DeclareVectorInputPort("ground_plane", 3)
        inputs = (self._robot_state, self._command, self._leg_schedule, self._ground_plane)
        self.DeclareVectorOutputPort(
            "footholds", 12, self._calc_footholds, prerequisites_of_calc={port.ticket() for port in inputs}
        )

    def _offsets(self, schedule: np.ndarray) -> np.ndarray:
        """(4, 3) the gait's foothold offsets (x, y per leg), with z = 0."""
        offsets = np.zeros((4, 3))
        offsets[:, :2] = schedule[gait_clock.FOOTHOLD_OFFSETS].reshape(4, 2)
        return offsets

    def _calc_footholds(self, context, output):
        state = self._robot_state.Eval(context)
        command = self._command.Eval(context)
        schedule = self._leg_schedule.Eval(context)
        targets = footstep_targets(
            state[POSITION],
            yaw_from_quaternion(state[QUATERNION]),
            state[LINEAR_VELOCITY],
            command[:2],
            command[2],
            self._hips + self._offsets(schedule),
            schedule[gait_clock.TIME_TO_TOUCHDOWN],
            schedule[gait_clock.STANCE_DURATION],
            self._config.velocity_feedback_gain,
            self._config.max_footstep_offset,
        )
        targets[:, 2] = plane_height(self._ground_plane.Eval(context), targets[:, 0], targets[:, 1]) + self._foot_height
        output.SetFromVector(targets.ravel())
