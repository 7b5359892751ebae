"""ContactDetector: which feet are on the ground, from the gait schedule,
the foot heights and the joint torques (cheetah3.estimation.contact_detection,
computed by the compiled core's ContactDetector), and the ground plane under
the robot from where the feet last stood.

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

from cheetah3 import _core
from cheetah3.estimation.contact_detection import ContactDetectionConfig, core_config
from cheetah3.robot.leg_kinematics import LegKinematics
from cheetah3.robot.robot_description import GRAVITY, NUM_LEGS, RobotDescription
from cheetah3.robot.robot_state import ROBOT_STATE_SIZE
from cheetah3.systems import gait_clock

# Layout of the discrete state (the core's ContactDetectorState), by name.
_LAYOUT = _core.DETECTOR_STATE_LAYOUT
_CONTACT = slice(*_LAYOUT["contact"])
_PROBABILITY = slice(*_LAYOUT["probability"])
_SCHEDULED = slice(*_LAYOUT["scheduled"])  # the scheduled contact the decisions were made under
_PLANE = slice(*_LAYOUT["plane"])
_INITIALIZED = _LAYOUT["initialized"][0]
_SIZE = _LAYOUT["size"]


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
        self._horizon = horizon
        kinematics = LegKinematics(description) if kinematics is None else kinematics
        self._detector = _core.ContactDetector(
            kinematics.core, core_config(config), description.foot_radius, period, GRAVITY
        )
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
        schedule = self._leg_schedule.Eval(context)
        self._detector.update(
            discrete_state.get_mutable_vector(self._state).get_mutable_value(),
            self._robot_state.Eval(context),
            schedule[gait_clock.CONTACT],
            schedule[gait_clock.PHASE],
            schedule[gait_clock.STANCE_DURATION],
            self._joint_torques.Eval(context),
        )
