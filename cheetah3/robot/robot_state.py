"""The robot-state vector that every controller system reads
(RobotStateVector of cheetah3.signals, laid out as Drake's floating-base
state so that a plant, a state estimator or the hardware interface can all
produce it), its slices by name, and the rotations and angles derived from
it.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from cheetah3 import _core
from cheetah3.robot.robot_description import GRAVITY
from cheetah3.signals import RobotStateVector

ROBOT_STATE_SIZE: int = RobotStateVector.size()
QUATERNION = RobotStateVector.slice("quaternion")
POSITION = RobotStateVector.slice("position")
JOINT_POSITIONS = RobotStateVector.slice("joint_positions")
ANGULAR_VELOCITY = RobotStateVector.slice("angular_velocity")
LINEAR_VELOCITY = RobotStateVector.slice("linear_velocity")
JOINT_VELOCITIES = RobotStateVector.slice("joint_velocities")


def rotation_from_quaternion(quaternion_wxyz: np.ndarray) -> np.ndarray:
    """3x3 rotation matrix (body to world) of a (w, x, y, z) quaternion,
    normalised first."""
    w, x, y, z = np.asarray(quaternion_wxyz, dtype=float).tolist()
    norm = (w * w + x * x + y * y + z * z) ** 0.5
    w, x, y, z = w / norm, x / norm, y / norm, z / norm
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ]
    )


def skew(vector: np.ndarray) -> np.ndarray:
    """The 3x3 matrix [v]x with [v]x u = v x u; for rows u_i of U (n, 3),
    U @ skew(v).T holds the v x u_i (faster than np.cross on small arrays)."""
    x, y, z = np.asarray(vector, dtype=float).tolist()
    return np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])


def roll_pitch_yaw(rotation: np.ndarray) -> np.ndarray:
    """Z-Y-X Euler angles (roll, pitch, yaw) with R = Rz(yaw) Ry(pitch) Rx(roll),
    the paper's eq. 8."""
    pitch = math.asin(min(1.0, max(-1.0, -float(rotation[2, 0]))))
    roll = math.atan2(rotation[2, 1], rotation[2, 2])
    yaw = math.atan2(rotation[1, 0], rotation[0, 0])
    return np.array([roll, pitch, yaw])


def yaw_from_quaternion(quaternion_wxyz: np.ndarray) -> float:
    """The yaw of eq. 8 (Z-Y-X) straight from a (w, x, y, z) quaternion."""
    w, x, y, z = np.asarray(quaternion_wxyz, dtype=float).tolist()
    return math.atan2(2.0 * (w * z + x * y), w * w + x * x - y * y - z * z)


def roll_pitch_from_quaternion(quaternion_wxyz) -> tuple[float, float]:
    """The roll and pitch of eq. 8 (Z-Y-X) straight from a (w, x, y, z)
    quaternion, normalised first (the compiled core's, which the hardware
    loop's tilt check runs)."""
    w, x, y, z = (float(c) for c in quaternion_wxyz)
    return _core.roll_pitch_from_quaternion(w, x, y, z)


def rotation_z(yaw: float) -> np.ndarray:
    """Rz(yaw), a positive rotation about the world z axis."""
    c, s = np.cos(yaw), np.sin(yaw)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


@dataclasses.dataclass
class RobotState:
    """The robot-state vector unpacked, with the derived rotation and angles."""

    rotation: np.ndarray
    rpy: np.ndarray
    position: np.ndarray
    joint_positions: np.ndarray
    angular_velocity: np.ndarray
    linear_velocity: np.ndarray
    joint_velocities: np.ndarray

    @classmethod
    def from_vector(cls, x: np.ndarray) -> RobotState:
        rotation = rotation_from_quaternion(x[QUATERNION])
        return cls(
            rotation=rotation,
            rpy=roll_pitch_yaw(rotation),
            position=x[POSITION],
            joint_positions=x[JOINT_POSITIONS],
            angular_velocity=x[ANGULAR_VELOCITY],
            linear_velocity=x[LINEAR_VELOCITY],
            joint_velocities=x[JOINT_VELOCITIES],
        )

    @property
    def gravity_in_body(self) -> np.ndarray:
        """Gravity acceleration (0, 0, -9.81) expressed in body coordinates."""
        return -GRAVITY * self.rotation[2]  # R^T (0, 0, -g)
