"""StateEstimator: the robot state from what a real robot senses (Sec. I):
the IMU, the joint encoders and the contact schedule.

Orientation and angular velocity come from the IMU (as in the MIT code, which
uses the IMU's own attitude). Body position and velocity come from the
linear Kalman filter of cheetah3.estimation.position_velocity_filter, fed
with the IMU acceleration and the stance legs' kinematics; the filter's
state and covariance live in the system's discrete state. A sample with a
non-finite value is rejected: the estimate is held and the rejection counted
in the state (and in `rejected_samples`, for metrics).

Input ports:
  imu (10): see cheetah3.systems.simulated_sensors.
  joint_encoders (24): joint positions then velocities.
  leg_schedule (30): from GaitClock (contact states and phases).
Output ports:
  robot_state (37): the same layout as the ground truth.
"""

import numpy as np
from pydrake.systems.framework import BasicVector, LeafSystem

from cheetah3.estimation.position_velocity_filter import (
    STATE_SIZE as FILTER_SIZE,
)
from cheetah3.estimation.position_velocity_filter import (
    FilterNoise,
    PositionVelocityFilter,
    contact_trust,
    slip_trust,
)
from cheetah3.robot.leg_kinematics import LegKinematics
from cheetah3.robot.robot_description import GRAVITY, RobotDescription
from cheetah3.robot.robot_state import ROBOT_STATE_SIZE, rotation_from_quaternion, skew
from cheetah3.systems import gait_clock
from cheetah3.systems.simulated_sensors import IMU_ACCELEROMETER, IMU_GYRO, IMU_QUATERNION, IMU_SIZE

# Layout of the estimator's discrete state.
_OUT = slice(0, ROBOT_STATE_SIZE)
_X = slice(ROBOT_STATE_SIZE, ROBOT_STATE_SIZE + FILTER_SIZE)
_P = slice(_X.stop, _X.stop + FILTER_SIZE * FILTER_SIZE)
_INITIALIZED = _P.stop
_REJECTED = _P.stop + 1


class StateEstimator(LeafSystem):
    def __init__(self, description: RobotDescription, period: float, noise: FilterNoise | None = None):
        super().__init__()
        self._description = description
        self._kinematics = LegKinematics(description)
        self._filter = PositionVelocityFilter(period, noise)
        self._gravity = np.array([0.0, 0.0, GRAVITY])
        self._imu = self.DeclareVectorInputPort("imu", IMU_SIZE)
        self._encoders = self.DeclareVectorInputPort("joint_encoders", 24)
        self._schedule = self.DeclareVectorInputPort("leg_schedule", gait_clock.LEG_SCHEDULE_SIZE)
        initial = np.zeros(_REJECTED + 1)
        initial[0] = 1.0
        self._state = self.DeclareDiscreteState(BasicVector(initial))
        self.DeclarePeriodicDiscreteUpdateEvent(period, 0.0, self._update)
        self.DeclareInitializationDiscreteUpdateEvent(self._update)
        self.DeclareVectorOutputPort(
            "robot_state",
            ROBOT_STATE_SIZE,
            self._calc_robot_state,
            {self.discrete_state_ticket(self._state), self._imu.ticket(), self._encoders.ticket()},
        )

    def rejected_samples(self, context) -> int:
        """How many sensor samples were rejected as non-finite."""
        return int(self.GetMyContextFromRoot(context).get_discrete_state(self._state).get_value()[_REJECTED])

    def _calc_robot_state(self, context, output):
        state = context.get_discrete_state(self._state).get_value()
        if state[_INITIALIZED] < 0.5:
            # Before the first update (systems initialising at the same
            # instant read this): the estimate the first update will make.
            state = self._estimate(context, state.copy())
        output.SetFromVector(state[_OUT])

    def _update(self, context, discrete_state):
        state = self._estimate(context, context.get_discrete_state(self._state).get_value().copy())
        discrete_state.get_mutable_vector(self._state).set_value(state)

    def _estimate(self, context, state: np.ndarray) -> np.ndarray:
        """The discrete state after one update from `state`."""
        imu = self._imu.Eval(context)
        encoders = self._encoders.Eval(context)
        valid = np.isfinite(imu).all() and np.isfinite(encoders).all() and np.linalg.norm(imu[IMU_QUATERNION]) > 0.5
        if not valid:
            state[_REJECTED] += 1
            return state
        q, qd = encoders[:12], encoders[12:]
        quaternion = imu[IMU_QUATERNION] / np.linalg.norm(imu[IMU_QUATERNION])
        rotation = rotation_from_quaternion(quaternion)
        gyro = imu[IMU_GYRO]
        legs = self._kinematics.foot_motion(q, qd)
        # The stance foot's contact point, one foot radius below the sphere's
        # centre, is what stays still: the sphere rolls as the shank turns.
        down = -self._description.foot_radius * rotation[2]  # R^T (0, 0, -r)
        contact_points = legs.foot_positions + down
        feet_relative = contact_points @ rotation.T
        # omega x p + J qdot + (omega + omega_shank) x down - omega x down,
        # the rows as U @ skew(a).T = a x u
        feet_velocity = (
            legs.foot_velocities - legs.foot_positions @ skew(gyro) + legs.foot_angular_velocities @ skew(down)
        ) @ rotation.T
        if state[_INITIALIZED] < 0.5:
            # The robot starts at rest with its feet on the ground at z = 0.
            height = -float(np.min(feet_relative[:, 2]))
            position = np.array([0.0, 0.0, height])
            x, P = self._filter.initial(position, position + feet_relative)
            state[_INITIALIZED] = 1.0
        else:
            schedule = self._schedule.Eval(context)
            acceleration = rotation @ imu[IMU_ACCELEROMETER] - self._gravity
            noise = self._filter.noise
            trust = contact_trust(schedule[gait_clock.CONTACT], schedule[gait_clock.PHASE], noise.trust_window)
            trust = slip_trust(trust, -feet_velocity, noise.slip_speed)
            x, P = self._filter.step(
                state[_X],
                state[_P].reshape(FILTER_SIZE, FILTER_SIZE),
                acceleration,
                feet_relative,
                feet_velocity,
                trust,
            )
        state[_X], state[_P] = x, P.ravel()
        state[_OUT] = np.concatenate([quaternion, x[0:3], q, rotation @ gyro, x[3:6], qd])
        return state
