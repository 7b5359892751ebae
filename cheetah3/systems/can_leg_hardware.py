"""CanLegHardware: the leg motors over CAN, behind the safety supervisor, as
a Drake system with the same ports as the simulated encoders.

Every period it turns the controller's joint torques into joint commands
through the operator's modes (cheetah3.hardware.operator_modes: passive,
stand up, locomotion, lie down, damped stop; with no modes, locomotion
throughout), passes them through the SafetySupervisor (nothing reaches the
motors otherwise), sends one frame to each motor, collects the replies until
the reply deadline, and stores the measurements. It also times each exchange (into `log`, arrays allocated
once) for the run's statistics.

Input ports:
  joint_torques (12): from the controller (N m, canonical order).
  imu (10): the IMU sample; its orientation feeds the tilt check.
  estop (1): > 0.5 stops the motors (optional: unconnected means released).
  mode_request (1): index in operator_modes.MODES of the mode the operator
    asks for; a change is a request (optional: unconnected asks nothing).
Output ports:
  joint_encoders (24): measured joint positions, then velocities (the
    layout of cheetah3.systems.simulated_sensors.JointEncoders); NaN for a
    motor that has never answered.
  measured_torques (12): the motors' torque estimates (N m).
  reply_age (12): seconds since each motor's last reply.
  supervisor_state (1): index of the SupervisorState.
  operator_mode (1): index of the operator mode in operator_modes.MODES.
"""

import math
import time

import numpy as np
from pydrake.systems.framework import BasicVector, LeafSystem

from cheetah3.hardware.can_transport import CanMotorTransport
from cheetah3.hardware.operator_modes import MODES, OperatorMode, OperatorModes
from cheetah3.hardware.safety_supervisor import JointCommands, SafetySupervisor, SupervisorState
from cheetah3.robot.robot_state import roll_pitch_from_quaternion
from cheetah3.systems.simulated_sensors import IMU_QUATERNION, IMU_SIZE

STATES = list(SupervisorState)


class ExchangeLog:
    """What each exchange took, in arrays allocated once (a 1 kHz loop must
    not grow a list the garbage collector then scans): its start (s, the
    host's clock), its duration, and the emulator's time inside it. Holds the
    last `capacity` exchanges."""

    def __init__(self, capacity: int):
        self.capacity = int(capacity)
        # written through at once (np.full), so that memory does not grow as they fill
        self.starts = np.full(self.capacity, 0.0)
        self.durations = np.full(self.capacity, 0.0)
        self.device = np.full(self.capacity, 0.0)
        self.count = 0

    def record(self, start: float, duration: float, device: float) -> None:
        i = self.count % self.capacity
        self.starts[i], self.durations[i], self.device[i] = start, duration, device
        self.count += 1

    def last_device_time(self) -> float:
        return float(self.device[(self.count - 1) % self.capacity]) if self.count else 0.0


class CanLegHardware(LeafSystem):
    def __init__(
        self,
        transport: CanMotorTransport,
        supervisor: SafetySupervisor,
        period: float,
        reply_budget: float = 0.0006,
        device_step=None,
        log_capacity: int = 600_000,
        modes: OperatorModes | None = None,
    ):
        """device_step(now) is called between sending and collecting: the
        emulated motors answer there (lock-step hardware-in-the-loop); None
        on a real robot, whose motors answer by themselves. The exchanges are
        timed into an ExchangeLog of `log_capacity` (10 minutes at 1 kHz)."""
        super().__init__()
        self.transport = transport
        self.supervisor = supervisor
        self._period = period
        self._reply_budget = reply_budget
        self._device_step = device_step
        self.modes = modes
        self._last_request = -1
        self.log = ExchangeLog(log_capacity)
        self._torques = self.DeclareVectorInputPort("joint_torques", 12)
        self._imu = self.DeclareVectorInputPort("imu", IMU_SIZE)
        self._estop = self.DeclareVectorInputPort("estop", 1)
        self._mode_request = self.DeclareVectorInputPort("mode_request", 1)
        # q (12), qd (12), torque (12), reply age (12), supervisor state (1),
        # operator mode (1). Unknown (NaN) until the motors answer, so no
        # consumer mistakes the start-up for a robot with straight legs.
        initial = np.full(50, np.nan)
        initial[48] = STATES.index(SupervisorState.DISABLED)
        initial[49] = MODES.index(OperatorMode.LOCOMOTION if modes is None else modes.mode)
        self._state = self.DeclareDiscreteState(BasicVector(initial))
        self.DeclarePeriodicDiscreteUpdateEvent(period, 0.0, self._exchange)
        self.DeclareInitializationDiscreteUpdateEvent(self._exchange)
        ticket = {self.discrete_state_ticket(self._state)}
        self.DeclareVectorOutputPort("joint_encoders", 24, self._calc(0, 24), ticket)
        self.DeclareVectorOutputPort("measured_torques", 12, self._calc(24, 36), ticket)
        self.DeclareVectorOutputPort("reply_age", 12, self._calc(36, 48), ticket)
        self.DeclareVectorOutputPort("supervisor_state", 1, self._calc(48, 49), ticket)
        self.DeclareVectorOutputPort("operator_mode", 1, self._calc(49, 50), ticket)

    def _calc(self, start: int, stop: int):
        def calc(context, output):
            output.SetFromVector(context.get_discrete_state(self._state).get_value()[start:stop])

        return calc

    def _desired(self, context, now: float, torques: np.ndarray, measured) -> JointCommands:
        """The joint commands of the operator's mode (torque only without modes)."""
        modes = self.modes
        if modes is None:
            return JointCommands.torque_only(torques, measured.known_positions())
        if self._mode_request.HasValue(context):
            request = int(round(float(self._mode_request.Eval(context)[0])))
            if request != self._last_request and 0 <= request < len(MODES):
                self._last_request = request
                modes.request(MODES[request], now)
        if modes.mode == OperatorMode.DAMPED_STOP:
            self.supervisor.stop("operator: damped stop", now)
        return modes.commands(now, torques, measured)

    def _exchange(self, context, discrete_state):
        start = time.perf_counter()
        now = self.transport.clock()
        measured = self.transport.measurements
        torques = self._torques.Eval(context)
        imu = self._imu.Eval(context)
        estop = bool(self._estop.HasValue(context) and self._estop.Eval(context)[0] > 0.5)
        quaternion = imu[IMU_QUATERNION].tolist()  # scalars: numpy costs tens of us a tick here
        roll_pitch = (0.0, 0.0)
        if all(map(math.isfinite, quaternion)) and sum(c * c for c in quaternion) > 0.25:
            roll_pitch = roll_pitch_from_quaternion(quaternion)
        desired = self._desired(context, now, torques, measured)
        output = self.supervisor.step(now, desired, measured, roll_pitch, estop)
        self.transport.send(output.commands, output.special)
        device_start = time.perf_counter()
        if self._device_step is not None:
            self._device_step(now)
        device = time.perf_counter() - device_start
        measured = self.transport.collect(self.transport.clock() + self._reply_budget)
        value = discrete_state.get_mutable_value(self._state)
        value[0:12], value[12:24], value[24:36] = measured.position, measured.velocity, measured.torque
        value[36:48] = np.minimum(self.transport.clock() - measured.reply_time, 1e3)  # reply ages
        value[48] = STATES.index(output.state)
        value[49] = MODES.index(OperatorMode.LOCOMOTION if self.modes is None else self.modes.mode)
        self.log.record(start, time.perf_counter() - start, device)
