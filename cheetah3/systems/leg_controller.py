"""LegController: per leg, swing control (eq. 1-3) or ground-force control
(eq. 4) by the contact schedule, 12 joint torques every control period."""

from __future__ import annotations

import numpy as np
from pydrake.systems.framework import BasicVector, LeafSystem

from cheetah3.controller_config import ControllerConfig
from cheetah3.legs.stance_controller import StanceController
from cheetah3.legs.swing_leg_controller import SwingLegController
from cheetah3.legs.swing_trajectory import swing_trajectory
from cheetah3.robot.leg_kinematics import LegKinematics
from cheetah3.robot.robot_description import NUM_JOINTS, NUM_LEGS, RobotDescription
from cheetah3.robot.robot_state import ROBOT_STATE_SIZE, RobotState, skew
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
        self._late_speed = config.contact_detection.late_touchdown_speed
        self._period = config.leg_control_period
        self._ramp_fraction = config.swing.horizontal_ramp_fraction
        self._description = description
        self._swing = SwingLegController(config.swing.natural_frequency, config.swing.damping_ratio)
        self._stance = StanceController(config.stance.foot_damping)
        self._kinematics = LegKinematics(description) if kinematics is None else kinematics
        self._effort_limits = description.effort_limits
        self._raised_foot = description.hip_positions - [0.0, 0.0, config.swing.raised_foot_depth]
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
        robot = RobotState.from_vector(self._robot_state.Eval(context))
        schedule = self._leg_schedule.Eval(context)
        legs = self._kinematics.evaluate(robot.joint_positions, robot.joint_velocities, robot.gravity_in_body)
        rotation = robot.rotation
        feet_world = robot.position + legs.foot_positions @ rotation.T

        memory = context.get_discrete_state(self._memory_index).get_value()
        liftoff = memory[:12].reshape(NUM_LEGS, 3).copy()
        last_contact = memory[12:]
        contact = self._contact.Eval(context) > 0.5
        late = (schedule[gait_clock.CONTACT] > 0.5) & ~contact
        # A foot's swing starts where it was when it left the ground.
        latch = (last_contact != 0.0) & ~contact
        liftoff[latch] = feet_world[latch]

        p_ref, v_ref, a_ref = swing_trajectory(
            liftoff,
            self._footholds.Eval(context).reshape(NUM_LEGS, 3),
            schedule[gait_clock.SWING_HEIGHT],
            schedule[gait_clock.PHASE],
            schedule[gait_clock.SWING_DURATION],
            schedule[gait_clock.SWING_HORIZONTAL_FRACTION],
            self._ramp_fraction,
        )
        omega = robot.angular_velocity
        # How each foot moves relative to the body while it stands still.
        feet_relative = feet_world - robot.position
        planted = -(robot.linear_velocity + feet_relative @ skew(omega).T) @ rotation
        stance_torques = self._stance.torques(
            legs, rotation, self._foot_forces.Eval(context).reshape(NUM_LEGS, 3), planted
        )
        relative = p_ref - robot.position
        # Body-frame references relative to the (moving, turning) body.
        p_body = relative @ rotation
        omega_cross_relative = relative @ skew(omega).T
        v_body = (v_ref - robot.linear_velocity - omega_cross_relative) @ rotation
        a_body = a_ref @ rotation
        # A leg that never touches down in this gait (the raised leg of the
        # 3-legged gait) is held still below its hip instead.
        raised = schedule[gait_clock.STANCE_DURATION] <= 0.0
        if np.any(raised):
            p_body[raised] = self._raised_foot[raised]
            v_body[raised] = 0.0
            a_body[raised] = 0.0
            p_ref[raised] = robot.position + self._raised_foot[raised] @ rotation.T
        if np.any(late):
            # A late foot goes on down from where its swing target last was.
            previous = context.get_discrete_state(self._swing_target_index).get_value().reshape(NUM_LEGS, 3)
            down = np.array([0.0, 0.0, -self._late_speed])
            p_ref[late] = previous[late] + down * self._period
            relative_late = p_ref[late] - robot.position
            p_body[late] = relative_late @ rotation
            v_body[late] = (down - robot.linear_velocity - relative_late @ skew(omega).T) @ rotation
            a_body[late] = 0.0
        swing_torques = self._swing.torques(legs, p_body, v_body, a_body)

        torques = np.where(contact[:, None], stance_torques, swing_torques).ravel()
        discrete_state.get_mutable_vector(self._torque_index).set_value(
            np.minimum(np.maximum(torques, -self._effort_limits), self._effort_limits)
        )
        discrete_state.get_mutable_vector(self._memory_index).set_value(
            np.concatenate([liftoff.ravel(), contact.astype(float)])
        )
        targets = np.where(contact[:, None], feet_world, p_ref)
        discrete_state.get_mutable_vector(self._swing_target_index).set_value(targets.ravel())
