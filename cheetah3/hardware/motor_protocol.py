"""The MIT / Ben Katz motor-controller CAN protocol ("MIT mode").

Command (host -> motor, 8 bytes, big-endian bit fields): 16-bit position,
12-bit velocity, 12-bit kp, 12-bit kd, 12-bit feed-forward torque; the motor
closes tau = kp (p_des - p) + kd (v_des - v) + tau_ff itself. Reply (motor ->
host, 6 to 8 bytes): motor id, 16-bit position, 12-bit velocity, 12-bit torque
(bytes past the sixth are firmware extras and are ignored). Special 8-byte
frames enter and exit motor mode and set the zero position. See
shared/reference/can-protocol-and-realtime.md, section 1.

Values are clamped to their range before packing: the firmware neither clamps
nor checks, and an out-of-range value would spill into the next bit field.
"""

import dataclasses

import numpy as np

ENTER_MOTOR_MODE = bytes([0xFF] * 7 + [0xFC])
EXIT_MOTOR_MODE = bytes([0xFF] * 7 + [0xFD])
ZERO_POSITION = bytes([0xFF] * 7 + [0xFE])
SPECIAL_FRAMES = {ENTER_MOTOR_MODE: "enter", EXIT_MOTOR_MODE: "exit", ZERO_POSITION: "zero"}

POSITION_BITS = 16
FIELD_BITS = 12


class ProtocolError(ValueError):
    """A frame that is not a valid command or reply."""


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
    """Clamps x to [low, high] and maps it to 0 .. 2^bits - 1 (truncating, as
    the firmware does). NaN is rejected."""
    if not np.isfinite(x):
        raise ProtocolError(f"cannot encode a non-finite value {x}")
    x = min(max(float(x), low), high)
    return int((x - low) * ((1 << bits) - 1) / (high - low))


def uint_to_float(u: int, low: float, high: float, bits: int) -> float:
    """The inverse map of float_to_uint."""
    return u * (high - low) / ((1 << bits) - 1) + low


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
    p = float_to_uint(command.position, *ranges.position, POSITION_BITS)
    v = float_to_uint(command.velocity, *ranges.velocity, FIELD_BITS)
    kp = float_to_uint(command.kp, *ranges.kp, FIELD_BITS)
    kd = float_to_uint(command.kd, *ranges.kd, FIELD_BITS)
    t = float_to_uint(command.torque, *ranges.torque, FIELD_BITS)
    return bytes(
        [
            p >> 8,
            p & 0xFF,
            v >> 4,
            ((v & 0xF) << 4) | (kp >> 8),
            kp & 0xFF,
            kd >> 4,
            ((kd & 0xF) << 4) | (t >> 8),
            t & 0xFF,
        ]
    )


def unpack_command(data: bytes, ranges: MotorRanges) -> MotorCommand:
    """Decodes an 8-byte command frame (the motor side, for the emulator)."""
    if len(data) != 8:
        raise ProtocolError(f"a command frame has 8 bytes, got {len(data)}")
    if bytes(data) in SPECIAL_FRAMES:
        raise ProtocolError(f"{bytes(data).hex()} is a special frame, not a command")
    p = (data[0] << 8) | data[1]
    v = (data[2] << 4) | (data[3] >> 4)
    kp = ((data[3] & 0xF) << 8) | data[4]
    kd = (data[5] << 4) | (data[6] >> 4)
    t = ((data[6] & 0xF) << 8) | data[7]
    return MotorCommand(
        uint_to_float(p, *ranges.position, POSITION_BITS),
        uint_to_float(v, *ranges.velocity, FIELD_BITS),
        uint_to_float(kp, *ranges.kp, FIELD_BITS),
        uint_to_float(kd, *ranges.kd, FIELD_BITS),
        uint_to_float(t, *ranges.torque, FIELD_BITS),
    )


def pack_reply(motor_id: int, position: float, velocity: float, torque: float, ranges: MotorRanges) -> bytes:
    """The 6-byte reply frame (the motor side, for the emulator)."""
    if not 0 <= motor_id <= 0xFF:
        raise ProtocolError(f"motor id {motor_id} does not fit in one byte")
    p = float_to_uint(position, *ranges.position, POSITION_BITS)
    v = float_to_uint(velocity, *ranges.velocity, FIELD_BITS)
    t = float_to_uint(torque, *ranges.torque, FIELD_BITS)
    return bytes([motor_id, p >> 8, p & 0xFF, v >> 4, ((v & 0xF) << 4) | (t >> 8), t & 0xFF])


def unpack_reply(data: bytes, ranges: MotorRanges) -> MotorReply:
    """Decodes a reply of 6 to 8 bytes (extra bytes are firmware extras)."""
    if not 6 <= len(data) <= 8:
        raise ProtocolError(f"a reply frame has 6 to 8 bytes, got {len(data)}")
    p = (data[1] << 8) | data[2]
    v = (data[3] << 4) | (data[4] >> 4)
    t = ((data[4] & 0xF) << 8) | data[5]
    return MotorReply(
        int(data[0]),
        uint_to_float(p, *ranges.position, POSITION_BITS),
        uint_to_float(v, *ranges.velocity, FIELD_BITS),
        uint_to_float(t, *ranges.torque, FIELD_BITS),
    )
