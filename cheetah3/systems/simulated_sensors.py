"""Simulated sensors fed from the plant's (ground-truth) robot state: an IMU
and the joint encoders. The controller side only ever sees their outputs.

IMU output (10): orientation quaternion (w, x, y, z) as the IMU's own
attitude filter reports it, angular velocity (body frame, rad/s), specific
force (body frame, m/s^2: acceleration minus gravity), each with white noise
and a constant bias. Encoder output (24): joint positions quantised to the
encoder resolution plus noise, then joint velocities plus noise.
"""

import dataclasses
import math

import numpy as np
from pydrake.systems.framework import BasicVector, LeafSystem

from cheetah3.robot.robot_description import GRAVITY
from cheetah3.robot.robot_state import (
    ANGULAR_VELOCITY,
    JOINT_POSITIONS,
    JOINT_VELOCITIES,
    LINEAR_VELOCITY,
    QUATERNION,
    ROBOT_STATE_SIZE,
    rotation_from_quaternion,
    skew,
)

IMU_SIZE = 10
IMU_QUATERNION = slice(0, 4)
IMU_GYRO = slice(4, 7)
IMU_ACCELEROMETER = slice(7, 10)


@dataclasses.dataclass
class ImuConfig:
    """Standard deviations of the white noise (orientation in rad, angular
    velocity in rad/s, specific force in m/s^2), constant biases, the
    sample period (s) and the random seed."""

    orientation_noise: float = 0.002
    gyro_noise: float = 0.005
    gyro_bias: list[float] = dataclasses.field(default_factory=lambda: [0.0, 0.0, 0.0])
    accelerometer_noise: float = 0.05
    accelerometer_bias: list[float] = dataclasses.field(default_factory=lambda: [0.0, 0.0, 0.0])
    period: float = 0.001
    seed: int = 1


@dataclasses.dataclass
class EncoderConfig:
    """Position resolution (rad: a 14-bit motor encoder behind the 7.67:1
    gearbox gives 5e-5), noise of positions (rad) and velocities (rad/s)."""

    resolution: float = 5e-5
    position_noise: float = 0.0
    velocity_noise: float = 0.02
    seed: int = 2


def _small_rotation(rotation_vector: np.ndarray) -> np.ndarray:
    """exp([v]x) by Rodrigues' formula."""
    x, y, z = rotation_vector.tolist()
    angle = math.sqrt(x * x + y * y + z * z)
    if angle < 1e-12:
        return np.eye(3)
    K = skew(rotation_vector / angle)
    return np.eye(3) + math.sin(angle) * K + (1.0 - math.cos(angle)) * (K @ K)


def _quaternion_from_rotation(R: np.ndarray) -> np.ndarray:
    (r00, r01, r02), (r10, r11, r12), (r20, r21, r22) = R.tolist()
    w = math.sqrt(max(0.0, 1.0 + r00 + r11 + r22)) / 2.0
    x = math.copysign(math.sqrt(max(0.0, 1.0 + r00 - r11 - r22)) / 2.0, r21 - r12)
    y = math.copysign(math.sqrt(max(0.0, 1.0 - r00 + r11 - r22)) / 2.0, r02 - r20)
    z = math.copysign(math.sqrt(max(0.0, 1.0 - r00 - r11 + r22)) / 2.0, r10 - r01)
    norm = math.sqrt(w * w + x * x + y * y + z * z)
    return np.array([w / norm, x / norm, y / norm, z / norm])


class SimulatedImu(LeafSystem):
    """Input ports:
      robot_state (37): ground truth.
    Output ports:
      imu (10): see the module docstring; sampled every `config.period`.
    """

    def __init__(self, config: ImuConfig):
        super().__init__()
        self._config = config
        self._rng = np.random.default_rng(config.seed)
        self._truth = self.DeclareVectorInputPort("robot_state", ROBOT_STATE_SIZE)
        initial = np.zeros(IMU_SIZE + 3)
        initial[0] = 1.0
        # state: the IMU sample (10), then the last velocity (3) for the accelerometer
        self._state = self.DeclareDiscreteState(BasicVector(initial))
        self.DeclarePeriodicDiscreteUpdateEvent(config.period, 0.0, self._sample)
        self.DeclareInitializationDiscreteUpdateEvent(self._initialize)
        self.DeclareVectorOutputPort(
            "imu", IMU_SIZE, self._calc_imu, prerequisites_of_calc={self.discrete_state_ticket(self._state)}
        )

    def _initialize(self, context, discrete_state):
        truth = self._truth.Eval(context)
        value = np.zeros(IMU_SIZE + 3)
        value[IMU_QUATERNION] = truth[QUATERNION]
        rotation = rotation_from_quaternion(truth[QUATERNION])
        value[IMU_ACCELEROMETER] = rotation.T @ np.array([0.0, 0.0, GRAVITY])
        value[IMU_SIZE:] = truth[LINEAR_VELOCITY]
        discrete_state.get_mutable_vector(self._state).set_value(value)

    def _sample(self, context, discrete_state):
        c, rng = self._config, self._rng
        truth = self._truth.Eval(context)
        previous_velocity = context.get_discrete_state(self._state).get_value()[IMU_SIZE:]
        rotation = rotation_from_quaternion(truth[QUATERNION])
        measured_rotation = rotation @ _small_rotation(rng.normal(0.0, c.orientation_noise, 3))
        acceleration = (truth[LINEAR_VELOCITY] - previous_velocity) / c.period
        value = np.empty(IMU_SIZE + 3)
        value[IMU_QUATERNION] = _quaternion_from_rotation(measured_rotation)
        value[IMU_GYRO] = rotation.T @ truth[ANGULAR_VELOCITY] + c.gyro_bias + rng.normal(0.0, c.gyro_noise, 3)
        specific_force = rotation.T @ (acceleration + np.array([0.0, 0.0, GRAVITY]))
        value[IMU_ACCELEROMETER] = specific_force + c.accelerometer_bias + rng.normal(0.0, c.accelerometer_noise, 3)
        value[IMU_SIZE:] = truth[LINEAR_VELOCITY]
        discrete_state.get_mutable_vector(self._state).set_value(value)

    def _calc_imu(self, context, output):
        output.SetFromVector(context.get_discrete_state(self._state).get_value()[:IMU_SIZE])


class JointEncoders(LeafSystem):
    """Input ports:
      robot_state (37): ground truth.
    Output ports:
      joint_encoders (24): quantised noisy joint positions, then velocities.
    """

    def __init__(self, config: EncoderConfig):
        super().__init__()
        self._config = config
        self._rng = np.random.default_rng(config.seed)
        self._truth = self.DeclareVectorInputPort("robot_state", ROBOT_STATE_SIZE)
        self.DeclareVectorOutputPort(
            "joint_encoders", 24, self._calc_encoders, prerequisites_of_calc={self._truth.ticket()}
        )

    def _calc_encoders(self, context, output):
        c, rng = self._config, self._rng
        truth = self._truth.Eval(context)
        positions = (
            truth[JOINT_POSITIONS] + rng.normal(0.0, c.position_noise, 12)
            if c.position_noise
            else truth[JOINT_POSITIONS]
        )
        if c.resolution > 0:
            positions = np.round(positions / c.resolution) * c.resolution
        velocities = truth[JOINT_VELOCITIES] + rng.normal(0.0, c.velocity_noise, 12)
        output.SetFromVector(np.concatenate([positions, velocities]))
