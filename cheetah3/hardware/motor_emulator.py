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

MotorBoardEmulator puts a set of them on a python-can bus.
"""

import dataclasses

import can

from cheetah3.hardware.motor_layout import HOST_ID
from cheetah3.hardware.motor_protocol import (
    ENTER_MOTOR_MODE,
    EXIT_MOTOR_MODE,
    ZERO_POSITION,
    MotorCommand,
    MotorRanges,
    ProtocolError,
    pack_reply,
    unpack_command,
)

WATCHDOG_TIMEOUT = 0.025  # s, 1000 cycles of the firmware's 25 us loop


@dataclasses.dataclass
class EmulatedMotor:
    """One motor controller; `position`, `velocity` are its output shaft's
    state (set by whatever simulates the mechanics), `torque` what it applies."""

    can_id: int
    ranges: MotorRanges
    watchdog_timeout: float = WATCHDOG_TIMEOUT
    position: float = 0.0
    velocity: float = 0.0
    motor_mode: bool = False
    command: MotorCommand = dataclasses.field(default_factory=MotorCommand)
    last_command_time: float = float("-inf")
    zero_offset: float = 0.0
    frames: int = 0  # frames received

    def receive(self, data: bytes, now: float) -> bytes:
        """Handles one frame at time `now` and returns the reply (the state
        before the frame)."""
        reply = pack_reply(self.can_id, self.position - self.zero_offset, self.velocity, self.torque(now), self.ranges)
        self.frames += 1
        data = bytes(data)
        if data == ENTER_MOTOR_MODE:
            self.motor_mode = True
        elif data == EXIT_MOTOR_MODE:
            self.motor_mode = False
            self.command = MotorCommand()
        elif data == ZERO_POSITION:
            if not self.motor_mode:
                self.zero_offset = self.position
        else:
            try:
                self.command = unpack_command(data, self.ranges)
                self.last_command_time = now
            except ProtocolError:
                pass  # the firmware ignores frames it cannot parse
        return reply

    def torque(self, now: float) -> float:
        """The torque the motor applies now (N m)."""
        if not self.motor_mode or now - self.last_command_time > self.watchdog_timeout:
            return 0.0
        c = self.command
        position = self.position - self.zero_offset
        tau = c.kp * (c.position - position) + c.kd * (c.velocity - self.velocity) + c.torque
        low, high = self.ranges.torque
        return min(max(tau, low), high)


class MotorBoardEmulator:
    """The motors of one bus: reads command frames addressed to them and
    sends one reply each to the host id."""

    def __init__(self, bus: can.BusABC, motors: list[EmulatedMotor]):
        self.bus = bus
        self.motors = {motor.can_id: motor for motor in motors}

    def service(self, now: float, timeout: float = 0.0) -> int:
        """Answers every frame waiting on the bus; returns how many."""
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
