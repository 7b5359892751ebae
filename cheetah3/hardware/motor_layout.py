"""Which motor drives which joint: bus, CAN id, direction and zero offset.

Joint quantities are in the model's conventions (cheetah3.robot); motor
quantities are what travels on the bus. For each joint, with n the
transmission between the motor's output and the joint (the Mini Cheetah's
knee belt: 1.555; else 1):
  motor_position = direction * n * joint_position + offset
  motor_velocity = direction * n * joint_velocity
  motor_torque   = direction * joint_torque / n
  motor_kp, motor_kd = joint kp / n^2, joint kd / n^2
The default layout is the Mini Cheetah's: 4 buses, one leg per bus, CAN ids
1 (ab/ad), 2 (hip), 3 (knee), host id 0.
"""

import dataclasses
import functools

import numpy as np

from cheetah3.hardware.motor_protocol import CHEETAH3_RANGES, MotorRanges
from cheetah3.robot.robot_description import JOINT_NAMES, LEG_NAMES, NUM_JOINTS

HOST_ID = 0


@dataclasses.dataclass(frozen=True)
class MotorAssignment:
    """One motor: the bus `channel` it is on, its `can_id`, the canonical
    joint index it drives, direction (+1 or -1), offset (rad), transmission
    (motor output turns per joint turn) and ranges."""

    channel: str
    can_id: int
    joint: int
    direction: float = 1.0
    offset: float = 0.0
    ranges: MotorRanges = CHEETAH3_RANGES
    transmission: float = 1.0

    def __post_init__(self):
        if self.direction not in (1.0, -1.0):
            raise ValueError(f"motor {self.name}: direction must be +1 or -1, got {self.direction}")
        if not self.transmission > 0:
            raise ValueError(f"motor {self.name}: transmission must be positive, got {self.transmission}")
        if not 1 <= self.can_id <= 0x7FF:
            raise ValueError(f"motor {self.name}: CAN id {self.can_id} is not a standard id above the host's 0")

    @property
    def name(self) -> str:
        return JOINT_NAMES[self.joint]


@dataclasses.dataclass(frozen=True)
class MotorLayout:
    """All twelve motors."""

    motors: tuple[MotorAssignment, ...]

    def __post_init__(self):
        joints = sorted(m.joint for m in self.motors)
        if joints != list(range(NUM_JOINTS)):
            raise ValueError(f"motor layout: every joint needs exactly one motor, got joints {joints}")
        keys = [(m.channel, m.can_id) for m in self.motors]
        if len(set(keys)) != len(keys):
            raise ValueError("motor layout: two motors share a bus and CAN id")

    @property
    def channels(self) -> list[str]:
        return sorted({m.channel for m in self.motors})

    def on_channel(self, channel: str) -> list[MotorAssignment]:
        return [m for m in self.motors if m.channel == channel]

    def directions(self) -> np.ndarray:
        return self._per_joint[0].copy()

    def offsets(self) -> np.ndarray:
        return self._per_joint[1].copy()

    def transmissions(self) -> np.ndarray:
        return self._per_joint[2].copy()

    @functools.cached_property
    def _per_joint(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(12,) directions, offsets and transmissions in canonical joint
        order, worked out once: to_motor and to_joint run at every step of
        the emulator."""
        by_joint = sorted(self.motors, key=lambda m: m.joint)
        fields = ("direction", "offset", "transmission")
        return tuple(np.array([getattr(m, field) for m in by_joint]) for field in fields)

    def to_motor(self, joint_positions, joint_velocities, joint_torques) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Joint quantities (canonical order) to motor quantities (same order)."""
        d, offsets, n = self._per_joint
        return d * n * joint_positions + offsets, d * n * joint_velocities, d * joint_torques / n

    def to_joint(self, motor_positions, motor_velocities, motor_torques) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The inverse of to_motor."""
        d, offsets, n = self._per_joint
        return d * (motor_positions - offsets) / n, d * motor_velocities / n, d * n * motor_torques


def default_layout(ranges: MotorRanges = CHEETAH3_RANGES, channel_prefix: str = "leg") -> MotorLayout:
    """4 buses (channel_prefix + leg name), ids 1/2/3, directions +1, no offsets."""
    motors = []
    for leg_index, leg in enumerate(LEG_NAMES):
        for joint_in_leg in range(3):
            motors.append(
                MotorAssignment(
                    f"{channel_prefix}_{leg}", joint_in_leg + 1, 3 * leg_index + joint_in_leg, ranges=ranges
                )
            )
    return MotorLayout(tuple(motors))
