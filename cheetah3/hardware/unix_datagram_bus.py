"""UnixDatagramBus: a python-can interface whose bus is a folder of Unix
domain datagram sockets, so that processes on one machine share a CAN bus
with no network traffic (python-can's `virtual` bus is in-process only, and
SocketCAN's `vcan` needs a kernel module these machines lack).

    can.Bus(interface="unix_datagram", channel="/tmp/robot/can0")

The channel is a folder (created if missing). Every bus opened on it binds
one socket there, and a frame sent on it goes to every other socket in the
folder, as a frame on a CAN bus reaches every other node. A frame travels in
SocketCAN's own layout (struct can_frame, 16 bytes, or struct canfd_frame,
72 bytes for CAN FD), so that it reads the same as on a robot's `socketcan`
bus. A datagram holds one frame, or several classic frames back to back (a
batch: the motor buses' compiled ends send a bus's frames of a round, and
their replies, as one, so that each reader wakes once per bus; this bus
reads a batch's frames one at a time, in order, and sends one frame per
datagram). Sending never blocks: a node whose receive queue is full loses the
frame (a CAN controller with a full receive FIFO does too), and a node that
is gone (its socket refuses) is dropped from the bus. Frames are not echoed
to the sender unless `receive_own_messages=True`.

Registered with python-can as the `unix_datagram` interface (the
`can.interface` entry point in pyproject.toml).
"""

from __future__ import annotations

import collections
import contextlib
import errno
import itertools
import math
import os
import select
import socket
import struct
import time
from pathlib import Path

import can

# struct can_frame / canfd_frame (linux/can.h): id with flags, length, flags, 2 reserved bytes, data
_CLASSIC = struct.Struct("=IB3x8s")
_FD = struct.Struct("=IBB2x64s")
CAN_EFF_FLAG = 0x80000000
CAN_RTR_FLAG = 0x40000000
CAN_ERR_FLAG = 0x20000000
CAN_EFF_MASK = 0x1FFFFFFF
CANFD_BRS = 0x01
CANFD_ESI = 0x02
_SOCKET_SUFFIX = ".sock"
MAX_FRAMES_PER_DATAGRAM = 64  # classic frames in a batch at most (the core's kMaxFramesPerDatagram)
_MAX_DATAGRAM = MAX_FRAMES_PER_DATAGRAM * _CLASSIC.size
PEER_REFRESH_PERIOD = 1e-3  # s between re-reads of the folder's nodes while sending
_instances = itertools.count()


def encode_frame(message: can.Message) -> bytes:
    """The SocketCAN bytes of `message`."""
    can_id = message.arbitration_id & CAN_EFF_MASK
    if message.is_extended_id:
        can_id |= CAN_EFF_FLAG
    if message.is_remote_frame:
        can_id |= CAN_RTR_FLAG
    if message.is_error_frame:
        can_id |= CAN_ERR_FLAG
    data = bytes(message.data)
    if message.is_fd:
        flags = (CANFD_BRS if message.bitrate_switch else 0) | (CANFD_ESI if message.error_state_indicator else 0)
        return _FD.pack(can_id, len(data), flags, data)
    return _CLASSIC.pack(can_id, message.dlc if message.is_remote_frame else len(data), data)


def decode_frame(frame: bytes, channel: str) -> can.Message:
    """The message in SocketCAN bytes; ValueError for bytes of another size."""
    if len(frame) == _CLASSIC.size:
        can_id, length, data = _CLASSIC.unpack(frame)
        flags, is_fd = 0, False
    elif len(frame) == _FD.size:
        can_id, length, flags, data = _FD.unpack(frame)
        is_fd = True
    else:
        raise ValueError(f"a CAN frame is {_CLASSIC.size} or {_FD.size} bytes, got {len(frame)}")
    remote = bool(can_id & CAN_RTR_FLAG)
    return can.Message(
        timestamp=time.time(),
        arbitration_id=can_id & CAN_EFF_MASK,
        is_extended_id=bool(can_id & CAN_EFF_FLAG),
        is_remote_frame=remote,
        is_error_frame=bool(can_id & CAN_ERR_FLAG),
        dlc=length,
        data=None if remote else data[:length],
        is_fd=is_fd,
        bitrate_switch=bool(flags & CANFD_BRS),
        error_state_indicator=bool(flags & CANFD_ESI),
        channel=channel,
        check=False,
    )


def split_datagram(datagram: bytes) -> list[bytes]:
    """The frames of one datagram: itself for an FD frame, else its classic
    frames in order; ValueError for a size that is neither."""
    size = len(datagram)
    if size == _FD.size:
        return [datagram]
    if size == 0 or size % _CLASSIC.size or size > _MAX_DATAGRAM:
        raise ValueError(
            f"a datagram holds a CAN FD frame ({_FD.size} bytes) or 1 to {MAX_FRAMES_PER_DATAGRAM} frames of "
            f"{_CLASSIC.size} bytes, got {size} bytes"
        )
    return [datagram[start : start + _CLASSIC.size] for start in range(0, size, _CLASSIC.size)]


class UnixDatagramBus(can.BusABC):
    """See the module docstring. `channel`: the bus's folder."""

    def __init__(
        self,
        channel: str,
        can_filters=None,
        receive_own_messages: bool = False,
        fd: bool = True,
        **kwargs,
    ):
        if not channel:
            raise can.CanInitializationError("unix_datagram: the channel must name a folder")
        self.channel = str(channel)
        self.channel_info = f"Unix datagram CAN bus in {self.channel}"
        self._folder = Path(self.channel)
        self._receive_own = receive_own_messages
        self.dropped_frames = 0  # frames a full peer queue lost
        try:
            self._folder.mkdir(parents=True, exist_ok=True)
            self._address = str(self._folder / f"node-{os.getpid()}-{next(_instances)}{_SOCKET_SUFFIX}")
            with contextlib.suppress(FileNotFoundError):
                os.unlink(self._address)
            self._socket = socket.socket(socket.AF_UNIX, socket.SOCK_DGRAM)
            self._socket.bind(self._address)
        except OSError as error:
            raise can.CanInitializationError(f"unix_datagram: cannot open a node in {self.channel}: {error}") from error
        self._socket.setblocking(False)
        self._batch: collections.deque[bytes] = collections.deque()  # a batch's frames not yet received
        self._peers: list[str] = []
        self._folder_version = -1
        self._peers_read_at = -math.inf
        self._can_protocol = can.CanProtocol.CAN_FD if fd else can.CanProtocol.CAN_20
        super().__init__(channel=channel, can_filters=can_filters, **kwargs)

    def refresh_peers(self) -> None:
        """The other sockets in the folder, re-read when the folder changes
        (send does it for every frame; the motor transport, whose core
        sends the frames to these peers through a socket connected to each
        and reads the replies on this node's socket, when the core finds the
        folder changed since `folder_version`, or a peer gone)."""
        try:
            version = os.stat(self._folder).st_mtime_ns
        except FileNotFoundError:
            self._peers = []
            return
        if version == self._folder_version:
            return
        self._folder_version = version
        own = os.path.basename(self._address)
        self._peers = [
            entry.path
            for entry in os.scandir(self._folder)
            if entry.name.endswith(_SOCKET_SUFFIX) and (entry.name != own or self._receive_own)
        ]

    def refresh_peers_when_due(self) -> None:
        """refresh_peers() at most every PEER_REFRESH_PERIOD (send's, and
        the emulated motor boards' when the core answers on the socket)."""
        now = time.monotonic()
        if now - self._peers_read_at >= PEER_REFRESH_PERIOD:
            self._peers_read_at = now
            self.refresh_peers()

    def send(self, msg: can.Message, timeout: float | None = None) -> None:
        """Sends `msg` to every other node of the bus; never blocks. The
        peers are re-read at most every PEER_REFRESH_PERIOD (a node that
        joins misses the frames of that first millisecond, as a CAN node
        does until it is in step with the bus)."""
        if self._is_shutdown:
            raise can.CanOperationError("unix_datagram: the bus is shut down")
        frame = encode_frame(msg)
        self.refresh_peers_when_due()
        gone = []
        for peer in self._peers:
            try:
                self._socket.sendto(frame, peer)
            except BlockingIOError:
                self.dropped_frames += 1
            except (ConnectionRefusedError, FileNotFoundError):
                gone.append(peer)  # a node that closed, or a process that died
            except OSError as error:
                if error.errno != errno.ENOBUFS:
                    raise can.CanOperationError(f"unix_datagram: send to {peer} failed: {error}") from error
                self.dropped_frames += 1
        for peer in gone:
            self.forget_peer(peer)

    @property
    def folder_version(self) -> int:
        """The folder's modification time (os.stat's st_mtime_ns) when
        refresh_peers() last read its nodes (-1: never)."""
        return self._folder_version

    @property
    def peers(self) -> list[str]:
        """The other nodes' socket paths as of the last refresh_peers() (the
        same list until the folder changes)."""
        return self._peers

    def forget_peer(self, peer: str) -> None:
        """Drops a node that refused a frame (it closed, or its process
        died) and removes its socket file, which nobody is bound to."""
        with contextlib.suppress(ValueError):
            self._peers.remove(peer)
        with contextlib.suppress(OSError):
            os.unlink(peer)

    def _recv_internal(self, timeout: float | None):
        if not self._batch:
            if timeout is None or timeout > 0:
                ready, _, _ = select.select([self._socket], [], [], timeout)
                if not ready:
                    return None, False
            try:
                # MSG_TRUNC: the datagram's own size, should it not fit
                datagram = self._socket.recv(_MAX_DATAGRAM, socket.MSG_TRUNC)
            except BlockingIOError:
                return None, False
            except OSError as error:
                raise can.CanOperationError(f"unix_datagram: receive failed: {error}") from error
            try:
                self._batch.extend(split_datagram(datagram))
            except ValueError as error:
                raise can.CanOperationError(f"unix_datagram: {error}") from error
        return decode_frame(self._batch.popleft(), self.channel), False

    def fileno(self) -> int:
        return self._socket.fileno()

    def shutdown(self) -> None:
        if self._is_shutdown:
            return
        super().shutdown()
        self._socket.close()
        with contextlib.suppress(OSError):
            os.unlink(self._address)


__all__ = ["UnixDatagramBus", "encode_frame", "decode_frame", "split_datagram"]
