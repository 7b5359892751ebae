"""LegController: per leg, swing control (eq. 1-3) or ground-force control
(eq. 4) by the contact schedule, 12 joint torques every control period,
computed by the compiled core (cheetah3._core.LegControlLaw)."""

from __future__ import annotations

import numpy as np
from pydrake.systems.framework import BasicVector, LeafSystem

from cheetah3 import _core
from cheetah3.controller_config import ControllerConfig
from cheetah3.robot.leg_kinematics import LegKinematics
from cheetah3.robot.robot_description import GRAVITY, NUM_JOINTS, NUM_LEGS, RobotDescription
from cheetah3.robot.robot_state import ROBOT_STATE_SIZE
from cheetah3.systems import gait_clock


class LegController(LeafSystem):
    """Input ports:
      robot_state (37), leg_schedule (30, GaitClock), foot_forces (12,
      ConvexMpc, world-frame GRFs on the robot), footholds (12,
      FootstepPlanner, world frame), contact (4, ContactDetector: the
      detected contacts; a foot down earlier than scheduled is in stance at
      once, a foot not yet down when its stance begins keeps moving down at
      late_touchdown_speed from where its swing ended).
    Output ports:
      joint_torques (12): canonical joint order (N m), held for one period,
        clipped to the model's effort limits.
      swing_targets (12): world-frame swing-foot position references (m);
        the foot's current position for legs in stance.

    State: the torques; each foot's lift-off point and last contact state.
    `kinematics` may be shared with other systems (see LegKinematics).
    """

    def __init__(
        self, description: RobotDescription, config: ControllerConfig, kinematics: LegKinematics | None = None
    ):
        super().__init__()
        kinematics = LegKinematics(description) if kinematics is None else kinematics
        swing = config.swing
        self._law = _core.LegControlLaw(
            kinematics.core,
            np.asarray(swing.natural_frequency, dtype=float),
            swing.damping_ratio,
            swing.horizontal_ramp_fraction,
            config.stance.foot_damping,
            config.contact_detection.late_touchdown_speed,
            config.leg_control_period,
            GRAVITY,
            description.effort_limits,
            description.hip_positions - [0.0, 0.0, swing.raised_foot_depth],
        )
        self._robot_state = self.DeclareVectorInputPort("robot_state", ROBOT_STATE_SIZE)
        self._leg_schedule = self.DeclareVectorInputPort("leg_schedule", gait_clock.LEG_SCHEDULE_SIZE)
        self._foot_forces = self.DeclareVectorInputPort("foot_forces", 12)
        self._footholds = self.DeclareVectorInputPort("footholds", 12)
        self._contact = self.DeclareVectorInputPort("contact", NUM_LEGS)
        self._torque_index = self.DeclareDiscreteState(NUM_JOINTS)
        # Lift-off points (12, world) then last contact (4); contact starts at
        # -1 meaning "not yet seen", so the first update latches the feet.
        self._memory_index = self.DeclareDiscreteState(BasicVector(np.r_[np.zeros(12), -np.ones(NUM_LEGS)]))
        self._swing_target_index = self.DeclareDiscreteState(12)
        self.DeclarePeriodicDiscreteUpdateEvent(config.leg_control_period, 0.0, self._update)
        self.DeclareStateOutputPort("joint_torques", self._torque_index)
        self.DeclareStateOutputPort("swing_targets", self._swing_target_index)

    def _update(self, context, discrete_state):
        schedule = self._leg_schedule.Eval(context)
        memory = discrete_state.get_mutable_vector(self._memory_index).get_mutable_value()
        targets = discrete_state.get_mutable_vector(self._swing_target_index).get_mutable_value()
        torques = self._law.update(
            self._robot_state.Eval(context),
            schedule[gait_clock.CONTACT],
            schedule[gait_clock.PHASE],
            schedule[gait_clock.STANCE_DURATION],
            schedule[gait_clock.SWING_DURATION],
            schedule[gait_clock.SWING_HEIGHT],
            schedule[gait_clock.SWING_HORIZONTAL_FRACTION],
            self._foot_forces.Eval(context),
            self._footholds.Eval(context),
            self._contact.Eval(context),
            memory,
            targets,
        )
        discrete_state.get_mutable_vector(self._torque_index).set_value(torques)
