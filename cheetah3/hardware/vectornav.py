"""The IMU driver of the Cheetah 3: a VectorNav in binary output mode.

The Cheetah 3 streams the VectorNav's quaternion, angular rate and
acceleration at 200 Hz, 115200 baud (MIT Cheetah-Software's VectorNav
set-up in `rt_vectornav.cpp`). One binary packet of that output is

  0xFA | group 0x01 | fields 0x0130 (u16, little-endian) | payload | CRC
                                                                 (u16, big-endian)

with the payload, little-endian float32: Quaternion (x, y, z, w; common
group bit 4), AngularRate (rad/s, bit 5) and Accel (m/s^2, bit 8), 40 bytes.
The CRC is CRC-16-CCITT (polynomial 0x1021, initial 0) over everything after
the sync byte; over the whole packet with its CRC it is 0.

The VectorNav's frames have z down (body: x forward, y right; world: north,
east, down). The robot's have z up (body: x forward, y left). Both differ by
a half turn about x, M = diag(1, -1, -1): R_robot = M R_vn M, so the
quaternion (w, x, y, z) becomes (w, x, -y, -z) and body vectors v become M v.
A mount that is not aligned with the body adds a fixed rotation
(`mount_rotation`, IMU axes to robot-body axes).

`VectorNavImu.read()` returns the 10-vector of cheetah3.world.simulated_sensors
(quaternion w, x, y, z; body angular velocity; body specific force) for
`ImuInput`: it drains the bytes waiting on the port, keeps the newest good
packet, and raises when none has come for `stale_after` seconds, so that
ImuInput holds the last sample, counts the failure, logs it and keeps its
time, on which the loop's supervisor trips (a damped stop).
"""

from __future__ import annotations

import binascii
import math
import os
import struct
import time
from collections.abc import Callable

import numpy as np
from pydrake.common.eigen_geometry import Quaternion
from pydrake.math import RotationMatrix

from cheetah3 import _core

SYNC = 0xFA
COMMON_GROUP = 0x01
QUATERNION, ANGULAR_RATE, ACCEL = 1 << 4, 1 << 5, 1 << 8
OUTPUT_FIELDS = QUATERNION | ANGULAR_RATE | ACCEL  # 0x0130
PAYLOAD = struct.Struct("<10f")  # quaternion x, y, z, w; angular rate (3); accel (3)
HEADER_SIZE = 4  # sync, group, two field bytes
PACKET_SIZE = HEADER_SIZE + PAYLOAD.size + 2
_Z_DOWN_TO_Z_UP = np.diag([1.0, -1.0, -1.0])
READ_SIZE = 4096  # bytes read at most at a time: about 90 packets


def crc16(data: bytes) -> int:
    """The VectorNav's CRC-16-CCITT (0x1021, initial 0: CRC-16/XMODEM) of
    `data`, by the standard library's C implementation (binascii's
    crc_hqx: 0.2 us a packet, where a Python loop took 18; the core's
    parser has its own, the same)."""
    return binascii.crc_hqx(data, 0)


def encode_packet(quaternion_xyzw, angular_rate, accel) -> bytes:
    """One binary packet of the Cheetah 3's output, as the VectorNav sends it
    (its own frames): used by tests and by emulators."""
    body = bytes([COMMON_GROUP]) + struct.pack("<H", OUTPUT_FIELDS)
    body += PAYLOAD.pack(*quaternion_xyzw, *angular_rate, *accel)
    return bytes([SYNC]) + body + struct.pack(">H", crc16(body))


class VectorNavParser:
    """Splits a byte stream into samples of the Cheetah 3's output (the
    compiled core's parser, `_core.VectorNavParser`).

    Bytes before a sync byte, packets of another output configuration and
    packets with a bad CRC are dropped and counted (`discarded_bytes`,
    `crc_errors`, `unexpected_packets`); a packet cut across reads is
    completed by the next ones.
    """

    def __init__(self) -> None:
        self.core = _core.VectorNavParser()

    def feed(self, data: bytes) -> list[np.ndarray]:
        """Adds bytes; returns the 10 payload floats (VectorNav frames:
        quaternion x, y, z, w; angular rate; accel) of each complete good
        packet, oldest first."""
        return self.core.feed(data)

    @property
    def discarded_bytes(self) -> int:
        return self.core.discarded_bytes

    @property
    def crc_errors(self) -> int:
        return self.core.crc_errors

    @property
    def unexpected_packets(self) -> int:
        return self.core.unexpected_packets


_GOOD, _BAD_QUATERNION = 0, 1  # the core's robot_imu_sample statuses (2: a rate or acceleration not finite)


def _checked(sample: np.ndarray, status: int, norm: float, mount_rotation: np.ndarray | None) -> np.ndarray:
    """The core's converted `sample`, or the ValueError of its `status`; turned by `mount_rotation`."""
    if status == _BAD_QUATERNION:  # not a rotation (zero, NaN): a sensor fault, not an attitude
        raise ValueError(f"VectorNav quaternion has norm {norm:.3g}")
    if status != _GOOD:
        raise ValueError("VectorNav angular rate or acceleration is not finite")
    if mount_rotation is not None:
        sample[:4] = _quaternion_times_rotation(sample[:4], np.asarray(mount_rotation).T)
        sample[4:7] = mount_rotation @ sample[4:7]
        sample[7:10] = mount_rotation @ sample[7:10]
    return sample


def robot_imu_sample(payload: np.ndarray, mount_rotation: np.ndarray | None = None) -> np.ndarray:
    """The robot's 10-vector IMU sample (quaternion w, x, y, z of the body in
    a z-up world; body angular velocity, rad/s; body specific force, m/s^2)
    from one packet's payload in the VectorNav's z-down frames (the
    compiled core's conversion).

    mount_rotation: R (3 x 3) from the IMU's (z-up-converted) axes to the
    robot body's, for a mount that is not aligned; None for an aligned one.
    """
    sample = np.empty(10)
    status, norm = _core.robot_imu_sample(np.asarray(payload, dtype=float)[:10], sample)
    return _checked(sample, status, norm, mount_rotation)


def packet_from_robot_sample(sample: np.ndarray) -> bytes:
    """The VectorNav packet (its z-down frames) of a robot IMU sample (10:
    quaternion w, x, y, z; body angular velocity; body specific force, z up),
    the inverse of `robot_imu_sample` for an aligned mount: what an
    emulated VectorNav sends."""
    w, x, y, z = sample[:4]
    return encode_packet([x, -y, -z, w], _Z_DOWN_TO_Z_UP @ sample[4:7], _Z_DOWN_TO_Z_UP @ sample[7:10])


def _quaternion_times_rotation(quaternion: np.ndarray, rotation: np.ndarray) -> np.ndarray:
    """The quaternion of R(q) @ rotation (w, x, y, z)."""
    product = RotationMatrix(Quaternion(quaternion)) @ RotationMatrix(rotation)
    return product.ToQuaternion().wxyz()


class VectorNavImu:
    """Reads the Cheetah 3's VectorNav output from a byte stream.

    Args:
      read_available: returns the bytes waiting now (b"" if none); never
        blocks. `serial_reader(port, baud)` makes one for a serial port.
      stale_after: seconds without a good packet before `read` raises (the
        output is 200 Hz; 25 ms is five packets).
      mount_rotation: see `robot_imu_sample`.
      clock: time source (s), for tests.
    """

    def __init__(
        self,
        read_available: Callable[[], bytes],
        stale_after: float = 0.025,
        mount_rotation: np.ndarray | None = None,
        clock: Callable[[], float] = time.monotonic,
    ):
        self._read_available = read_available
        self._stale_after = stale_after
        self._mount_rotation = mount_rotation
        self._clock = clock
        self.parser = VectorNavParser()
        self.packets = 0
        self._latest: np.ndarray | None = None
        self._sample = np.empty(10)  # the core writes the newest packet's sample here
        self._latest_time = -math.inf

    def read(self) -> np.ndarray:
        """The newest IMU sample (10), from the packets received so far
        (split, checked and converted in one call of the core)."""
        packets, status, norm = self.parser.core.feed_newest_sample(self._read_available(), self._sample)
        now = self._clock()
        if packets:
            self.packets += packets
            self._latest = _checked(self._sample.copy(), status, norm, self._mount_rotation)
            self._latest_time = now
        if self._latest is None or now - self._latest_time > self._stale_after:
            age = "none yet" if self._latest is None else f"last {1e3 * (now - self._latest_time):.0f} ms ago"
            raise TimeoutError(f"VectorNav IMU: no good packet ({age}; {self.parser.crc_errors} CRC errors)")
        return self._latest


def serial_reader(port: str, baud: int = 115200) -> Callable[[], bytes]:
    """A non-blocking `read_available` for a serial port (needs pyserial)."""
    try:
        import serial
    except ImportError as error:
        raise RuntimeError("hardware.imu_port needs pyserial: pip install pyserial") from error
    connection = serial.Serial(port, baud, timeout=0)
    descriptor = connection.fileno()  # opened non-blocking

    def read_available() -> bytes:
        # straight from the descriptor: pyserial's read (an ioctl, a select
        # and its own bookkeeping) cost tens of us at every tick
        try:
            return os.read(descriptor, READ_SIZE)
        except BlockingIOError:
            return b""

    read_available.connection = connection  # the port stays open as long as the reader lives
    return read_available
