"""CanLegHardware: the leg motors over CAN, behind the safety supervisor, as
a Drake system with the same ports as the simulated encoders.

Every period it turns the controller's joint torques into joint commands
through the operator's modes (cheetah3.hardware.operator_modes: passive,
stand up, locomotion, lie down, damped stop; with no modes, locomotion
throughout), passes them through the SafetySupervisor (nothing reaches the
motors otherwise), sends one frame to each motor, collects the replies until
the reply deadline, and stores the measurements. Everything a decision is
made on lives in the context: the measurements the supervisor decides on
(discrete state: the joint encoders, the measured torques and a
MotorReplyVector of reply times, missed and implausible counts, which also
holds the buses' frame counters), the supervisor's status, the modes'
state and the last request (abstract state). The supervisor decides on the
measurements the tick starts with (the update's state starts as the
context's, and is read before the exchange writes it); the transport is
handed the new state's measurements and counters to update in place; the
buses are the world outside the context.

The exchange runs in lock step by default: the frames out, then the
replies of this round collected until the reply deadline, within the tick.
Pipelined (`pipelined=True`, as MIT's SPIne exchange does), the tick takes
the replies of the last round, queued during the period, as it starts
(the supervisor then decides on them), and sends this round's without
waiting: no reply wait in the period once the replies come within it,
and the measurements one period older. A reply counts as missed by the
same deadline as in lock step (reply_budget after its frame went out: a
tick that starts before it, as ticks owed after a stall do, waits until
then), and the supervisor's fault (a damped stop) after
max_missed_replies in a row is the same; which motors are awaited
between ticks, and until when, is in the context (MotorReplyVector's
awaiting and reply_deadline).

On frame sockets (unix_datagram buses) a pipelined tick of a running
robot in locomotion, with nothing to act on (no e-stop, mode request or
controller fault), is one call of the core (_core.PipelinedRound): the
last round's replies, the supervisor's checks and limit on the torques,
the pack, the late replies and the send, the counters and the reply ages.
A round it does not send (an implausible reply, a check that faults, a
bus whose peers must be read again) goes on step by step, its replies
already taken; the two ways give the same context, bit for bit.

The wall clock enters the context in three places only: the reply times
(and reply_age), the motor_exchange timing, and the supervisor's and the
modes' `now` (when a damped stop or a stand-up began). A reply counts as
missed by the wall-clock reply deadline; in lock-step emulation every reply
is queued before the deadline, so none is.

Input ports:
  joint_torques (12): from the controller (N m, canonical order).
  imu (ImuSampleVector): its orientation feeds the tilt check.
  estop (abstract bool, optional): True stops the motors; unconnected:
    released.
  mode_request (abstract OperatorMode, optional): the mode the operator
    asks for; a change is a request. Unconnected: no request.
  controller_fault (abstract str, optional): a fault of the controller
    ("" for none: an MPC planner that stopped answering, AsynchronousMpc's
    planner_fault); one that is not empty trips the supervisor (a damped
    stop, the fault in its one log line). Unconnected: none.
  imu_lost_since (1, optional): when the IMU's reads began to fail (s of
    the run; NaN while they have not: ImuInput's lost_since); a time trips
    the supervisor ("IMU: no sample since t s"). Unconnected: never.
Output ports:
  joint_encoders (JointEncoderVector): measured joint positions, then
    velocities; NaN for a motor that has never answered.
  measured_torques (12): the motors' torque estimates (N m).
  reply_age (12): seconds since each motor's last reply.
  supervisor_status (abstract SupervisorStatus): its state and fault.
  operator_mode (abstract OperatorMode): a state output (held on its own too).
  motor_exchange (MotorExchangeVector): the last exchange's timing (wall
    clock), for a logger.
"""

import dataclasses
import math
import time

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import BasicVector, LeafSystem

from cheetah3 import _core
from cheetah3.hardware.can_transport import CanMotorTransport, MotorBusState, can_counters
from cheetah3.hardware.operator_modes import ModeState, OperatorModes
from cheetah3.hardware.safety_supervisor import (
    JointCommands,
    JointMeasurements,
    SafetySupervisor,
    SupervisorState,
    SupervisorStatus,
)
from cheetah3.operator_mode import OperatorMode
from cheetah3.robot.robot_description import NUM_JOINTS
from cheetah3.signals import (
    CanCounterVector,
    ImuSampleVector,
    JointEncoderVector,
    MotorExchangeVector,
    MotorReplyVector,
)
from cheetah3.witness_functions import WithoutWitnessFunctions

_IMU_QUATERNION = ImuSampleVector.slice("quaternion")
_ROUND_SENT = 0  # a _core.PipelinedRoundReport's outcome: the round went out
_ROUND_REPLY_FIELDS = ("reply_time", "reply_deadline", "missed", "implausible", "awaiting")
_REPLY_TIME, _MISSED, _IMPLAUSIBLE, _AWAITING, _REPLY_DEADLINE, _COUNTERS = (
    MotorReplyVector.slice(name)
    for name in ("reply_time", "missed", "implausible", "awaiting", "reply_deadline", "counters")
)
# where each of an exchange's times lies in a MotorExchangeVector
_START, _DURATION, _DEVICE_TIME, _REPLY_WAIT = (
    MotorExchangeVector.slice(name).start for name in ("start", "duration", "device_time", "reply_wait")
)


@dataclasses.dataclass(frozen=True)
class LegHardwareState:
    """What CanLegHardware keeps between ticks besides the measurements: the
    supervisor's status, the operator modes' state, and the last mode
    request taken (None before the first). Immutable."""

    supervisor: SupervisorStatus
    modes: ModeState
    last_request: OperatorMode | None = None

    def __deepcopy__(self, memo) -> "LegHardwareState":
        return self  # immutable: a Drake context's copy can share it


def _joint_measurements(encoders: np.ndarray, torques: np.ndarray, replies: np.ndarray) -> JointMeasurements:
    """The measurements of the discrete state's groups (views of the encoders'
    positions and velocities, the torques and the reply times; the missed and
    implausible counts as integers, copied: the core counts in int64)."""
    return JointMeasurements(
        encoders[:NUM_JOINTS],
        encoders[NUM_JOINTS:],
        torques,
        replies[_REPLY_TIME],
        replies[_MISSED].astype(np.int64),
        replies[_IMPLAUSIBLE].astype(np.int64),
    )


class CanLegHardware(WithoutWitnessFunctions, LeafSystem):
    def __init__(
        self,
        transport: CanMotorTransport,
        supervisor: SafetySupervisor,
        period: float,
        reply_budget: float = 0.0006,
        device_step=None,
        modes: OperatorModes | None = None,
        initial_mode: OperatorMode = OperatorMode.LOCOMOTION,
        pipelined: bool = False,
    ):
        """device_step(now) is called between sending and collecting: the
        emulated motors answer there (lock-step hardware-in-the-loop); None
        on a real robot, whose motors answer by themselves. Without `modes`
        the torques pass straight to the supervisor (locomotion
        throughout); with them the modes start in `initial_mode`. The
        supervisor starts with its enable sequence asked for. `pipelined`:
        the exchange of MIT's SPIne (see the module docstring) instead of
        lock step."""
        super().__init__()
        self.transport = transport
        self.supervisor = supervisor
        self._period = period
        self._reply_budget = reply_budget
        self._device_step = device_step
        self._modes = modes
        self._pipelined = pipelined
        # the pipelined exchange's running tick in one call of the core, on
        # frame sockets (None elsewhere: the tick's steps one by one)
        reading = transport.round_reading() if pipelined else None
        self._pipelined_round = None if reading is None else self._one_call_round(reading)
        self._torques = self.DeclareVectorInputPort("joint_torques", NUM_JOINTS)
        self._imu = self.DeclareVectorInputPort("imu", ImuSampleVector.size())
        self._estop = self.DeclareAbstractInputPort("estop", AbstractValue.Make(False))
        self._mode_request = self.DeclareAbstractInputPort("mode_request", AbstractValue.Make(initial_mode))
        self._controller_fault = self.DeclareAbstractInputPort("controller_fault", AbstractValue.Make(""))
        self._imu_lost_since = self.DeclareVectorInputPort("imu_lost_since", 1)
        # unknown (NaN) until the motors answer, so that no consumer takes
        # the start-up for a robot with straight legs
        unknown = np.full(NUM_JOINTS, np.nan)
        self._encoders = self.DeclareDiscreteState(BasicVector(np.full(JointEncoderVector.size(), np.nan)))
        self._measured_torques = self.DeclareDiscreteState(BasicVector(unknown))
        self._reply_age = self.DeclareDiscreteState(BasicVector(unknown))
        self._exchange = self.DeclareDiscreteState(MotorExchangeVector.size())
        self._replies = self.DeclareDiscreteState(BasicVector(MotorReplyVector.of(reply_time=-np.inf).value()))
        mode = initial_mode if modes is not None else OperatorMode.LOCOMOTION
        self._status = self.DeclareAbstractState(
            AbstractValue.Make(LegHardwareState(supervisor.request_enable(SupervisorStatus()), ModeState(mode)))
        )
        self.DeclarePeriodicUnrestrictedUpdateEvent(period, 0.0, self._exchange_frames)
        self.DeclareInitializationUnrestrictedUpdateEvent(self._exchange_frames)
        self.DeclareStateOutputPort("joint_encoders", self._encoders)
        self.DeclareStateOutputPort("measured_torques", self._measured_torques)
        self.DeclareStateOutputPort("reply_age", self._reply_age)
        ticket = {self.abstract_state_ticket(self._status)}
        self.DeclareAbstractOutputPort(
            "supervisor_status",
            lambda: AbstractValue.Make(SupervisorStatus()),
            lambda context, output: output.set_value(self._held(context).supervisor),
            ticket,
        )
        # the mode, read by the MPC every tick, also held on its own (written
        # when it changes): a state output port runs no Python when read
        self._mode = self.DeclareAbstractState(AbstractValue.Make(mode))
        self.DeclareStateOutputPort("operator_mode", self._mode)
        self.DeclareStateOutputPort("motor_exchange", self._exchange)

    def _one_call_round(self, reading: dict):
        """The core's PipelinedRound of this system's supervisor, transport
        and state: where the vectors' fields lie, from their layouts."""
        limits = self.supervisor.limits
        counters = MotorReplyVector.slice("counters").start
        offsets = {
            "imu_quaternion": _IMU_QUATERNION.start,
            "encoder_positions": JointEncoderVector.slice("positions").start,
            "encoder_velocities": JointEncoderVector.slice("velocities").start,
            "replies_size": MotorReplyVector.size(),
            **{name: MotorReplyVector.slice(name).start for name in _ROUND_REPLY_FIELDS},
            **{name: counters + part.start for name, part in CanCounterVector.slices().items()},
        }
        return _core.PipelinedRound(
            self.supervisor.limiter,
            limits.max_missed_replies,
            limits.max_tilt,
            self.transport.packer,
            {**reading, "reply_budget": self._reply_budget},
            offsets,
        )

    @property
    def damping_duration(self) -> float:
        """How long the supervisor damps the joints before it stops (s)."""
        return self.supervisor.limits.damping_duration

    def _held(self, context) -> LegHardwareState:
        return context.get_abstract_state(self._status).get_value()

    def supervisor_status(self, root_context) -> SupervisorStatus:
        """The supervisor's status in the root context."""
        return self._held(self.GetMyContextFromRoot(root_context)).supervisor

    def mode_state(self, root_context) -> ModeState:
        """The operator modes' state in the root context."""
        return self._held(self.GetMyContextFromRoot(root_context)).modes

    def measurements(self, root_context) -> JointMeasurements:
        """The joint measurements in the root context (copies): what the
        supervisor decides on at the next tick."""
        m = self._measurements(self.GetMyContextFromRoot(root_context))
        copied = (m.position, m.velocity, m.torque, m.reply_time)
        return JointMeasurements(*(values.copy() for values in copied), m.missed, m.implausible)

    def can_counters(self, root_context) -> dict[str, int]:
        """The buses' frame counts in the root context, by name (CanCounterVector's fields)."""
        replies = self.GetMyContextFromRoot(root_context).get_discrete_state(self._replies).get_value()
        return can_counters(replies[_COUNTERS])

    def exchange_waits(self, root_context) -> np.ndarray:
        """Of the last exchange in the root context, the emulated motors'
        time (s; 0 on a robot) and the time then spent waiting for and
        reading the replies (s): a view of the two in the context's state
        (Drake updates a context's state in place, so the view holds each
        tick's once it is made; the run loop reads it every tick, which a
        port's evaluation or the state's accessors would cost more)."""
        exchange = self.GetMyContextFromRoot(root_context).get_discrete_state(self._exchange).get_value()
        return exchange[_DEVICE_TIME : _REPLY_WAIT + 1]

    def wall_clock_entries(self) -> dict[int, slice]:
        """The discrete state entries that are wall-clock measurements (group
        index -> entries): the reply ages, the exchange's timing, the reply
        times and the pipelined exchange's reply deadline (next to them).
        Only whether a reply time is finite (a motor heard from), and
        whether the clock has passed the deadline, are read back into the
        run; a comparison of two runs leaves the values out."""
        times = MotorReplyVector.slice("reply_time")
        return {
            int(self._reply_age): slice(None),
            int(self._exchange): slice(None),
            int(self._replies): slice(times.start, MotorReplyVector.slice("reply_deadline").stop),
        }

    def _measurements(self, context) -> JointMeasurements:
        """The measurements in `context` (views; the counts as integers, copied)."""
        discrete = context.get_discrete_state()
        groups = (self._encoders, self._measured_torques, self._replies)
        return _joint_measurements(*(discrete.get_value(group) for group in groups))

    def stop(self, root_context, reason: str, fault: bool = False) -> None:
        """Begins the supervisor's damped stop now, between ticks (an end of
        the run from outside it: the scenario's end, Ctrl-C): a fault
        (`fault`, logged as an error) or an orderly stop."""
        context = self.GetMyMutableContextFromRoot(root_context)
        held = self._held(context)
        now = self.transport.clock()
        status = held.supervisor
        status = self.supervisor.trip(status, reason, now) if fault else self.supervisor.stop(status, reason, now)
        context.SetAbstractState(self._status, LegHardwareState(status, held.modes, held.last_request))

    def _desired(self, context, held, now: float, torques: np.ndarray, measured):
        """The joint commands of the operator's mode (torque only without
        modes), and the held state after the request and the mode's tick."""
        if self._modes is None:
            return JointCommands.torque_only(torques, measured.known_positions()), held
        modes, status, last_request = held.modes, held.supervisor, held.last_request
        if self._mode_request.HasValue(context):
            request = self._mode_request.Eval(context)
            if request != last_request:
                last_request = request
                modes = self._modes.request(modes, request, now)
        if modes.mode == OperatorMode.DAMPED_STOP:
            status = self.supervisor.stop(status, "operator: damped stop", now)
        desired, modes = self._modes.commands(modes, now, torques, measured)
        if modes is held.modes and status is held.supervisor and last_request is held.last_request:
            return desired, held  # nothing changed (every tick of a steady mode): no new state
        return desired, LegHardwareState(status, modes, last_request)

    def _runs_in_one_call(self, context, held: LegHardwareState) -> bool:
        """Whether this tick is a running one in locomotion with nothing to
        act on (no e-stop, no mode request, no controller fault), so that
        the core's pipelined round can make it."""
        if held.supervisor.state is not SupervisorState.RUNNING:
            return False
        if self._modes is not None:
            if held.modes.mode != OperatorMode.LOCOMOTION:
                return False
            if self._mode_request.HasValue(context) and self._mode_request.Eval(context) != held.last_request:
                return False
        if self._estop.HasValue(context) and self._estop.Eval(context):
            return False
        return not self._faults(context)

    def _faults(self, context) -> list[str]:
        """The faults of the controller and the IMU at this tick, each one
        line (none: empty)."""
        faults = []
        if self._controller_fault.HasValue(context):
            fault = self._controller_fault.Eval(context)
            if fault:
                faults.append(fault)
        if self._imu_lost_since.HasValue(context):
            lost_since = float(self._imu_lost_since.Eval(context)[0])
            if not math.isnan(lost_since):
                faults.append(f"IMU: no sample since {lost_since:.3f} s")
        return faults

    def _exchange_frames(self, context, state):
        start = time.perf_counter()
        now = self.transport.clock()
        discrete = state.get_mutable_discrete_state()
        replies = discrete.get_mutable_value(self._replies)
        before = self._held(context)
        if self._pipelined_round is not None and self._runs_in_one_call(context, before):
            # the whole round in one call of the core; a round it did not
            # send (a reply or check to trip on, peers to read again) goes on
            # below, its last round's replies taken already
            report = self.transport.run_pipelined_round(
                self._pipelined_round,
                self._torques.Eval(context),
                self._imu.Eval(context),
                discrete.get_mutable_value(self._encoders),
                discrete.get_mutable_value(self._measured_torques),
                replies,
                discrete.get_mutable_value(self._reply_age),
            )
            if report.outcome == _ROUND_SENT:
                device = self._step_device(now)
                self._record_timing(discrete, start, device, 0.0)
                return
        # the state to update starts as the context's: its measurements,
        # read before the exchange, are the context's, for the supervisor;
        # the transport then updates them in place (a pydrake accessor costs
        # microseconds: each group is fetched once)
        measured = _joint_measurements(
            discrete.get_mutable_value(self._encoders), discrete.get_mutable_value(self._measured_torques), replies
        )
        bus_state = MotorBusState(measured, replies[_COUNTERS], replies[_AWAITING], replies[_REPLY_DEADLINE])
        if self._pipelined:  # the last round's replies, queued during the period
            self.transport.take_last_round(bus_state)
        torques = self._torques.Eval(context)
        imu = self._imu.Eval(context)
        estop = bool(self._estop.HasValue(context) and self._estop.Eval(context))
        quaternion = imu[_IMU_QUATERNION]
        desired, held = self._desired(context, before, now, torques, measured)
        for fault in self._faults(context):
            held = dataclasses.replace(held, supervisor=self.supervisor.trip(held.supervisor, fault, now))
        status = held.supervisor
        # every tick of a run: checked, limited and packed in one call of the core
        frames = (
            None
            if estop
            else self.supervisor.running_frames(status, desired, measured, quaternion, self.transport.packer)
        )
        if frames is not None:
            self.transport.send_frames(bus_state, frames)
        else:  # a fault to trip on, or a tick of another state
            output = self.supervisor.step(status, now, desired, measured, _core.imu_roll_pitch(quaternion), estop)
            status = output.status
            self.transport.send(bus_state, output.commands, output.special)
        device = self._step_device(now)
        collect_start = time.perf_counter()
        if self._pipelined:  # their replies are taken next tick
            self.transport.hand_over_round(bus_state, self.transport.clock() + self._reply_budget)
        else:
            measured = self.transport.collect(bus_state, self.transport.clock() + self._reply_budget)
        reply_wait = time.perf_counter() - collect_start
        replies[_MISSED], replies[_IMPLAUSIBLE] = measured.missed, measured.implausible  # the integer copies
        if status is not held.supervisor or held is not before:  # else the state holds it already
            state.get_mutable_abstract_state(self._status).set_value(
                LegHardwareState(status, held.modes, held.last_request)
            )
            if held.modes.mode != before.modes.mode:
                state.get_mutable_abstract_state(self._mode).set_value(held.modes.mode)
        _core.write_reply_ages(self.transport.clock(), measured.reply_time, discrete.get_mutable_value(self._reply_age))
        self._record_timing(discrete, start, device, reply_wait)

    def _step_device(self, now: float) -> float:
        """The emulated motors' step (lock-step hardware-in-the-loop; none
        on a robot): how long it took (s)."""
        if self._device_step is None:
            return 0.0
        device_start = time.perf_counter()
        self._device_step(now)
        return time.perf_counter() - device_start

    def _record_timing(self, discrete, start: float, device: float, reply_wait: float):
        """The exchange's timing in the state (it began at `start`,
        perf_counter's; the emulated motors' time and the reply wait, s)."""
        exchange = discrete.get_mutable_value(self._exchange)
        exchange[_START], exchange[_DEVICE_TIME], exchange[_REPLY_WAIT] = start, device, reply_wait
        exchange[_DURATION] = time.perf_counter() - start
