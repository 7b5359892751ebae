"""Emulated motor controllers that behave like the MIT / Ben Katz firmware,
for hardware-in-the-loop tests of the host side.

Each EmulatedMotor:
* answers every frame it receives with exactly one reply carrying the state
  *before* the frame is acted on (the firmware replies first);
* starts in MENU mode: commands are stored but produce no torque, and are
  applied the moment 0xFC enters MOTOR mode (the firmware's stale-command
  behaviour); 0xFD exits to MENU; 0xFE zeroes the position, in MENU only;
* in MOTOR mode applies tau = kp (p_des - p) + kd (v_des - v) + tau_ff with
  the protocol's quantisation (commands are decoded from their bytes),
  clamped to its torque range;
* goes limp (zero command) if no normal command arrives for the watchdog
  time (25 ms by default), staying in MOTOR mode.

The firmware is the compiled core's (cheetah3._core.firmware_receive and
firmware_torque); a motor's fields are one row of numbers (`state`, laid
out as _core.MOTOR_STATE_FIELDS), which a board shares with its motors.

MotorBoardEmulator puts a set of them on a python-can bus. On a frame
socket (UnixDatagramBus) the core answers every queued frame in one call
(_core.MotorBoardService: no Python per frame); on any other interface
through python-can's Messages.
"""

import can
import numpy as np

from cheetah3 import _core
from cheetah3.hardware.motor_layout import HOST_ID
from cheetah3.hardware.motor_protocol import MotorCommand, MotorRanges

WATCHDOG_TIMEOUT = 0.025  # s, 1000 cycles of the firmware's 25 us loop
_ENTRY = {name: index for index, name in enumerate(_core.MOTOR_STATE_FIELDS)}
_COMMAND = slice(_ENTRY["command_position"], _ENTRY["command_torque"] + 1)


def _field(name: str, kind=float, doc: str = "") -> property:
    """The motor's field `name`, read from and written to its state row."""
    index = _ENTRY[name]

    def read(motor: "EmulatedMotor"):
        return kind(motor.state[index])

    def write(motor: "EmulatedMotor", value) -> None:
        motor.state[index] = value

    return property(read, write, doc=doc)


class EmulatedMotor:
    """One motor controller; `position`, `velocity` are its output shaft's
    state (set by whatever simulates the mechanics), `torque` what it
    applies. Its fields live in `state` (a row of a board's states, or its
    own)."""

    position = _field("position", doc="rad, the output shaft")
    velocity = _field("velocity", doc="rad/s")
    motor_mode = _field("motor_mode", bool)
    last_command_time = _field("last_command_time", doc="s, of the last normal command")
    zero_offset = _field("zero_offset", doc="rad")
    frames = _field("frames", int, doc="frames received")
    watchdog_timeout = _field("watchdog_timeout", doc="s")

    def __init__(self, can_id: int, ranges: MotorRanges, watchdog_timeout: float = WATCHDOG_TIMEOUT):
        self.can_id = can_id
        self.ranges = ranges
        self.state = np.zeros(len(_ENTRY))
        self.watchdog_timeout = watchdog_timeout
        self.last_command_time = float("-inf")

    @property
    def command(self) -> MotorCommand:
        """The stored command."""
        return MotorCommand(*self.state[_COMMAND].tolist())

    @command.setter
    def command(self, command: MotorCommand) -> None:
        self.state[_COMMAND] = (command.position, command.velocity, command.kp, command.kd, command.torque)

    def receive(self, data: bytes, now: float) -> bytes:
        """Handles one frame at time `now` and returns the reply (the state
        before the frame)."""
        return _core.firmware_receive(self.state, self.can_id, self.ranges.core, bytes(data), now)

    def torque(self, now: float) -> float:
        """The torque the motor applies now (N m)."""
        return _core.firmware_torque(self.state, self.ranges.core, now)


def _is_frame_socket(bus) -> bool:
    """A bus whose socket the core can read and answer on itself (UnixDatagramBus)."""
    return all(hasattr(bus, name) for name in ("fileno", "refresh_peers_when_due", "peers", "forget_peer"))


class MotorBoardEmulator:
    """The motors of one bus: reads command frames addressed to them and
    sends one reply each to the host id. Its motors' states become rows of
    one array (`states`), which the core answers frames on."""

    def __init__(self, bus: can.BusABC, motors: list[EmulatedMotor]):
        self.bus = bus
        self.motors = {motor.can_id: motor for motor in motors}
        self.states = np.array([motor.state for motor in motors]).reshape(len(motors), len(_ENTRY))
        for row, motor in zip(self.states, motors):
            motor.state = row
        self._service = None
        if _is_frame_socket(bus):
            self._service = _core.MotorBoardService(
                [motor.can_id for motor in motors], [motor.ranges.core for motor in motors], HOST_ID
            )

    def service(self, now: float, timeout: float = 0.0) -> int:
        """Answers every frame waiting on the bus; returns how many."""
        if self._service is not None and timeout == 0.0:
            self.bus.refresh_peers_when_due()
            report = self._service.service(self.bus.fileno(), self.bus.peers, self.states, now)
            self.bus.dropped_frames += report.dropped
            for peer in report.gone:
                self.bus.forget_peer(peer)
            return report.answered
        answered = 0
        while True:
            message = self.bus.recv(timeout if answered == 0 else 0.0)
            if message is None:
                return answered
            motor = self.motors.get(message.arbitration_id)
            if motor is None or message.is_error_frame:
                continue
            reply = motor.receive(message.data, now)
            self.bus.send(can.Message(arbitration_id=HOST_ID, data=reply, is_extended_id=False))
            answered += 1
