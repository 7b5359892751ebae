"""The unix_datagram python-can interface (a CAN bus between processes of
one machine) and the emulated VectorNav on a pseudo-terminal."""

import os
import socket
import subprocess
import sys
import threading
import time

import can
import numpy as np
import pytest

from cheetah3.hardware.unix_datagram_bus import UnixDatagramBus, decode_frame, encode_frame, split_datagram
from cheetah3.hardware.vectornav import VectorNavImu, packet_from_robot_sample, robot_imu_sample, serial_reader
from cheetah3.hardware.vectornav_emulator import EmulatedVectorNav


@pytest.fixture
def channel(tmp_path):
    return str(tmp_path / "can0")


@pytest.fixture
def open_bus(channel):
    buses = []

    def make(**kwargs):
        bus = can.Bus(interface="unix_datagram", channel=channel, **kwargs)
        buses.append(bus)
        return bus

    yield make
    for bus in buses:
        bus.shutdown()


def test_the_interface_is_registered_with_python_can(open_bus):
    assert isinstance(open_bus(), UnixDatagramBus)


def test_a_frame_reaches_every_other_node_and_not_the_sender(open_bus):
    sender, first, second = open_bus(), open_bus(), open_bus()
    sender.send(can.Message(arbitration_id=0x123, data=b"\x01\x02\x03", is_extended_id=False))
    for node in (first, second):
        message = node.recv(0.5)
        assert message.arbitration_id == 0x123 and bytes(message.data) == b"\x01\x02\x03"
        assert not message.is_extended_id and message.dlc == 3
    assert sender.recv(0.0) is None
    assert first.recv(0.0) is None  # exactly one copy


def test_receive_own_messages_echoes_to_the_sender(open_bus):
    sender = open_bus(receive_own_messages=True)
    sender.send(can.Message(arbitration_id=7, data=b"\x00", is_extended_id=False))
    assert sender.recv(0.5).arbitration_id == 7


@pytest.mark.parametrize(
    "message",
    [
        can.Message(arbitration_id=0x1ABCDEF0, data=bytes(range(8)), is_extended_id=True),
        can.Message(arbitration_id=0x12, is_remote_frame=True, dlc=6, is_extended_id=False),
        can.Message(arbitration_id=0x12, data=bytes(range(48)), is_fd=True, bitrate_switch=True, is_extended_id=False),
    ],
    ids=["extended", "remote", "fd"],
)
def test_frames_keep_their_kind_through_socketcan_bytes(message):
    frame = encode_frame(message)
    assert len(frame) == (72 if message.is_fd else 16)
    decoded = decode_frame(frame, "c")
    assert message.equals(decoded, timestamp_delta=None, check_channel=False)


def test_bytes_of_the_wrong_size_are_not_a_frame():
    with pytest.raises(ValueError, match="16 or 72 bytes, got 5"):
        decode_frame(b"12345", "c")


def test_a_batch_of_frames_in_one_datagram_is_received_frame_by_frame(channel, open_bus):
    receiver = open_bus()
    messages = [can.Message(arbitration_id=i, data=bytes([i] * 8), is_extended_id=False) for i in (1, 2, 3)]
    sender = socket.socket(socket.AF_UNIX, socket.SOCK_DGRAM)
    try:
        (peer,) = os.listdir(channel)
        sender.sendto(b"".join(encode_frame(m) for m in messages), os.path.join(channel, peer))
        sender.sendto(b"x" * 20, os.path.join(channel, peer))
    finally:
        sender.close()
    for message in messages:
        assert message.equals(receiver.recv(0.5), timestamp_delta=None, check_channel=False)
    with pytest.raises(can.CanOperationError, match="got 20 bytes"):
        receiver.recv(0.5)
    assert split_datagram(encode_frame(messages[0]) * 2) == [encode_frame(messages[0])] * 2


@pytest.mark.realtime
def test_recv_waits_for_its_timeout_and_no_longer(open_bus):
    bus = open_bus()
    start = time.monotonic()
    assert bus.recv(0.05) is None
    assert 0.04 < time.monotonic() - start < 0.5


def test_a_node_that_died_is_dropped_and_sending_goes_on(channel, open_bus):
    sender, listener = open_bus(), open_bus()
    # another process opens a node on the bus and is killed: its socket file stays
    code = f"import can, os; bus = can.Bus(interface='unix_datagram', channel={channel!r}); os._exit(0)"
    subprocess.run([sys.executable, "-c", code], check=True, timeout=60)
    assert len(os.listdir(channel)) == 3
    sender.send(can.Message(arbitration_id=1, data=b"\x01", is_extended_id=False))
    assert listener.recv(0.5).arbitration_id == 1
    assert len(os.listdir(channel)) == 2  # the dead node's file is gone


def test_a_full_receive_queue_loses_frames_without_blocking_the_sender(open_bus):
    """Nobody reads the idle node: once its queue is full the sender drops
    each frame and goes on (a blocking send would never return: the join's
    timeout only keeps a broken build from hanging the suite). Every frame
    is either in the idle node's queue or counted as dropped."""
    sender, idle = open_bus(), open_bus()
    frames = 5000

    def send_all():
        for _ in range(frames):
            sender.send(can.Message(arbitration_id=1, data=b"\x00" * 8, is_extended_id=False))

    sending = threading.Thread(target=send_all, daemon=True)
    sending.start()
    sending.join(timeout=60)
    assert not sending.is_alive(), "the sender blocked on a full queue"
    queued = 0
    while idle.recv(0.0) is not None:
        queued += 1
    assert sender.dropped_frames > 0 and queued > 0
    assert queued + sender.dropped_frames == frames


def test_shutdown_removes_the_node(channel, open_bus):
    bus = open_bus()
    assert len(os.listdir(channel)) == 1
    bus.shutdown()
    assert os.listdir(channel) == []
    with pytest.raises(can.CanOperationError, match="shut down"):
        bus.send(can.Message(arbitration_id=1, data=b"", is_extended_id=False))


def test_a_folder_that_cannot_be_made_is_one_clear_error(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("")
    with pytest.raises(can.CanInitializationError, match="cannot open a node in"):
        can.Bus(interface="unix_datagram", channel=str(blocker / "can0"))


def test_a_robot_sample_survives_the_vectornav_packet():
    tilt = np.array([np.cos(0.2), np.sin(0.2), 0.0, 0.0])  # 0.4 rad of roll
    yawed = np.array([np.cos(0.5), 0.0, np.sin(0.1), np.sin(0.5)])
    for quaternion in (tilt, yawed / np.linalg.norm(yawed)):
        sample = np.concatenate([quaternion, [0.1, -0.2, 0.3], [0.5, -1.0, 9.7]])
        packet = packet_from_robot_sample(sample)
        payload = np.frombuffer(packet[4:44], dtype="<f4").astype(float)
        np.testing.assert_allclose(robot_imu_sample(payload), sample, atol=1e-6)


def test_the_emulated_vectornav_is_read_by_the_real_driver_through_a_serial_port(tmp_path):
    emulated = EmulatedVectorNav(tmp_path / "imu")
    try:
        sample = np.array([1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.25, 0.0, 0.0, 9.81])
        imu = VectorNavImu(serial_reader(str(tmp_path / "imu")), stale_after=1.0)
        for _ in range(3):
            emulated.send(sample)
        deadline = time.monotonic() + 2.0
        while imu.packets < 3 and time.monotonic() < deadline:
            try:
                read = imu.read()
            except TimeoutError:
                time.sleep(0.01)
        np.testing.assert_allclose(read, sample, atol=1e-6)
        assert imu.packets == 3 and imu.parser.crc_errors == 0
    finally:
        emulated.close()
    assert not (tmp_path / "imu").exists()
