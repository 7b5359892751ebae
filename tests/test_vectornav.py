"""The VectorNav IMU driver: CRC, packet layout, stream parsing, frames, and
staleness, on synthetic byte streams."""

import math
import struct

import numpy as np
import pytest
from pydrake.math import RollPitchYaw, RotationMatrix
from pydrake.systems.analysis import Simulator

from cheetah3.hardware.imu_input import ImuInput
from cheetah3.hardware.vectornav import (
    PACKET_SIZE,
    VectorNavImu,
    VectorNavParser,
    crc16,
    encode_packet,
    robot_imu_sample,
)
from cheetah3.signals import ImuSampleVector

LEVEL = ([0.0, 0.0, 0.0, 1.0], [0.0, 0.0, 0.0], [0.0, 0.0, -9.81])  # at rest, level (z-down frames)


def test_crc_is_ccitt_and_closes_the_packet():
    assert crc16(b"123456789") == 0x31C3  # the CRC-16/XMODEM check value
    packet = encode_packet(*LEVEL)
    assert len(packet) == PACKET_SIZE == 46
    assert packet[:4] == bytes([0xFA, 0x01, 0x30, 0x01])  # sync, common group, fields 0x0130 little-endian
    assert struct.unpack_from("<f", packet, 4 + 12)[0] == 1.0  # w last in the quaternion
    assert crc16(packet[1:]) == 0  # the CRC over the packet with its CRC


def test_parser_resynchronises_over_garbage_cuts_and_corruption():
    parser = VectorNavParser()
    first = encode_packet([0.0, 0.0, 0.0, 1.0], [0.1, 0.2, 0.3], [0.0, 0.0, -9.81])
    second = encode_packet([0.0, 0.0, 0.0, 1.0], [0.4, 0.5, 0.6], [0.0, 0.0, -9.81])
    corrupt = bytearray(encode_packet(*LEVEL))
    corrupt[10] ^= 0x40
    stream = b"\x00\x13\xfa\x02" + first + bytes(corrupt) + second
    samples = parser.feed(stream[:30]) + parser.feed(stream[30:61]) + parser.feed(stream[61:])
    assert len(samples) == 2
    np.testing.assert_allclose(samples[0][4:7], [0.1, 0.2, 0.3], rtol=1e-6)
    np.testing.assert_allclose(samples[1][4:7], [0.4, 0.5, 0.6], rtol=1e-6)
    assert parser.crc_errors >= 1 and parser.discarded_bytes >= 4


def _vectornav_quaternion_xyzw(roll, pitch, yaw):
    """The VectorNav's attitude (z-down frames) from its roll, pitch, yaw."""
    w, x, y, z = RotationMatrix(RollPitchYaw(roll, pitch, yaw)).ToQuaternion().wxyz()
    return [x, y, z, w]


def test_frames_convert_from_z_down_to_z_up():
    sample = robot_imu_sample(np.concatenate(LEVEL))
    np.testing.assert_allclose(sample[:4], [1.0, 0.0, 0.0, 0.0])
    np.testing.assert_allclose(sample[7:], [0.0, 0.0, 9.81])  # specific force points up at rest
    # right side down (VectorNav roll +), nose up (pitch +), heading east (yaw +)
    roll, pitch, yaw = 0.1, 0.2, 0.5
    payload = np.concatenate([_vectornav_quaternion_xyzw(roll, pitch, yaw), [0.3, 0.2, 0.1], [1.0, 2.0, -9.0]])
    sample = robot_imu_sample(payload)
    rpy = RollPitchYaw(RotationMatrix(_quaternion(sample[:4]))).vector()
    # the robot's z-up frames: roll keeps its sign, pitch and yaw change theirs
    np.testing.assert_allclose(rpy, [roll, -pitch, -yaw], atol=1e-9)
    np.testing.assert_allclose(sample[4:7], [0.3, -0.2, -0.1])
    np.testing.assert_allclose(sample[7:], [1.0, -2.0, 9.0])


def _quaternion(wxyz):
    from pydrake.common.eigen_geometry import Quaternion

    return Quaternion(np.asarray(wxyz) / np.linalg.norm(wxyz))


def test_a_mount_rotation_turns_the_body_axes():
    yawed_mount = RotationMatrix.MakeZRotation(math.pi / 2).matrix()  # IMU x along the body's y
    sample = robot_imu_sample(np.concatenate(LEVEL[:1] + ([0.0, 0.0, 0.0], [1.0, 0.0, -9.81])), yawed_mount)
    np.testing.assert_allclose(sample[7:], [0.0, 1.0, 9.81], atol=1e-12)
    body_yaw = RollPitchYaw(RotationMatrix(_quaternion(sample[:4]))).yaw_angle()
    assert body_yaw == pytest.approx(-math.pi / 2)


def test_a_bad_quaternion_is_a_named_error():
    with pytest.raises(ValueError, match="quaternion has norm"):
        robot_imu_sample(np.zeros(10))


class FakePort:
    def __init__(self):
        self.waiting = b""

    def read_available(self) -> bytes:
        data, self.waiting = self.waiting, b""
        return data


def test_the_reader_keeps_the_newest_sample_and_raises_when_stale():
    port, now = FakePort(), [0.0]
    imu = VectorNavImu(port.read_available, stale_after=0.025, clock=lambda: now[0])
    with pytest.raises(TimeoutError, match="none yet"):
        imu.read()
    port.waiting = encode_packet(*LEVEL) + encode_packet([0.0, 0.0, 0.0, 1.0], [0.5, 0.0, 0.0], [0.0, 0.0, -9.81])
    assert imu.read()[4] == pytest.approx(0.5) and imu.packets == 2
    now[0] = 0.02
    assert imu.read()[4] == pytest.approx(0.5)  # no new packet, still fresh
    now[0] = 0.05
    with pytest.raises(TimeoutError, match="last 50 ms ago"):
        imu.read()


def test_imu_input_holds_the_last_sample_when_the_driver_goes_stale():
    port, now = FakePort(), [0.0]
    imu = VectorNavImu(port.read_available, stale_after=0.025, clock=lambda: now[0])
    port.waiting = encode_packet([0.0, 0.0, 0.0, 1.0], [0.5, 0.0, 0.0], [0.0, 0.0, -9.81])
    system = ImuInput(imu.read, 0.001)
    simulator = Simulator(system)
    simulator.Initialize()  # the first sample
    context = simulator.get_context()
    assert system.GetOutputPort("imu").Eval(context)[4] == pytest.approx(0.5)
    now[0] = 1.0  # the IMU stopped sending
    simulator.AdvanceTo(0.0015)
    assert system.failed_reads(context) == 2  # the periodic samples at 0 and 1 ms, counted in the context
    assert system.GetOutputPort("imu").Eval(context)[4] == pytest.approx(0.5)


def test_imu_input_keeps_when_its_reads_began_to_fail_and_waits_for_the_first_sample():
    """lost_since: NaN while the reads succeed, then the run's time of the
    first that failed, kept (the supervisor trips on it); the initialization
    waits for an IMU that starts sending late, and one that never does is
    lost from the start."""
    level = ImuSampleVector.of(quaternion=[1.0, 0.0, 0.0, 0.0]).value()
    replies = iter([TimeoutError("none yet")] * 3 + [level, level])

    def late_imu():
        reply = next(replies, None)
        if isinstance(reply, Exception) or reply is None:
            raise reply if reply is not None else TimeoutError("stopped")
        return reply

    system = ImuInput(late_imu, 0.001)
    simulator = Simulator(system)
    simulator.Initialize()  # three failed reads, waited through, then the first sample
    context = simulator.get_context()
    lost = system.GetOutputPort("lost_since")
    assert system.failed_reads(context) == 0 and np.isnan(lost.Eval(context)[0])
    simulator.AdvanceTo(0.0035)  # the read at 0 ms is the last good one: those at 1, 2 and 3 ms fail
    assert system.failed_reads(context) == 3 and lost.Eval(context)[0] == 0.001
    assert system.GetOutputPort("imu").Eval(context)[0] == 1.0  # the last sample held

    def silent():
        raise TimeoutError("VectorNav IMU: no good packet (none yet; 0 CRC errors)")

    never = ImuInput(silent, 0.001, first_sample_timeout=0.02)
    simulator = Simulator(never)
    simulator.Initialize()
    context = simulator.get_context()
    assert never.failed_reads(context) == 1 and never.GetOutputPort("lost_since").Eval(context)[0] == 0.0


def test_a_non_finite_rate_is_a_named_error_and_the_reader_holds_its_last_sample():
    with pytest.raises(ValueError, match="angular rate or acceleration is not finite"):
        robot_imu_sample(np.concatenate(LEVEL[:1] + ([0.0, math.nan, 0.0], LEVEL[2])))
    port = FakePort()
    imu = VectorNavImu(port.read_available, stale_after=0.025, clock=lambda: 0.0)
    port.waiting = encode_packet([0.0, 0.0, 0.0, 1.0], [0.5, 0.0, 0.0], [0.0, 0.0, -9.81])
    assert imu.read()[4] == pytest.approx(0.5)
    port.waiting = encode_packet([0.0, 0.0, 0.0, 1.0], [math.inf, 0.0, 0.0], [0.0, 0.0, -9.81])
    with pytest.raises(ValueError, match="not finite"):
        imu.read()
    assert imu.read()[4] == pytest.approx(0.5) and imu.packets == 2  # the last good sample, held
