"""The motor CAN codec: byte layouts against hand-computed frames, the
reference's single-precision arithmetic bit for bit (recorded vectors on
quantisation thresholds and either side of every range end,
tests/data/motor_codec_vectors.json), round trips within one quantisation
step (property-based), clamping, a board's unclamped replies, and the
special frames."""

import json
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from analysis import record_codec_vectors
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
    uint_to_float,
    unpack_command,
    unpack_reply,
)

REPOSITORY_ROOT = Path(__file__).resolve().parents[1]

RANGES = [MINI_CHEETAH_RANGES, CHEETAH3_RANGES]
RANGES_BY_NAME = {"mini_cheetah": MINI_CHEETAH_RANGES, "cheetah3": CHEETAH3_RANGES}
FLOAT_SLACK = 1e-4  # a few single-precision steps of the widest range (500)
VECTORS = json.loads((REPOSITORY_ROOT / "tests" / "data" / "motor_codec_vectors.json").read_text())


def test_zero_command_bytes():
    # 0 maps to 32767 (16 bit) and 2047 (12 bit) in the symmetric fields; kp = kd = 0 exactly.
    assert pack_command(MotorCommand(), MINI_CHEETAH_RANGES).hex(" ") == "7f ff 7f f0 00 00 07 ff"


def test_hand_computed_command_and_reply():
    command = MotorCommand(position=12.5, velocity=-65.0, kp=500.0, kd=5.0, torque=18.0)
    assert pack_command(command, MINI_CHEETAH_RANGES).hex(" ") == "ff ff 00 0f ff ff ff ff"
    # id 3, p = -12.5 (0x0000), v = +65 (0xfff), torque = 0 (0x7ff)
    assert pack_reply(3, -12.5, 65.0, 0.0, MINI_CHEETAH_RANGES).hex(" ") == "03 00 00 ff f7 ff"


# Frames with a distinct, unsaturated value in every field, so that two
# fields swapped, shifted or scaled show even when pack and unpack share the
# mistake. Each integer is worked out by hand from the firmware's
# u = int((x - low) (2^bits - 1) / (high - low)), then laid out as
# [p 16][v 12][kp 12][kd 12][t 12] (command) and [id 8][p 16][v 12][t 12] (reply).
HAND_COMMANDS = [
    # Cheetah 3 ranges: p 1.25 -> 36044.25 -> 0x8ccc; v -6.5 -> 1842.75 -> 0x732;
    # kp 250 -> 1023.75 -> 0x3ff; kd 2 -> 409.5 -> 0x199; t 25 -> 2252.25 -> 0x8cc
    (
        CHEETAH3_RANGES,
        MotorCommand(1.25, -6.5, 250.0, 2.0, 25.0),
        "8c cc 73 23 ff 19 98 cc",
        (36044, 1842, 1023, 409, 2252),
    ),
    # Mini Cheetah ranges: p -3 -> 24903.3 -> 0x6147; v 20 -> 2677.5 -> 0xa75;
    # kp 40 -> 327.6 -> 0x147; kd 1.5 -> 1228.5 -> 0x4cc; t -6 -> 1365 exactly
    # (12 * 4095 / 36: dividing first would give 1364.99.. and 0x554)
    (
        MINI_CHEETAH_RANGES,
        MotorCommand(-3.0, 20.0, 40.0, 1.5, -6.0),
        "61 47 a7 51 47 4c c5 55",
        (24903, 2677, 327, 1228, 1365),
    ),
]
# Cheetah 3 ranges, motor 2: p -2 -> 27524.7 -> 0x6b84; v 10 -> 2362.5 -> 0x93a;
# t -40 -> 1719.9 -> 0x6b7
HAND_REPLY = (CHEETAH3_RANGES, (2, -2.0, 10.0, -40.0), "02 6b 84 93 a6 b7", (27524, 2362, 1719))


def _decoded(u: int, field_range: tuple[float, float], bits: int) -> float:
    return record_codec_vectors.uint_to_float(u, *field_range, bits)


@pytest.mark.parametrize("ranges, command, frame, integers", HAND_COMMANDS, ids=["cheetah3", "mini_cheetah"])
def test_command_with_distinct_fields_matches_hand_computed_bytes(ranges, command, frame, integers):
    assert pack_command(command, ranges).hex(" ") == frame
    decoded = unpack_command(bytes.fromhex(frame), ranges)
    fields = ("position", "velocity", "kp", "kd", "torque")
    for field, u in zip(fields, integers):
        bits = 16 if field == "position" else 12
        assert getattr(decoded, field) == pytest.approx(_decoded(u, getattr(ranges, field), bits), abs=1e-12), field


def test_reply_with_distinct_fields_matches_hand_computed_bytes():
    ranges, (motor_id, p, v, t), frame, (up, uv, ut) = HAND_REPLY
    assert pack_reply(motor_id, p, v, t, ranges).hex(" ") == frame
    reply = unpack_reply(bytes.fromhex(frame), ranges)
    assert reply.motor_id == motor_id
    assert reply.position == pytest.approx(_decoded(up, ranges.position, 16), abs=1e-12)
    assert reply.velocity == pytest.approx(_decoded(uv, ranges.velocity, 12), abs=1e-12)
    assert reply.torque == pytest.approx(_decoded(ut, ranges.torque, 12), abs=1e-12)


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
            # truncation: the decoded value is at most one step below (to
            # the single precision both sides compute in)
            assert -FLOAT_SLACK <= error <= ranges.resolution(field) + FLOAT_SLACK, field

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
            assert -FLOAT_SLACK <= value - getattr(reply, field) <= ranges.resolution(field) + FLOAT_SLACK, field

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


def test_frame_packer_packs_every_motor_in_its_direction_offset_transmission_and_ranges():
    import numpy as np

    from cheetah3 import _core

    directions = np.array([1.0, -1.0, 1.0, -1.0])
    offsets = np.array([0.0, 0.3, -0.2, 1.0])
    transmissions = np.array([1.0, 1.0, 1.555, 1.555])  # the Mini Cheetah's knee belt on the last two
    ranges = [CHEETAH3_RANGES, MINI_CHEETAH_RANGES, CHEETAH3_RANGES, MINI_CHEETAH_RANGES]
    packer = _core.CommandFramePacker(directions, offsets, transmissions, [r.core for r in ranges])
    position, velocity = np.array([0.5, -1.0, 2.0, 0.1]), np.array([3.0, -4.0, 5.0, -6.0])
    kp, kd, torque = np.array([10.0, 20.0, 30.0, 40.0]), np.array([0.5, 1.0, 1.5, 2.0]), np.array([5, -6, 7, -8.0])
    frames = packer.pack(position, velocity, kp, kd, torque)
    assert len(frames) == 32
    for j in range(4):
        d, n = directions[j], transmissions[j]
        # the motor turns n times the joint, with 1/n of its torque and 1/n^2 of its stiffness
        motor_side = MotorCommand(
            d * n * position[j] + offsets[j], d * n * velocity[j], kp[j] / n**2, kd[j] / n**2, d * torque[j] / n
        )
        assert frames[8 * j : 8 * j + 8] == pack_command(motor_side, ranges[j]), j
    with pytest.raises(ProtocolError, match="non-finite"):
        packer.pack(np.full(4, np.nan), velocity, kp, kd, torque)


def test_the_recorded_vectors_are_the_reference_arithmetic(tmp_path, capsys):
    """The file holds what the transcription of the reference computes (so
    that a change to either shows): the script writes it again byte for
    byte."""
    recorded = REPOSITORY_ROOT / "tests" / "data" / "motor_codec_vectors.json"
    record_codec_vectors.main(["--out", str(tmp_path / "vectors.json")])
    assert capsys.readouterr().out == f"wrote {tmp_path / 'vectors.json'}\n"
    assert (tmp_path / "vectors.json").read_text() == recorded.read_text()
    assert json.loads((tmp_path / "vectors.json").read_text()) == VECTORS


def test_every_field_encodes_and_decodes_as_the_reference_bit_for_bit():
    for vector in VECTORS["fields"]:
        low, high = getattr(RANGES_BY_NAME[vector["ranges"]], vector["field"])
        bits = 16 if vector["field"] == "position" else 12
        where = f"{vector['ranges']} {vector['field']} {vector['value']!r}"
        assert float_to_uint(vector["value"], low, high, bits) == vector["code"], where
        assert uint_to_float(vector["code"], low, high, bits) == vector["decoded"], where


def test_commands_and_board_replies_are_the_reference_frames():
    for vector in VECTORS["commands"]:
        ranges = RANGES_BY_NAME[vector["ranges"]]
        command = MotorCommand(*(vector[field] for field in ("position", "velocity", "kp", "kd", "torque")))
        assert pack_command(command, ranges).hex(" ") == vector["frame"], vector
    for vector in VECTORS["replies"]:
        ranges = RANGES_BY_NAME[vector["ranges"]]
        frame = pack_reply(vector["motor_id"], vector["position"], vector["velocity"], vector["torque"], ranges)
        assert frame.hex(" ") == vector["frame"], vector


def test_values_at_a_threshold_quantise_as_the_reference_does():
    """Where double and single precision part: p = 4.809452056884766 is
    0xb13f in single precision (0xb13e in double), and the float just below
    P_MAX is 0xffff (0xfffe in double)."""
    assert pack_command(MotorCommand(position=4.809452056884766), MINI_CHEETAH_RANGES)[:2].hex() == "b13f"
    below_top = float(np.nextafter(np.float32(12.5), np.float32(0.0)))
    assert float_to_uint(below_top, -12.5, 12.5, 16) == 0xFFFF


def test_a_board_reply_out_of_range_spills_as_the_firmware_does():
    """The firmware does not clamp its reply: a torque beyond its range adds
    into the velocity's low bits, a position beyond its range wraps within
    its 16 bits; the host then reads values no motor had."""
    ranges = MINI_CHEETAH_RANGES
    spilled = unpack_reply(pack_reply(1, 0.0, 0.0, 30.0, ranges), ranges)  # torque range +-18 N m
    assert spilled.velocity != pytest.approx(0.0, abs=ranges.resolution("velocity"))
    wrapped = unpack_reply(pack_reply(1, -18.0, 0.0, 0.0, ranges), ranges)  # position range +-12.5 rad
    assert wrapped.position > 0.0
