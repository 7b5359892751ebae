"""Simulated sensors on the plant: an IMU and the joint encoders, built from
Drake's own C++ systems (Gyroscope, Accelerometer, RandomSource,
ZeroOrderHold, WrapToSystem, affine maps), so that no Python runs in them per
tick and their noise comes from the Drake context's random generator: a run
is one seed (`diagram.SetRandomContext(context, RandomGenerator(seed))`) and
does not depend on how often an output is evaluated. The controller side only
ever sees their outputs.

IMU output (ImuSampleVector of cheetah3.signals): orientation quaternion
(w, x, y, z) as the IMU's own attitude filter reports it, angular velocity
(body frame, rad/s), specific force (body frame, m/s^2: acceleration minus
gravity), each with white noise and a constant bias, sampled every period;
before the first sample it reads AT_REST.
The orientation noise is drawn on each quaternion component with half the
angle's standard deviation: after the normalisation the estimator makes, a
small rotation of that standard deviation about each axis. Encoder output
(24): joint positions plus noise, quantised to the encoder resolution, then
joint velocities plus noise.
"""

import dataclasses

import numpy as np
from pydrake.common import RandomDistribution
from pydrake.math import RigidTransform
from pydrake.systems.framework import Diagram, DiagramBuilder
from pydrake.systems.primitives import (
    AffineSystem,
    MatrixGain,
    Multiplexer,
    RandomSource,
    WrapToSystem,
    ZeroOrderHold,
)
from pydrake.systems.sensors import Accelerometer, Gyroscope

from cheetah3.config_fields import setting
from cheetah3.robot.robot_description import GRAVITY, NUM_JOINTS
from cheetah3.robot.robot_state import JOINT_POSITIONS, JOINT_VELOCITIES, QUATERNION, ROBOT_STATE_SIZE
from cheetah3.signals import ImuSampleVector, JointEncoderVector

IMU_SIZE = ImuSampleVector.size()
# what the IMU reads on a robot level and at rest (before its first sample):
# no rotation, no rate, the ground's support against gravity
AT_REST = ImuSampleVector.of(quaternion=[1.0, 0.0, 0.0, 0.0], specific_force=[0.0, 0.0, GRAVITY]).value()
JOINT_ENCODERS_SIZE = JointEncoderVector.size()


@dataclasses.dataclass
class ImuConfig:
    """Standard deviations of the white noise (orientation in rad, angular
    velocity in rad/s, specific force in m/s^2), constant biases and the
    sample period (s)."""

    orientation_noise: float = setting(0.002, unit="rad", minimum=0.0)
    gyro_noise: float = setting(0.005, unit="rad/s", minimum=0.0)
    gyro_bias: list[float] = setting(default_factory=lambda: [0.0, 0.0, 0.0], unit="rad/s", length=3)
    accelerometer_noise: float = setting(0.05, unit="m/s^2", minimum=0.0)
    accelerometer_bias: list[float] = setting(default_factory=lambda: [0.0, 0.0, 0.0], unit="m/s^2", length=3)
    period: float = setting(0.001, unit="s", above=0.0)


@dataclasses.dataclass
class EncoderConfig:
    """Position resolution (rad: a 14-bit motor encoder behind the 7.67:1
    gearbox gives 5e-5), noise of positions (rad) and velocities (rad/s),
    and how often the noise is drawn anew (s)."""

    resolution: float = setting(5e-5, unit="rad", minimum=0.0)
    position_noise: float = setting(0.0, unit="rad", minimum=0.0)
    velocity_noise: float = setting(0.02, unit="rad/s", minimum=0.0)
    period: float = setting(0.001, unit="s", above=0.0)


def _selection(rows: slice, columns: int) -> np.ndarray:
    """The matrix that picks entries `rows` of a vector of `columns`."""
    return np.eye(columns)[rows]


def _add_imu_readout(builder: DiagramBuilder, config: ImuConfig, motion_sizes: list[int]) -> Multiplexer:
    """Adds the IMU's noise, bias and sample-and-hold after its truth
    [robot state (37); angular velocity (3, body axes); specific force (3,
    body axes)], given on the inputs of the returned multiplexer (of
    `motion_sizes` after the robot state's, 6 values in all), and exports
    the reading as "imu"."""
    noise = builder.AddNamedSystem("noise", RandomSource(RandomDistribution.kGaussian, IMU_SIZE, config.period))
    stacked = builder.AddNamedSystem("stacked", Multiplexer([ROBOT_STATE_SIZE, *motion_sizes, IMU_SIZE]))
    # [robot state; gyro; accelerometer; noise] -> sample + bias
    deviations = np.concatenate(
        [
            np.full(4, config.orientation_noise / 2),
            np.full(3, config.gyro_noise),
            np.full(3, config.accelerometer_noise),
        ]
    )
    D = np.hstack(
        [
            np.vstack([_selection(QUATERNION, ROBOT_STATE_SIZE), np.zeros((6, ROBOT_STATE_SIZE))]),
            np.vstack([np.zeros((4, 3)), np.eye(3), np.zeros((3, 3))]),
            np.vstack([np.zeros((7, 3)), np.eye(3)]),
            np.diag(deviations),
        ]
    )
    bias = np.concatenate([np.zeros(4), config.gyro_bias, config.accelerometer_bias])
    # the hold keeps the sample's departure from AT_REST, so that its
    # default (zero) state reads as a robot level and at rest: the state
    # every run starts from, however its context was made
    sample = builder.AddNamedSystem("sample", AffineSystem(D=D, y0=bias - AT_REST))
    hold = builder.AddNamedSystem("hold", ZeroOrderHold(config.period, IMU_SIZE))
    reading = builder.AddNamedSystem("reading", AffineSystem(D=np.eye(IMU_SIZE), y0=AT_REST))
    builder.ExportInput(stacked.get_input_port(0), "robot_state")
    builder.Connect(noise.get_output_port(), stacked.get_input_port(1 + len(motion_sizes)))
    builder.Connect(stacked.get_output_port(), sample.get_input_port())
    builder.Connect(sample.get_output_port(), hold.get_input_port())
    builder.Connect(hold.get_output_port(), reading.get_input_port())
    builder.ExportOutput(reading.get_output_port(), "imu")
    return stacked


class SimulatedImu(Diagram):
    """Input ports:
      robot_state (37): ground truth (for the attitude).
      body_poses, body_spatial_velocities, body_spatial_accelerations: the
        plant's (abstract) outputs of those names.
    Output ports:
      imu (10): see the module docstring; sampled every `config.period`.
    """

    def __init__(self, config: ImuConfig, body):
        super().__init__()
        builder = DiagramBuilder()
        gyroscope = builder.AddNamedSystem("gyroscope", Gyroscope(body, RigidTransform()))
        accelerometer = builder.AddNamedSystem(
            "accelerometer", Accelerometer(body, RigidTransform(), np.array([0.0, 0.0, -GRAVITY]))
        )
        stacked = _add_imu_readout(builder, config, [3, 3])
        for port in ("body_poses", "body_spatial_velocities"):
            builder.ExportInput(gyroscope.GetInputPort(port), port)
            builder.ConnectInput(port, accelerometer.GetInputPort(port))
        builder.ExportInput(accelerometer.GetInputPort("body_spatial_accelerations"), "body_spatial_accelerations")
        builder.Connect(gyroscope.get_output_port(), stacked.get_input_port(1))
        builder.Connect(accelerometer.get_output_port(), stacked.get_input_port(2))
        builder.BuildInto(self)


class MotionImu(Diagram):
    """The IMU of SimulatedImu on a plant that reports the body's motion
    itself (diagrams.mujoco_plant): the same noise, bias and sampling.

    Input ports:
      robot_state (37): ground truth (for the attitude).
      body_motion (6): the body's angular velocity and the specific force at
        its origin, body axes (rad/s, m/s^2).
    Output ports:
      imu (10): see the module docstring; sampled every `config.period`.
    """

    def __init__(self, config: ImuConfig):
        super().__init__()
        builder = DiagramBuilder()
        stacked = _add_imu_readout(builder, config, [6])
        builder.ExportInput(stacked.get_input_port(1), "body_motion")
        builder.BuildInto(self)


class JointEncoders(Diagram):
    """Input ports:
      robot_state (37): ground truth.
    Output ports:
      joint_encoders (24): noisy joint positions quantised to the encoder
        resolution, then noisy velocities.
    """

    def __init__(self, config: EncoderConfig):
        super().__init__()
        builder = DiagramBuilder()
        noise = builder.AddNamedSystem(
            "noise", RandomSource(RandomDistribution.kGaussian, 2 * NUM_JOINTS, config.period)
        )
        stacked = builder.AddNamedSystem("stacked", Multiplexer([ROBOT_STATE_SIZE, 2 * NUM_JOINTS]))
        builder.ExportInput(stacked.get_input_port(0), "robot_state")
        builder.Connect(noise.get_output_port(), stacked.get_input_port(1))
        deviations = np.concatenate(
            [np.full(NUM_JOINTS, config.position_noise), np.full(NUM_JOINTS, config.velocity_noise)]
        )
        select = np.vstack(
            [_selection(JOINT_POSITIONS, ROBOT_STATE_SIZE), _selection(JOINT_VELOCITIES, ROBOT_STATE_SIZE)]
        )
        noisy = np.hstack([select, np.diag(deviations)])
        if config.resolution > 0:
            # x - wrap(x) into [-r/2, r/2) is x rounded to a multiple of r:
            # the gain gives the noisy positions twice, [x; qdot; x], the
            # wrap wraps the second x, and the last gain takes it from the first
            noisy = np.vstack([noisy, noisy[:NUM_JOINTS]])
        noisy_gain = builder.AddNamedSystem("noisy", MatrixGain(noisy))
        builder.Connect(stacked.get_output_port(), noisy_gain.get_input_port())
        output = noisy_gain.get_output_port()
        if config.resolution > 0:
            wrap = builder.AddNamedSystem("wrap", WrapToSystem(3 * NUM_JOINTS))
            for joint in range(NUM_JOINTS):
                wrap.set_interval(2 * NUM_JOINTS + joint, -config.resolution / 2, config.resolution / 2)
            builder.Connect(output, wrap.get_input_port())
            # [x; qdot; wrap(x)] -> [x - wrap(x); qdot]
            wrapped = np.vstack([np.eye(NUM_JOINTS), np.zeros((NUM_JOINTS, NUM_JOINTS))])
            quantised = builder.AddNamedSystem("quantised", MatrixGain(np.hstack([np.eye(2 * NUM_JOINTS), -wrapped])))
            builder.Connect(wrap.get_output_port(), quantised.get_input_port())
            output = quantised.get_output_port()
        builder.ExportOutput(output, "joint_encoders")
        builder.BuildInto(self)
