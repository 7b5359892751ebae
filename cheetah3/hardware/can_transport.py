"""CanMotorTransport: the host side of the motor buses.

Each tick it sends one frame to every motor (commands in joint space are
turned into motor space by the layout, clamped and packed), then collects
the replies until every motor has answered or a deadline passes, and keeps
the last reply of each motor with its arrival time. A reply that came after
its deadline is read before the next round's frames go out: the MIT
protocol's replies carry no sequence number, so one left queued would be
taken for the next round's, and that motor would read a round late from
then on, a further round with every further late reply. Nothing raises on a bad
bus: send errors, corrupt or unknown frames are counted and logged (once per
kind and motor, so a 1 kHz loop does not flood the log), and a motor that
stops answering shows as a growing count of consecutive missed replies,
which the safety supervisor turns into a fault.

A bus that takes SocketCAN frames itself (UnixDatagramBus) is driven with
raw frames; any other python-can bus through python-can Messages.
"""

import dataclasses
import logging
import time

import can
import numpy as np

from cheetah3 import _core
from cheetah3.hardware.motor_layout import HOST_ID, MotorLayout
from cheetah3.hardware.motor_protocol import ProtocolError, unpack_reply
from cheetah3.hardware.safety_supervisor import JointCommands, JointMeasurements
from cheetah3.hardware.unix_datagram_bus import CLASSIC_FRAME, frame_fields
from cheetah3.robot.robot_description import NUM_JOINTS

LOGGER = logging.getLogger("cheetah3.can")


@dataclasses.dataclass
class TransportCounters:
    """Frames sent and received, and every kind of problem seen."""

    sent: int = 0
    received: int = 0
    send_errors: int = 0
    corrupt_frames: int = 0
    unknown_ids: int = 0
    missed_replies: int = 0
    late_replies: int = 0


class _MessageChannel:
    """One bus through python-can's Messages (any interface)."""

    def __init__(self, bus):
        self._bus = bus

    def begin_round(self) -> None:
        pass

    def send(self, can_id: int, data: bytes) -> None:
        self._bus.send(can.Message(arbitration_id=can_id, data=data, is_extended_id=False))

    def receive(self) -> tuple[int, bool, bytes] | None:
        message = self._bus.recv(0.0)
        return None if message is None else (message.arbitration_id, message.is_error_frame, bytes(message.data))


class _FrameChannel:
    """One bus that sends and receives frames in SocketCAN's layout itself
    (send_frame / recv_frame, as UnixDatagramBus does): no python-can
    Message is built on either side (in emulation at 1 kHz the round's
    sends went from 211 to 118 us)."""

    def __init__(self, bus):
        self._bus = bus

    def begin_round(self) -> None:
        self._bus.refresh_peers()  # who is on the bus, once a round

    def send(self, can_id: int, data: bytes) -> None:
        self._bus.send_frame(CLASSIC_FRAME.pack(can_id, len(data), data))

    def receive(self) -> tuple[int, bool, bytes] | None:
        frame = self._bus.recv_frame()
        if frame is None:
            return None
        try:
            return frame_fields(frame)
        except ValueError as error:
            raise can.CanOperationError(str(error)) from error


def _channel(bus):
    frames = all(hasattr(bus, name) for name in ("send_frame", "recv_frame", "refresh_peers"))
    return _FrameChannel(bus) if frames else _MessageChannel(bus)


class CanMotorTransport:
    """Talks to the motors of `layout` over `buses` (channel -> python-can bus)."""

    def __init__(self, layout: MotorLayout, buses: dict, clock=time.monotonic):
        missing = [channel for channel in layout.channels if channel not in buses]
        if missing:
            raise ValueError(f"no CAN bus given for channels {missing}")
        self.layout = layout
        self.buses = buses
        self._channels = {channel: _channel(bus) for channel, bus in buses.items()}
        self.clock = clock
        self.counters = TransportCounters()
        self._joint_of = {(m.channel, m.can_id): m.joint for m in layout.motors}
        self._motors = sorted(layout.motors, key=lambda m: m.joint)
        self._send_order = sorted(self._motors, key=lambda m: (m.can_id, m.channel))
        self._packer = _core.CommandFramePacker(
            np.array([m.direction for m in self._motors]),
            np.array([m.offset for m in self._motors]),
            np.array([m.transmission for m in self._motors]),
            [m.ranges.core for m in self._motors],
        )
        self._reported: set = set()
        nan = np.full(NUM_JOINTS, np.nan)
        self.measurements = JointMeasurements(nan.copy(), nan.copy(), nan.copy(), np.full(NUM_JOINTS, -np.inf))
        self._awaiting: set[int] = set()
        # before a round: at most two frames per motor of each bus read as late replies
        self._late_frames_read_at_most = {c: 2 * len(layout.on_channel(c)) for c in layout.channels}

    def _report(self, key, message: str, *args) -> None:
        if key not in self._reported:
            self._reported.add(key)
            LOGGER.warning(message, *args)

    def send(self, commands: JointCommands, special: bytes | None = None) -> None:
        """One frame per motor: `special` to every motor if given, else each
        joint's command (packed for all motors in one call of the core),
        interleaved across the buses (abad of every leg, then hips, then knees)."""
        self._read_late_replies()
        for channel in self._channels.values():
            channel.begin_round()
        frames = None
        if special is None:
            frames = self._packer.pack(commands.position, commands.velocity, commands.kp, commands.kd, commands.torque)
        for motor in self._send_order:
            j = motor.joint
            data = special if frames is None else frames[8 * j : 8 * j + 8]
            try:
                self._channels[motor.channel].send(motor.can_id, data)
                self.counters.sent += 1
                self._awaiting.add(j)
            except (can.CanError, OSError) as error:
                self.counters.send_errors += 1
                self.measurements.missed[j] += 1  # no frame out, so no reply this exchange
                self._report(("send", motor.channel), "CAN send failed on %s: %s", motor.channel, error)

    def _read_late_replies(self) -> None:
        """Reads what the buses hold from earlier rounds (replies past their
        deadline: the freshest measurement there is), at most two frames per
        motor of the bus so that a babbling bus cannot hold the loop."""
        for channel, most in self._late_frames_read_at_most.items():
            for _ in range(most):
                try:
                    frame = self._channels[channel].receive()
                except (can.CanError, OSError) as error:
                    self._report(("recv", channel), "CAN receive failed on %s: %s", channel, error)
                    break
                if frame is None:
                    break
                if self._handle(channel, *frame):
                    self.counters.late_replies += 1

    def collect(self, deadline: float) -> JointMeasurements:
        """Reads replies until every motor sent this tick has answered or
        the clock passes `deadline`; returns the latest measurements. A
        reply already queued by the deadline came in time, however long
        reading the queue takes: past the deadline the queues are read on
        while they hold frames, for at most one pass per motor (so that a
        babbling bus cannot hold the loop)."""
        channels = self.layout.channels
        late_passes = 0
        while self._awaiting:
            got_any = False
            for channel in channels:
                try:
                    frame = self._channels[channel].receive()
                except (can.CanError, OSError) as error:
                    self._report(("recv", channel), "CAN receive failed on %s: %s", channel, error)
                    continue
                if frame is not None:
                    got_any = True
                    self._handle(channel, *frame)
            if self.clock() >= deadline:
                late_passes += 1
                if not got_any or late_passes > len(self.layout.motors):
                    break
            elif not got_any:
                time.sleep(20e-6)
        self.counters.missed_replies += len(self._awaiting)
        for joint in self._awaiting:
            self.measurements.missed[joint] += 1
        self._awaiting.clear()
        return self.measurements

    def _handle(self, channel: str, arbitration_id: int, is_error_frame: bool, data: bytes) -> bool:
        """Takes one frame from `channel`; True if it was a motor's reply."""
        if is_error_frame or arbitration_id != HOST_ID:
            return False
        if len(data) < 6 or len(data) > 8:
            self.counters.corrupt_frames += 1
            self._report(("corrupt", channel), "corrupt reply on %s: %s", channel, data.hex() or "(empty)")
            return False
        joint = self._joint_of.get((channel, data[0]))
        if joint is None:
            self.counters.unknown_ids += 1
            self._report(("unknown", channel, data[0]), "reply from unknown motor id %d on %s", data[0], channel)
            return False
        motor = self._motors[joint]
        try:
            reply = unpack_reply(data, motor.ranges)
        except ProtocolError as error:
            self.counters.corrupt_frames += 1
            self._report(("corrupt", channel), "corrupt reply on %s: %s", channel, error)
            return False
        m = self.measurements
        n = motor.transmission
        m.position[joint] = motor.direction * (reply.position - motor.offset) / n
        m.velocity[joint] = motor.direction * reply.velocity / n
        m.torque[joint] = motor.direction * reply.torque * n
        m.reply_time[joint] = self.clock()
        m.missed[joint] = 0
        self.counters.received += 1
        self._awaiting.discard(joint)
        return True
