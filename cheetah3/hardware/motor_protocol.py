"""The MIT / Ben Katz motor-controller CAN protocol ("MIT mode").

Command (host -> motor, 8 bytes, big-endian bit fields): 16-bit position,
12-bit velocity, 12-bit kp, 12-bit kd, 12-bit feed-forward torque; the motor
closes tau = kp (p_des - p) + kd (v_des - v) + tau_ff itself. Reply (motor ->
host, 6 to 8 bytes): motor id, 16-bit position, 12-bit velocity, 12-bit torque
(bytes past the sixth are firmware extras and are ignored). Special 8-byte
frames enter and exit motor mode and set the zero position (the protocol
of Ben Katz's motor-controller firmware, as MIT Cheetah-Software's
`rt_spi`/`spine_board` code speaks it; tests/data/motor_codec_vectors.json
holds its byte-level vectors).

Values are clamped to their range before packing: the firmware neither clamps
nor checks, and an out-of-range value would spill into the next bit field.

The codec is computed by the compiled core (cheetah3._core), which the
hardware loop and the emulator share; tests/test_motor_protocol.py holds it to
frames worked out by hand.
"""

import dataclasses
import functools

from cheetah3 import _core

ENTER_MOTOR_MODE: bytes = _core.ENTER_MOTOR_MODE
EXIT_MOTOR_MODE: bytes = _core.EXIT_MOTOR_MODE
ZERO_POSITION: bytes = _core.ZERO_POSITION
SPECIAL_FRAMES = {ENTER_MOTOR_MODE: "enter", EXIT_MOTOR_MODE: "exit", ZERO_POSITION: "zero"}

POSITION_BITS = 16
FIELD_BITS = 12

# A frame that is not a valid command or reply (a ValueError).
ProtocolError = _core.ProtocolError


@dataclasses.dataclass(frozen=True)
class MotorRanges:
    """Encoding ranges of one actuator, at its output (joint side):
    position (rad), velocity (rad/s), kp (N m/rad), kd (N m s/rad), torque (N m).
    They must match the motor firmware's settings exactly."""

    position: tuple[float, float] = (-12.5, 12.5)
    velocity: tuple[float, float] = (-65.0, 65.0)
    kp: tuple[float, float] = (0.0, 500.0)
    kd: tuple[float, float] = (0.0, 5.0)
    torque: tuple[float, float] = (-18.0, 18.0)

    @functools.cached_property
    def core(self) -> _core.MotorRanges:
        """The core's copy of the ranges."""
        return _core.MotorRanges(self.position, self.velocity, self.kp, self.kd, self.torque)

    def resolution(self, field: str) -> float:
        """One quantisation step of a field."""
        low, high = getattr(self, field)
        bits = POSITION_BITS if field == "position" else FIELD_BITS
        return (high - low) / (2**bits - 1)


# The Mini Cheetah's motors (legacy mbed firmware and most clones).
MINI_CHEETAH_RANGES = MotorRanges()
# The Cheetah 3 joints: up to 240.6 N m (27.2 N m x 8.846) and stiffer gains.
# The real Cheetah 3 talks EtherCAT to its leg boards; these ranges carry the
# same protocol at the Cheetah 3's scale.
CHEETAH3_RANGES = MotorRanges(kp=(0.0, 1000.0), kd=(0.0, 20.0), torque=(-250.0, 250.0))


def float_to_uint(x: float, low: float, high: float, bits: int) -> int:
    """Clamps x to [low, high] and maps it to 0 .. 2^bits - 1, truncating,
    in single precision one rounding an operation, as the reference host
    code does (the core's FloatToUint). NaN is rejected."""
    return _core.float_to_uint(float(x), low, high, bits)


def uint_to_float(u: int, low: float, high: float, bits: int) -> float:
    """The inverse map of float_to_uint."""
    return _core.uint_to_float(u, low, high, bits)


@dataclasses.dataclass(frozen=True)
class MotorCommand:
    """position, velocity (setpoints), kp, kd (gains) and torque (feed-forward)."""

    position: float = 0.0
    velocity: float = 0.0
    kp: float = 0.0
    kd: float = 0.0
    torque: float = 0.0


@dataclasses.dataclass(frozen=True)
class MotorReply:
    """motor_id; measured position (rad), velocity (rad/s) and torque (N m)."""

    motor_id: int
    position: float
    velocity: float
    torque: float


def pack_command(command: MotorCommand, ranges: MotorRanges) -> bytes:
    """The 8-byte command frame."""
    return _core.pack_command(command.position, command.velocity, command.kp, command.kd, command.torque, ranges.core)


def unpack_command(data: bytes, ranges: MotorRanges) -> MotorCommand:
    """Decodes an 8-byte command frame (the motor side, for the emulator)."""
    return MotorCommand(*_core.unpack_command(bytes(data), ranges.core))


def pack_reply(motor_id: int, position: float, velocity: float, torque: float, ranges: MotorRanges) -> bytes:
    """The 6-byte reply frame (the motor side, for the emulator)."""
    return _core.pack_reply(motor_id, position, velocity, torque, ranges.core)


def unpack_reply(data: bytes, ranges: MotorRanges) -> MotorReply:
    """Decodes a reply of 6 to 8 bytes (extra bytes are firmware extras)."""
    return MotorReply(*_core.unpack_reply(bytes(data), ranges.core))
