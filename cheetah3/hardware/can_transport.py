"""CanMotorTransport: the host side of the motor buses.

Each tick it sends one frame to every motor (commands in joint space are
turned into motor space by the layout, clamped and packed), then collects
the replies until every motor has answered or a deadline passes, and writes
the last reply of each motor with its arrival time into the measurements it
is handed (a MotorBusState: the measurements and the frame counters, which
its owner keeps; CanLegHardware keeps them in its Drake context). The
transport is I/O only: between exchanges it holds no measurement and no
count, only the buses, the codec and the log's record of what it already
reported. A reply that came after
its deadline is read before the next round's frames go out: the MIT
protocol's replies carry no sequence number, so one left queued would be
taken for the next round's, and that motor would read a round late from
then on, a further round with every further late reply. Nothing raises on a bad
bus: send errors, corrupt or unknown frames are counted and logged (once per
kind and motor, so a 1 kHz loop does not flood the log), and a motor that
stops answering shows as a growing count of consecutive missed replies,
which the safety supervisor turns into a fault.

When every bus is a frame socket (UnixDatagramBus), a round's frames are
sent, and the queued replies read and decoded, by the compiled core
(MotorBusExchange: one call per send or pass, no Python per frame); on
any other python-can interface (socketcan, virtual, ...) through
python-can's Messages, each reply decoded by the same core object.
"""

import dataclasses
import logging
import os
import select
import time

import can
import numpy as np

from cheetah3 import _core
from cheetah3.hardware.motor_layout import HOST_ID, MotorLayout
from cheetah3.hardware.safety_supervisor import JointCommands, JointMeasurements
from cheetah3.robot.robot_description import JOINT_NAMES, NUM_JOINTS
from cheetah3.signals import CanCounterVector

LOGGER = logging.getLogger("cheetah3.can")
_CORRUPT, _UNKNOWN_MOTOR, _IMPLAUSIBLE = 1, 2, 3  # MotorBusExchange.take_reply's outcomes (0: taken)
# where each count lies in a CanCounterVector
_SENT, _RECEIVED, _SEND_ERRORS, _CORRUPT_FRAMES, _IMPLAUSIBLE_REPLIES, _UNKNOWN_IDS = (
    CanCounterVector.slice(name).start
    for name in ("sent", "received", "send_errors", "corrupt_frames", "implausible_replies", "unknown_ids")
)
_MISSED_REPLIES, _LATE_REPLIES, _DROPPED_FRAMES = (
    CanCounterVector.slice(name).start for name in ("missed_replies", "late_replies", "dropped_frames")
)


@dataclasses.dataclass
class MotorBusState:
    """What an exchange updates, handed to the transport by whoever keeps it
    between exchanges: the joint measurements (the last replies, the missed
    and implausible counts) and the frame counters (`counters`, laid out as
    CanCounterVector). The transport writes into its arrays in place."""

    measured: JointMeasurements
    counters: np.ndarray
    # 1 for each motor whose reply to the last round is still to be taken
    # (the pipelined exchange's, between its rounds; 0 in lock step), and
    # by when they count as in time (one value, s on the transport's clock)
    awaiting: np.ndarray = dataclasses.field(default_factory=lambda: np.zeros(NUM_JOINTS))
    reply_deadline: np.ndarray = dataclasses.field(default_factory=lambda: np.zeros(1))

    @classmethod
    def unknown(cls) -> "MotorBusState":
        """Before any exchange: no motor heard from (NaN measurements, reply
        times -inf), nothing counted."""
        nan = np.full(NUM_JOINTS, np.nan)
        measured = JointMeasurements(nan.copy(), nan.copy(), nan.copy(), np.full(NUM_JOINTS, -np.inf))
        return cls(measured, np.zeros(CanCounterVector.size()))


def can_counters(counters: np.ndarray) -> dict[str, int]:
    """The counts of a CanCounterVector by name."""
    return {name: int(counters[part][0]) for name, part in CanCounterVector.slices().items()}


def _is_frame_socket(bus) -> bool:
    """A bus whose frames the core can send and read on its socket itself
    (UnixDatagramBus: a Unix datagram socket and its peers' paths)."""
    return all(hasattr(bus, name) for name in ("fileno", "refresh_peers", "peers", "forget_peer", "folder_version"))


def _descriptors(buses) -> list[int] | None:
    """The buses' file descriptors, or None if one has none."""
    descriptors = []
    for bus in buses:
        try:
            descriptor = bus.fileno()
        except (NotImplementedError, AttributeError, OSError):
            return None
        if not isinstance(descriptor, int) or descriptor < 0:
            return None
        descriptors.append(descriptor)
    return descriptors


class CanMotorTransport:
    """Talks to the motors of `layout` over `buses` (channel -> python-can bus)."""

    def __init__(self, layout: MotorLayout, buses: dict, clock=time.monotonic):
        missing = [channel for channel in layout.channels if channel not in buses]
        if missing:
            raise ValueError(f"no CAN bus given for channels {missing}")
        self.layout = layout
        self.buses = buses
        self.clock = clock
        self._motors = sorted(layout.motors, key=lambda m: m.joint)
        self._send_order = sorted(self._motors, key=lambda m: (m.can_id, m.channel))
        self._packer = _core.CommandFramePacker(
            np.array([m.direction for m in self._motors]),
            np.array([m.offset for m in self._motors]),
            np.array([m.transmission for m in self._motors]),
            [m.ranges.core for m in self._motors],
        )
        self._reported: set = set()  # what the log has said once (not repeated at 1 kHz)
        # 1: sent this round, no reply yet; within an exchange only (all 0 between exchanges)
        self._awaiting = np.zeros(NUM_JOINTS, dtype=np.uint8)
        # before a round: at most two frames per motor of each bus read as late replies
        self._late_frames_read_at_most = {c: 2 * len(layout.on_channel(c)) for c in layout.channels}
        self._late_frames_per_socket = max(self._late_frames_read_at_most.values())  # the core's pass: one for all
        self._channel_index = {channel: index for index, channel in enumerate(layout.channels)}
        # decodes every reply; on frame sockets it runs the whole round
        self._exchange = _core.MotorBusExchange(
            [self._channel_index[m.channel] for m in self._motors],
            [m.can_id for m in self._motors],
            np.array([m.direction for m in self._motors]),
            np.array([m.offset for m in self._motors]),
            np.array([m.transmission for m in self._motors]),
            [m.ranges.core for m in self._motors],
            [m.joint for m in self._send_order],
            len(layout.channels),
            HOST_ID,
        )
        # the buses' descriptors, to sleep on until a reply comes (None: a bus
        # without one, such as python-can's virtual bus, is polled)
        self._descriptors = _descriptors([buses[c] for c in layout.channels])
        # at most this many frames of a bus read in one pass: its motors' replies
        self._frames_per_pass = max(len(layout.on_channel(c)) for c in layout.channels)
        self._sockets = None
        if all(_is_frame_socket(buses[c]) for c in layout.channels):
            self._sockets = self._exchange
            self._socket_buses = [buses[c] for c in layout.channels]
            for index, bus in enumerate(self._socket_buses):  # no peers yet: read before the first round
                self._sockets.set_channel(index, bus.fileno(), [])
            self._send_status = np.zeros(NUM_JOINTS, dtype=np.intc)

    def _report(self, key, message: str, *args) -> None:
        if key not in self._reported:
            self._reported.add(key)
            LOGGER.warning(message, *args)

    def _report_implausible(self, joint: int) -> None:
        self._report(
            ("implausible", joint),
            "implausible reply from %s: its position jumped beyond the motor's speed; not taken",
            JOINT_NAMES[joint],
        )

    @property
    def packer(self):
        """The core's CommandFramePacker of the motors (joint side in, 8
        bytes per joint out), for a caller that packs its commands itself
        (the supervisor's running tick) and sends them with send_frames."""
        return self._packer

    def send(self, bus_state: MotorBusState, commands: JointCommands, special: bytes | None = None) -> None:
        """One frame per motor: `special` to every motor if given, else each
        joint's command (packed for all motors in one call of the core);
        see send_frames."""
        if special is None:
            frames = self._packer.pack(commands.position, commands.velocity, commands.kp, commands.kd, commands.torque)
        else:
            frames = bytes(special) * NUM_JOINTS
        self.send_frames(bus_state, frames)

    def send_frames(self, bus_state: MotorBusState, frames: bytes) -> None:
        """Each motor its 8 bytes of `frames` (joint order), interleaved
        across the buses (abad of every leg, then hips, then knees; on
        frame sockets each bus's in one datagram). The late replies of the
        round before are read into `bus_state` first."""
        if self._sockets is not None:
            self._send_on_sockets(bus_state, frames)
            return
        self._read_late_replies(bus_state)
        for motor in self._send_order:
            j = motor.joint
            try:
                message = can.Message(arbitration_id=motor.can_id, data=frames[8 * j : 8 * j + 8], is_extended_id=False)
                self.buses[motor.channel].send(message)
                bus_state.counters[_SENT] += 1
                self._awaiting[j] = 1
            except (can.CanError, OSError) as error:
                self._send_failed(bus_state.counters, bus_state.measured.missed, j, error)

    def _send_failed(self, counters: np.ndarray, missed: np.ndarray, joint: int, error) -> None:
        counters[_SEND_ERRORS] += 1
        missed[joint] += 1  # no frame out, so no reply this exchange
        self._log_send_failed(joint, error)

    def _log_send_failed(self, joint: int, error) -> None:
        channel = self._motors[joint].channel
        self._report(("send", channel), "CAN send failed on %s: %s", channel, error)

    def _send_on_sockets(self, bus_state: MotorBusState, frames: bytes) -> None:
        """The round's frames through the core, to each bus's peers as of
        now, the late replies read first in the same call: a bus whose
        folder changed since its peers were read (a node came or went; the
        core's check, one fstat a bus), or one of whose peers refused a
        frame, has them read again first."""
        for index in self._sockets.stale_channels():
            bus = self._socket_buses[index]
            bus.refresh_peers()
            self._sockets.set_channel(index, bus.fileno(), list(bus.peers), bus.channel, bus.folder_version)
        status = self._send_status
        late, report = self._sockets.send_after_late_replies(
            frames,
            status,
            self._late_frames_per_socket,
            self.clock(),
            *self._measurement_arrays(bus_state.measured),
        )
        self._count_late(bus_state.counters, late)
        self._awaiting[:] = 1
        bus_state.counters[_SENT] += NUM_JOINTS - report.failed
        if report.dropped:
            bus_state.counters[_DROPPED_FRAMES] += report.dropped
        if report.failed:
            for joint in np.flatnonzero(status):
                self._awaiting[joint] = 0
                self._send_failed(
                    bus_state.counters, bus_state.measured.missed, int(joint), os.strerror(int(status[joint]))
                )
        self._forget_gone_peers(report)

    def _forget_gone_peers(self, report) -> None:
        """The peers a send found gone forgotten: the core gets the bus's
        peers anew next round."""
        if report.gone:
            for index, peer in zip(report.gone_channels, report.gone):
                self._socket_buses[index].forget_peer(peer)

    def _measurement_arrays(self, measured: JointMeasurements) -> tuple:
        """The arrays the core writes a reply into (MotorBusExchange's
        take_reply and receive), in its order."""
        m = measured
        return m.position, m.velocity, m.torque, m.reply_time, m.missed, self._awaiting, m.implausible

    def _receive_on_sockets(self, bus_state: MotorBusState, max_frames: int) -> tuple[int, int]:
        """One pass of the core over the buses (at most `max_frames` frames
        each): (frames read, motors' replies taken)."""
        report = self._sockets.receive(max_frames, self.clock(), *self._measurement_arrays(bus_state.measured))
        self._count_received(bus_state.counters, report)
        return report.frames, report.replies

    def _count_received(self, counters: np.ndarray, report) -> None:
        """A receive report of the core's (one pass, or a whole collect)
        into the counters, each kind of trouble logged once."""
        if report.replies:
            counters[_RECEIVED] += report.replies
        if report.corrupt:
            counters[_CORRUPT_FRAMES] += report.corrupt
        if report.unknown:
            counters[_UNKNOWN_IDS] += report.unknown
        if report.implausible:
            counters[_IMPLAUSIBLE_REPLIES] += report.implausible
        self._log_received(report)

    def _log_received(self, report) -> None:
        """A receive report's kinds of trouble, each logged once."""
        if report.corrupt:
            channel = self.layout.channels[report.corrupt_channel]
            self._report(("corrupt", channel), "corrupt reply on %s: a wrong length, or it does not decode", channel)
        if report.unknown:
            channel = self.layout.channels[report.unknown_channel]
            self._report(
                ("unknown", channel, report.unknown_id),
                "reply from unknown motor id %d on %s",
                report.unknown_id,
                channel,
            )
        if report.implausible:
            self._report_implausible(report.implausible_joint)
        if report.failures:
            channel = self.layout.channels[report.failure_channel]
            reason = os.strerror(report.failure_errno)
            self._report(("recv", channel), "CAN receive failed on %s: %s", channel, reason)

    def _read_late_replies(self, bus_state: MotorBusState) -> None:
        """Reads what the buses hold from earlier rounds (replies past their
        deadline: the freshest measurement there is), at most two frames per
        motor of the bus so that a babbling bus cannot hold the loop (on
        python-can; on frame sockets the core's send does it)."""
        for channel, most in self._late_frames_read_at_most.items():
            bus_state.counters[_LATE_REPLIES] += self._read_queued(bus_state, channel, most)

    def _count_late(self, counters: np.ndarray, report) -> None:
        """A receive report of the core's on what the buses held before a
        send: its replies were late."""
        self._count_received(counters, report)
        if report.replies:
            counters[_LATE_REPLIES] += report.replies

    def _read_queued(self, bus_state: MotorBusState, channel: str, most: int) -> int:
        """At most `most` frames queued on `channel` (python-can), taken;
        how many were motors' replies."""
        replies = 0
        for _ in range(most):
            try:
                message = self.buses[channel].recv(0.0)
            except (can.CanError, OSError) as error:
                self._report(("recv", channel), "CAN receive failed on %s: %s", channel, error)
                break
            if message is None:
                break
            replies += self._handle(bus_state, channel, message)
        return replies

    def collect(self, bus_state: MotorBusState, deadline: float) -> JointMeasurements:
        """Reads replies into `bus_state` until every motor sent this tick has
        answered or the clock passes `deadline`; returns its measurements. A
        reply already queued by the deadline came in time, however long
        reading the queue takes: past the deadline the queues are read on
        while they hold frames, for at most one pass per motor (so that a
        babbling bus cannot hold the loop). On frame sockets read by the
        monotonic clock, the core's collect does all of it in one call."""
        if self._sockets is not None and self.clock is time.monotonic:
            measured = bus_state.measured
            passes_past_deadline = len(self.layout.motors)
            report = self._sockets.collect(
                deadline, self._frames_per_pass, passes_past_deadline, *self._measurement_arrays(measured)
            )
            self._count_received(bus_state.counters, report)
            return self._count_missed(bus_state)
        late_passes = 0
        while self._awaiting.any():
            got_any = self._receive_pass(bus_state)
            now = self.clock()
            if now >= deadline:
                late_passes += 1
                if not got_any or late_passes > len(self.layout.motors):
                    break
            elif not got_any:
                if self._descriptors is None:
                    time.sleep(20e-6)
                else:  # asleep until a bus has a frame, or the deadline (a millisecond at most)
                    select.select(self._descriptors, [], [], min(deadline - now, 1e-3))
        return self._count_missed(bus_state)

    def round_reading(self) -> dict | None:
        """How the core's one-call round of the pipelined exchange
        (_core.PipelinedRound) reads these buses: its `reading` but the
        reply budget; None where it cannot run: a bus that is not a frame
        socket, or a clock other than time.monotonic (the core's)."""
        if self._sockets is None or self.clock is not time.monotonic:
            return None
        return {
            "frames_per_pass": self._frames_per_pass,
            "max_late_passes": len(self.layout.motors),
            "late_frames": self._late_frames_per_socket,
        }

    def run_pipelined_round(self, pipelined_round, *vectors) -> "_core.PipelinedRoundReport":
        """One round of the pipelined exchange in one call of the core (a
        _core.PipelinedRound made with round_reading): take_last_round, the
        supervisor's running check and limit, and send_frames, on the
        vectors of its `run` (the torques and the IMU sample; the encoders,
        measured torques, motor replies and reply ages updated in place, the
        replies' counters counted as these steps count them). Its report
        says whether the round went out, or why not; its trouble is logged
        here, as theirs is."""
        report = pipelined_round.run(self._sockets, *vectors)
        if report.trouble:
            self._log_received(report.last_round)
            self._log_received(report.late)
            for joint, error in zip(report.failed_joints, report.failure_errno):
                self._log_send_failed(joint, os.strerror(error))
            self._forget_gone_peers(report.send)
        return report

    def take_last_round(self, bus_state: MotorBusState) -> JointMeasurements:
        """The pipelined exchange's half at the start of a tick (MIT's SPIne
        exchange: send this tick's frames, use the replies of the last
        round): collects the replies to the last round's frames (the motors
        of `bus_state.awaiting`) until its reply deadline, as `collect`
        does; past the deadline, as it is once a period has passed, that
        is one read of what the buses hold. Returns the measurements. A
        reply that comes later still is read before the next frames go
        out, as a late one."""
        self._awaiting[:] = bus_state.awaiting
        bus_state.awaiting[:] = 0.0
        return self.collect(bus_state, float(bus_state.reply_deadline[0]))

    def hand_over_round(self, bus_state: MotorBusState, deadline: float) -> None:
        """After the pipelined exchange's send: the motors sent a frame this
        round are awaited in `bus_state`, their replies in time until
        `deadline` (on the transport's clock) and taken next tick; the
        transport awaits none."""
        bus_state.awaiting[:] = self._awaiting
        bus_state.reply_deadline[0] = deadline
        self._awaiting[:] = 0

    def _count_missed(self, bus_state: MotorBusState) -> JointMeasurements:
        """The motors still awaited missed this exchange's reply; the exchange ends."""
        awaiting = self._awaiting
        if awaiting.any():
            bus_state.counters[_MISSED_REPLIES] += int(awaiting.sum())
            bus_state.measured.missed += awaiting
            awaiting[:] = 0
        return bus_state.measured

    def _receive_pass(self, bus_state: MotorBusState) -> bool:
        """At most one frame from each bus (on frame sockets, as many as the
        bus has motors); whether any came."""
        if self._sockets is not None:
            return self._receive_on_sockets(bus_state, self._frames_per_pass)[0] > 0
        got_any = False
        for channel in self.layout.channels:
            try:
                message = self.buses[channel].recv(0.0)
            except (can.CanError, OSError) as error:
                self._report(("recv", channel), "CAN receive failed on %s: %s", channel, error)
                continue
            if message is not None:
                got_any = True
                self._handle(bus_state, channel, message)
        return got_any

    def _handle(self, bus_state: MotorBusState, channel: str, message: can.Message) -> bool:
        """Takes one frame from `channel` into `bus_state`; True if it was a motor's reply."""
        if message.is_error_frame or message.arbitration_id != HOST_ID:
            return False
        data = bytes(message.data)
        m, counters = bus_state.measured, bus_state.counters
        outcome = self._exchange.take_reply(
            self._channel_index[channel], data, self.clock(), *self._measurement_arrays(m)
        )
        if outcome == _CORRUPT:
            counters[_CORRUPT_FRAMES] += 1
            self._report(("corrupt", channel), "corrupt reply on %s: %s", channel, data.hex() or "(empty)")
            return False
        if outcome == _UNKNOWN_MOTOR:
            counters[_UNKNOWN_IDS] += 1
            self._report(("unknown", channel, data[0]), "reply from unknown motor id %d on %s", data[0], channel)
            return False
        if outcome == _IMPLAUSIBLE:
            counters[_IMPLAUSIBLE_REPLIES] += 1
            self._report_implausible(int(np.flatnonzero(m.implausible)[0]))
            return False
        counters[_RECEIVED] += 1
        return True
