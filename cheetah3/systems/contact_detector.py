"""ContactDetector: which feet are on the ground, from the gait schedule,
the foot heights and the joint torques (cheetah3.estimation.contact_detection),
and the ground plane under the robot from where the feet last stood.

Per leg, every control period:
  * scheduled stance: the foot is down once the fused probability passes
    one half; until then it is late, and it is put down anyway once a late
    foot has searched max_extension below its foothold; a foot that is down
    and then found well above the ground with no force under it (with
    early_liftoff) has lifted off early, and is up again until it lands;
  * scheduled swing: the foot is up, unless (with early_touchdown) from
    swing phase early_phase on
    and between early_min_height and early_height above the ground plane,
    the fused probability passes one half: an early touchdown;
  * either decision holds until the schedule itself changes.

Input ports:
  robot_state (37): the estimate (or ground truth).
  leg_schedule (30): from GaitClock.
  joint_torques (12): the torques the leg motors apply (N m: measured,
    from the motor currents; in simulation what the actuator model
    delivers of the LegController's command).
Output ports:
  contact (4): detected contact, 1 or 0, legs FR, FL, HR, HL (the
    schedule's own where it has changed since the last update, so that
    on-time feet switch without a period's delay).
  contact_probability (4): the fused probability.
  contact_surprise (4): +1 for a foot down early, -1 for one late (or
    lifted off early), 0 on schedule (for the MPC, which replans when a new surprise appears).
  leg_schedule (30): the clock's schedule with its contact states replaced
    by the detected ones (for the state estimator's trust in each leg).
  contact_schedule (4 k): the clock's horizon schedule, its first step
    corrected for the feet down early or late (for the MPC).
  ground_plane (3): (a, b, c) of z = a + b x + c y, world frame (m), through
    the contact points of the feet where they last stood.
"""

import numpy as np
from pydrake.systems.framework import BasicVector, LeafSystem

from cheetah3.estimation import contact_detection as detection
from cheetah3.estimation.contact_detection import ContactDetectionConfig
from cheetah3.robot.leg_kinematics import LegKinematics
from cheetah3.robot.robot_description import NUM_LEGS, RobotDescription
from cheetah3.robot.robot_state import ROBOT_STATE_SIZE, RobotState, skew
from cheetah3.systems import gait_clock

ACCELERATION_FILTER_TIME = 0.005  # s: low-pass on the differenced joint speeds

# Layout of the discrete state.
_CONTACT = slice(0, 4)
_PROBABILITY = slice(4, 8)
_SCHEDULED = slice(8, 12)  # the scheduled contact the decisions were made under
_STOOD = slice(12, 24)  # contact point of each foot where it last stood (world)
_PLANE = slice(24, 27)
_VELOCITY = slice(27, 39)  # joint speeds of the previous period
_ACCELERATION = slice(39, 51)  # filtered joint accelerations
_INITIALIZED = 51
_SIZE = 52


class ContactDetector(LeafSystem):
    __doc__ = __doc__

    def __init__(
        self,
        description: RobotDescription,
        config: ContactDetectionConfig,
        horizon: int,
        period: float,
        kinematics: LegKinematics | None = None,
    ):
        super().__init__()
        self._config = config
        self._period = period
        self._horizon = horizon
        self._foot_radius = description.foot_radius
        self._kinematics = LegKinematics(description) if kinematics is None else kinematics
        self._robot_state = self.DeclareVectorInputPort("robot_state", ROBOT_STATE_SIZE)
        self._leg_schedule = self.DeclareVectorInputPort("leg_schedule", gait_clock.LEG_SCHEDULE_SIZE)
        self._contact_schedule = self.DeclareVectorInputPort("contact_schedule", NUM_LEGS * horizon)
        self._joint_torques = self.DeclareVectorInputPort("joint_torques", 12)
        self._state = self.DeclareDiscreteState(BasicVector(np.zeros(_SIZE)))
        self.DeclarePeriodicDiscreteUpdateEvent(period, 0.0, self._update)
        ticket = {self.discrete_state_ticket(self._state)}
        ticket_and_schedule = ticket | {self._leg_schedule.ticket()}
        # the other outputs read this one's cached value
        self._contact_output = self.DeclareVectorOutputPort("contact", 4, self._calc_contact, ticket_and_schedule)
        self.DeclareVectorOutputPort("contact_probability", 4, self._calc_probability, ticket)
        self.DeclareVectorOutputPort("contact_surprise", 4, self._calc_surprise, ticket_and_schedule)
        self.DeclareVectorOutputPort(
            "leg_schedule",
            gait_clock.LEG_SCHEDULE_SIZE,
            self._calc_leg_schedule,
            ticket | {self._leg_schedule.ticket()},
        )
        self.DeclareVectorOutputPort(
            "contact_schedule",
            NUM_LEGS * horizon,
            self._calc_contact_schedule,
            ticket | {self._contact_schedule.ticket()},
        )
        self.DeclareVectorOutputPort("ground_plane", 3, self._calc_plane, ticket)

    def _values(self, context) -> np.ndarray:
        return context.get_discrete_state(self._state).get_value()

    def _calc_contact(self, context, output):
        """The detected contacts; where the schedule has changed since the
        last update (or before the first), the schedule's."""
        state = self._values(context)
        scheduled = self._leg_schedule.Eval(context)[gait_clock.CONTACT]
        if state[_INITIALIZED] < 0.5 or not self._config.enabled:
            output.SetFromVector(scheduled)
            return
        output.SetFromVector(np.where((scheduled > 0.5) == (state[_SCHEDULED] > 0.5), state[_CONTACT], scheduled))

    def _calc_surprise(self, context, output):
        scheduled = self._leg_schedule.Eval(context)[gait_clock.CONTACT] > 0.5
        output.SetFromVector((self._contact_output.Eval(context) > 0.5) * 1.0 - scheduled)

    def _calc_probability(self, context, output):
        output.SetFromVector(self._values(context)[_PROBABILITY])

    def _calc_leg_schedule(self, context, output):
        schedule = self._leg_schedule.Eval(context).copy()
        schedule[gait_clock.CONTACT] = self._contact_output.Eval(context)
        output.SetFromVector(schedule)

    def _calc_contact_schedule(self, context, output):
        # Only the early and late feet change the first step; the clock
        # samples its steps at their middles, which the others keep.
        schedule = self._contact_schedule.Eval(context).copy()
        scheduled = self._leg_schedule.Eval(context)[gait_clock.CONTACT] > 0.5
        detected = self._contact_output.Eval(context) > 0.5
        first = schedule[:NUM_LEGS]
        first[detected & ~scheduled] = 1.0
        first[scheduled & ~detected] = 0.0
        output.SetFromVector(schedule)

    def _calc_plane(self, context, output):
        output.SetFromVector(self._values(context)[_PLANE])

    def _update(self, context, discrete_state):
        state = self._values(context).copy()
        config = self._config
        robot_state = self._robot_state.Eval(context)
        torques = self._joint_torques.Eval(context)
        if not (np.all(np.isfinite(robot_state)) and np.all(np.isfinite(torques))):
            return  # a bad sample: hold the last decisions (the estimator flags it)
        robot = RobotState.from_vector(robot_state)
        schedule = self._leg_schedule.Eval(context)
        scheduled = schedule[gait_clock.CONTACT] > 0.5
        phase = schedule[gait_clock.PHASE]
        legs = self._kinematics.evaluate(robot.joint_positions, robot.joint_velocities, robot.gravity_in_body)
        rotation = robot.rotation
        contact_points = robot.position + legs.foot_positions @ rotation.T - [0.0, 0.0, self._foot_radius]
        if state[_INITIALIZED] < 0.5:
            # The robot starts standing: every foot on the ground.
            state[_STOOD] = contact_points.ravel()
            state[_PLANE] = detection.fit_ground_plane(contact_points)
            state[_VELOCITY] = robot.joint_velocities
            state[_CONTACT] = scheduled
            state[_SCHEDULED] = scheduled
            state[_INITIALIZED] = 1.0
        blend = self._period / (self._period + ACCELERATION_FILTER_TIME)
        accelerations = (robot.joint_velocities - state[_VELOCITY]) / self._period
        state[_ACCELERATION] += blend * (accelerations - state[_ACCELERATION])
        state[_VELOCITY] = robot.joint_velocities

        plane = state[_PLANE]
        heights = contact_points[:, 2] - detection.plane_height(plane, contact_points[:, 0], contact_points[:, 1])
        forces = detection.ground_forces(
            legs.jacobians,
            legs.operational_space_inertias,
            rotation,
            torques,
            legs.coriolis_gravity,
            state[_ACCELERATION],
        )
        probability = detection.fuse(
            detection.phase_probability(scheduled, phase, config.phase_sigma),
            detection.height_probability(heights, config.height_offset, config.height_sigma),
            detection.force_probability(forces[:, 2], config.force_threshold, config.force_sigma),
        )
        latched = (state[_CONTACT] > 0.5) & ((state[_SCHEDULED] > 0.5) == scheduled)
        overdue = phase * schedule[gait_clock.STANCE_DURATION] * config.late_touchdown_speed > config.max_extension
        touched = probability > 0.5
        early = touched & (phase >= config.early_phase) & config.early_touchdown
        early &= (heights > config.early_min_height) & (heights < config.early_height)
        airborne = (heights > config.liftoff_height) & (forces[:, 2] < config.force_threshold)
        lifted = airborne & ~overdue & config.early_liftoff
        detected = np.where(scheduled, ((latched | touched) & ~lifted) | overdue, latched | early)
        if not config.enabled:
            detected = scheduled
        # Where each foot stands still and loaded is the ground there. A foot
        # in stance that is still falling (the force estimate reads the
        # command for a few ms), or rising, would drag the plane with it and
        # never look lifted.
        relative = legs.foot_positions @ rotation.T
        foot_velocities = robot.linear_velocity + relative @ skew(robot.angular_velocity).T
        foot_velocities += legs.foot_velocities @ rotation.T
        still = np.einsum("li,li->l", foot_velocities, foot_velocities) < config.standing_speed**2
        stood = state[_STOOD].reshape(NUM_LEGS, 3)
        standing = detected & still & (forces[:, 2] > config.force_threshold)
        stood[standing] = contact_points[standing]
        state[_STOOD] = stood.ravel()
        state[_PLANE] = detection.fit_ground_plane(stood)
        state[_CONTACT] = detected
        state[_SCHEDULED] = scheduled
        state[_PROBABILITY] = probability
        discrete_state.get_mutable_vector(self._state).set_value(state)
