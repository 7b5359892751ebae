"""The motor CAN codec: byte layouts against hand-computed frames, round
trips within one quantisation step (property-based), clamping, and the
special frames."""

import pytest
from hypothesis import given
from hypothesis import strategies as st

from cheetah3.hardware.motor_protocol import (
    CHEETAH3_RANGES,
    ENTER_MOTOR_MODE,
    EXIT_MOTOR_MODE,
    MINI_CHEETAH_RANGES,
    ZERO_POSITION,
    MotorCommand,
    ProtocolError,
    float_to_uint,
    pack_command,
    pack_reply,
    unpack_command,
    unpack_reply,
)

RANGES = [MINI_CHEETAH_RANGES, CHEETAH3_RANGES]


def test_zero_command_bytes():
    # 0 maps to 32767 (16 bit) and 2047 (12 bit) in the symmetric fields; kp = kd = 0 exactly.
    assert pack_command(MotorCommand(), MINI_CHEETAH_RANGES).hex(" ") == "7f ff 7f f0 00 00 07 ff"


def test_hand_computed_command_and_reply():
    command = MotorCommand(position=12.5, velocity=-65.0, kp=500.0, kd=5.0, torque=18.0)
    assert pack_command(command, MINI_CHEETAH_RANGES).hex(" ") == "ff ff 00 0f ff ff ff ff"
    # id 3, p = -12.5 (0x0000), v = +65 (0xfff), torque = 0 (0x7ff)
    assert pack_reply(3, -12.5, 65.0, 0.0, MINI_CHEETAH_RANGES).hex(" ") == "03 00 00 ff f7 ff"


def _field(draw_range):
    low, high = draw_range
    return st.floats(min_value=low, max_value=high, allow_nan=False)


@pytest.mark.parametrize("ranges", RANGES, ids=["mini_cheetah", "cheetah3"])
def test_command_round_trip_within_one_step(ranges):
    @given(
        _field(ranges.position), _field(ranges.velocity), _field(ranges.kp), _field(ranges.kd), _field(ranges.torque)
    )
    def check(p, v, kp, kd, t):
        decoded = unpack_command(pack_command(MotorCommand(p, v, kp, kd, t), ranges), ranges)
        for field, value in zip(("position", "velocity", "kp", "kd", "torque"), (p, v, kp, kd, t)):
            error = value - getattr(decoded, field)
            # truncation: the decoded value is at most one step below
            assert -1e-9 <= error <= ranges.resolution(field) * (1 + 1e-9), field

    check()


@pytest.mark.parametrize("ranges", RANGES, ids=["mini_cheetah", "cheetah3"])
def test_reply_round_trip_and_lengths(ranges):
    @given(
        st.integers(0, 255), _field(ranges.position), _field(ranges.velocity), _field(ranges.torque), st.integers(0, 2)
    )
    def check(motor_id, p, v, t, extra):
        frame = pack_reply(motor_id, p, v, t, ranges) + bytes(extra)
        reply = unpack_reply(frame, ranges)
        assert reply.motor_id == motor_id
        for field, value in (("position", p), ("velocity", v), ("torque", t)):
            assert -1e-9 <= value - getattr(reply, field) <= ranges.resolution(field) * (1 + 1e-9), field

    check()


def test_out_of_range_values_are_clamped_not_spilled():
    wild = MotorCommand(position=100.0, velocity=-1e6, kp=-3.0, kd=99.0, torque=1e9)
    clamped = MotorCommand(position=12.5, velocity=-65.0, kp=0.0, kd=5.0, torque=18.0)
    assert pack_command(wild, MINI_CHEETAH_RANGES) == pack_command(clamped, MINI_CHEETAH_RANGES)
    assert float_to_uint(1e9, -1.0, 1.0, 12) == 4095 and float_to_uint(-1e9, -1.0, 1.0, 12) == 0
    with pytest.raises(ProtocolError, match="non-finite"):
        pack_command(MotorCommand(torque=float("nan")), MINI_CHEETAH_RANGES)


def test_special_frames_and_bad_lengths():
    assert ENTER_MOTOR_MODE.hex() == "fffffffffffffffc"
    assert EXIT_MOTOR_MODE.hex() == "fffffffffffffffd"
    assert ZERO_POSITION.hex() == "fffffffffffffffe"
    with pytest.raises(ProtocolError, match="special frame"):
        unpack_command(ENTER_MOTOR_MODE, MINI_CHEETAH_RANGES)
    with pytest.raises(ProtocolError, match="6 to 8 bytes, got 5"):
        unpack_reply(bytes(5), MINI_CHEETAH_RANGES)
    with pytest.raises(ProtocolError, match="8 bytes, got 7"):
        unpack_command(bytes(7), MINI_CHEETAH_RANGES)
    with pytest.raises(ProtocolError, match="one byte"):
        pack_reply(300, 0.0, 0.0, 0.0, MINI_CHEETAH_RANGES)
