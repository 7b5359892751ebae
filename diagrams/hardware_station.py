"""The real station: the leg motors over CAN behind the safety supervisor
(CanLegHardware), and the IMU (ImuInput), behind the station's ports
(diagrams.station); on a robot, or on an emulated one in this process
(`emulate`: Unix-datagram buses in a temporary folder to emulated motor
boards backed by the scenario's simulated world on its physics engine,
diagrams.emulated_robot).

Ports beyond the station's own:
  mode_request (abstract OperatorMode, in): the operator's request.
  controller_fault (abstract str, in): a fault of the controller (its
    planner's), for the supervisor; see CanLegHardware.
  operator_mode (abstract OperatorMode), supervisor_status (abstract
    SupervisorStatus), reply_age (12), motor_exchange (MotorExchangeVector):
    see CanLegHardware.
  ground_truth (RobotStateVector): the emulated robot's state, sampled
    every log period (emulation only: a robot has none).
"""

from __future__ import annotations

import dataclasses
import tempfile
from pathlib import Path

import numpy as np
from pydrake.systems.framework import BasicVector, DiagramBuilder, LeafSystem
from pydrake.systems.primitives import LogVectorOutput

from cheetah3.config_fields import dimensions
from cheetah3.controller.operator_command import scheduled_modes
from cheetah3.controller_scaling import scaled_fields
from cheetah3.diagrams.emulated_robot import EmulatedRobot
from cheetah3.diagrams.hardware_buses import HardwareUnavailable, motor_layout, open_buses
from cheetah3.diagrams.live_view import EstimatedRobotView
from cheetah3.diagrams.scenario import Scenario
from cheetah3.diagrams.simulated_world import RobotStart
from cheetah3.diagrams.station import Station, StationRecord, no_contacts
from cheetah3.hardware.can_leg_hardware import CanLegHardware
from cheetah3.hardware.can_transport import CanMotorTransport
from cheetah3.hardware.imu_input import ImuInput
from cheetah3.hardware.operator_modes import OperatorModes, lying_posture
from cheetah3.hardware.safety_supervisor import SafetyLimits, SafetySupervisor, SupervisorState
from cheetah3.hardware.vectornav import VectorNavImu, serial_reader
from cheetah3.operator_mode import OperatorMode
from cheetah3.robot.robot_description import RobotDescription
from cheetah3.signals import MotorExchangeVector
from cheetah3.witness_functions import WithoutWitnessFunctions


@dataclasses.dataclass
class RobotConnection:
    """The host's ends of a robot's motor buses (`host_buses`, channel ->
    bus), every bus opened (the emulated motors' too), the in-process
    emulated robot (None on a robot or the emulator process), and the IMU's
    `read_imu`."""

    host_buses: dict
    opened: list
    rig: EmulatedRobot | None
    read_imu: object
    # the in-process emulation's bus folders, removed with the buses
    bus_folder: tempfile.TemporaryDirectory | None = None

    def close(self) -> None:
        for bus in self.opened:
            bus.shutdown()
        if self.bus_folder is not None:
            self.bus_folder.cleanup()


def _emulated_buses(channels: list[str], folder: tempfile.TemporaryDirectory) -> dict:
    """channel -> one node of an in-process bus: a `unix_datagram` bus in
    `folder` (a kernel socket per node, as a robot's SocketCAN bus is, so
    that the host's fast frame path runs in emulation too)."""
    buses = open_buses("unix_datagram", [str(Path(folder.name) / channel) for channel in channels])
    return dict(zip(channels, buses.values()))


def connect_robot(
    scenario: Scenario, description: RobotDescription, emulate: bool, imu_stale_after: float = 0.025
) -> RobotConnection:
    """Opens the scenario's motor buses and its VectorNav (or, emulate=True,
    Unix-datagram buses to an emulated robot in this process, lying when the
    schedule does not start in locomotion); HardwareUnavailable, with
    nothing left open, for a bus or IMU port that cannot be opened."""
    settings = scenario.hardware
    layout = motor_layout(scenario)
    folder = None
    if emulate:
        folder = tempfile.TemporaryDirectory(prefix="cheetah3-emulated-can-")
        try:
            host_buses = _emulated_buses(layout.channels, folder)
        except BaseException:
            folder.cleanup()
            raise
    else:
        host_buses = open_buses(settings.interface, layout.channels)
    connection = RobotConnection(host_buses, list(host_buses.values()), None, None, folder)
    try:
        if emulate:
            device_buses = _emulated_buses(layout.channels, folder)
            connection.opened += list(device_buses.values())
            initial_mode = scheduled_modes(scenario.commands)[0]
            connection.rig = make_emulated_robot(scenario, description, layout, device_buses, initial_mode)
            connection.read_imu = connection.rig.imu_sample
        elif settings.imu_port:
            try:
                reader = serial_reader(settings.imu_port, settings.imu_baud)
            except OSError as error:  # pyserial's SerialException is one
                raise HardwareUnavailable(f"hardware.imu_port: cannot open {settings.imu_port}: {error}") from error
            connection.read_imu = VectorNavImu(reader, stale_after=imu_stale_after).read
        else:
            raise HardwareUnavailable("hardware.imu_port: a real robot needs an IMU; set it, or run with --emulate")
    except BaseException:
        connection.close()
        raise
    return connection


def make_emulated_robot(
    scenario: Scenario,
    description: RobotDescription,
    layout,
    device_buses: dict,
    initial_mode: OperatorMode,
    meshcat=None,
) -> EmulatedRobot:
    """The emulated robot of a hardware scenario, in the scenario's simulated
    world: standing at the initial height when the run starts in
    locomotion, else lying (folded, feet on the ground), as a robot waits to
    be stood up."""
    start = None
    if initial_mode != OperatorMode.LOCOMOTION:
        joint_positions, height = lying_posture(description, scenario.hardware.modes.fold_margin)
        start = RobotStart(height, joint_positions)
    return EmulatedRobot(scenario, description, layout, device_buses, start, meshcat)


class RigGroundTruth(WithoutWitnessFunctions, LeafSystem):
    """The emulated robot's ground truth, sampled every `period` (it runs
    its own simulator, outside this diagram: the world the host senses).

    Output ports:
      ground_truth (RobotStateVector).
    """

    def __init__(self, rig: EmulatedRobot, period: float):
        super().__init__()
        self._rig = rig
        self._state = self.DeclareDiscreteState(BasicVector(rig.robot_state()))
        self.DeclarePeriodicDiscreteUpdateEvent(period, 0.0, self._sample)
        self.DeclareStateOutputPort("ground_truth", self._state)

    def _sample(self, context, discrete_state):
        discrete_state.get_mutable_value(self._state)[:] = self._rig.robot_state()


class HardwareStation(Station):
    """See the module docstring. `legs`: the CanLegHardware; `connection`:
    the buses, the IMU and (in emulation) the rig."""

    paced = True

    def __init__(self, scenario: Scenario, description: RobotDescription, emulate: bool):
        settings = scenario.hardware
        period = scenario.controller.leg_control_period
        connection = connect_robot(scenario, description, emulate)
        try:
            rig = connection.rig
            builder = DiagramBuilder()
            # the supervisor's gains are the Cheetah 3's, scaled to the robot
            limits = scaled_fields(
                SafetyLimits.from_model(description), dimensions(SafetyLimits), scenario.robot_scale()
            )
            legs = builder.AddNamedSystem(
                "can_leg_hardware",
                CanLegHardware(
                    CanMotorTransport(motor_layout(scenario), connection.host_buses),
                    SafetySupervisor(limits),
                    period,
                    settings.reply_budget,
                    None if rig is None else rig.step,
                    OperatorModes(description, settings.modes),
                    scheduled_modes(scenario.commands)[0],
                    pipelined=settings.exchange == "pipelined",
                ),
            )
            imu = builder.AddNamedSystem("imu", ImuInput(connection.read_imu, period))
            builder.Connect(imu.GetOutputPort("imu"), legs.GetInputPort("imu"))
            builder.Connect(imu.GetOutputPort("lost_since"), legs.GetInputPort("imu_lost_since"))
            builder.ExportInput(legs.GetInputPort("joint_torques"), "joint_torques")
            builder.ExportInput(legs.GetInputPort("mode_request"), "mode_request")
            builder.ExportInput(legs.GetInputPort("controller_fault"), "controller_fault")
            builder.ExportOutput(imu.GetOutputPort("imu"), "imu")
            for name in (
                "joint_encoders",
                "measured_torques",
                "supervisor_status",
                "operator_mode",
                "reply_age",
                "motor_exchange",
            ):
                builder.ExportOutput(legs.GetOutputPort(name), name)
            if rig is not None:
                truth = builder.AddNamedSystem("rig_ground_truth", RigGroundTruth(rig, scenario.log_period))
                builder.ExportOutput(truth.get_output_port(), "ground_truth")
            diagram = builder.Build()
            diagram.set_name("hardware_station")
        except BaseException:
            connection.close()
            raise
        super().__init__(diagram)
        self.legs: CanLegHardware = legs
        self.imu: ImuInput = imu
        self.connection = connection
        self.period = period
        self._exchange_logger = None

    @property
    def rig(self) -> EmulatedRobot | None:
        return self.connection.rig

    def feeds_ground_truth(self, scenario: Scenario) -> bool:
        return False

    def truth_port(self, station_system, estimate_port):
        return estimate_port if self.rig is None else station_system.GetOutputPort("ground_truth")

    def connect_supervision(self, builder, station_system, control_system) -> None:
        builder.Connect(control_system.GetOutputPort("mode_request"), station_system.GetInputPort("mode_request"))
        builder.Connect(station_system.GetOutputPort("operator_mode"), control_system.GetInputPort("operator_mode"))
        if control_system.HasOutputPort("planner_fault"):
            builder.Connect(
                control_system.GetOutputPort("planner_fault"), station_system.GetInputPort("controller_fault")
            )

    def add_loggers(self, builder, station_system, period: float, log) -> None:
        self._exchange_logger = LogVectorOutput(station_system.GetOutputPort("motor_exchange"), builder, self.period)
        self._exchange_logger.set_name("motor_exchange_logger")

    def add_live_view(self, builder, station_system, description, meshcat, estimate_port) -> None:
        EstimatedRobotView(builder, description, estimate_port, meshcat)

    def may_fall(self, root_context) -> bool:
        return self.legs.mode_state(root_context).mode == OperatorMode.LOCOMOTION

    def has_stopped(self, root_context) -> bool:
        return self.legs.supervisor_status(root_context).state == SupervisorState.STOPPED

    def exchange_waits(self, root_context) -> np.ndarray:
        """Of the last exchange, the emulated motors' time (s; 0 on a robot)
        and the time then spent waiting for and reading the replies (s): a
        view into the context's state, which holds each tick's."""
        return self.legs.exchange_waits(root_context)

    def exchange_durations(self, root_context) -> np.ndarray:
        """Every exchange's duration so far (s), from the exchange logger."""
        log = self._exchange_logger.FindLog(root_context).data()
        return log[MotorExchangeVector.slice("duration")].ravel()

    def finish(self, simulator, clock, interrupted: bool) -> None:
        """Every end goes through the supervisor's damped stop: Ctrl-C as a
        fault, the scenario's end as an orderly stop; the loop runs, paced,
        until the motors are out of motor mode."""
        context = simulator.get_mutable_context()
        if interrupted:
            self.legs.stop(context, "operator interrupt (Ctrl-C)", fault=True)
        elif not self.legs.supervisor_status(context).stopping:
            self.legs.stop(context, "end of the scenario")
        clock.run_until_stopped(simulator, lambda: self.has_stopped(context), self.legs.damping_duration)

    def status(self, root_context) -> dict:
        """The supervisor's state and fault, the operator mode, and the CAN
        counters, from the root context."""
        status = self.legs.supervisor_status(root_context)
        return {
            "supervisor_state": status.state.value,
            "supervisor_fault": status.fault,
            "operator_mode": self.legs.mode_state(root_context).mode.value,
            "can_counters": self.legs.can_counters(root_context),
        }

    def record(self, root_context) -> StationRecord:
        return StationRecord(*no_contacts(), hardware=self.status(root_context))

    def close(self) -> None:
        self.connection.close()


__all__ = ["HardwareStation", "RigGroundTruth", "RobotConnection", "connect_robot", "make_emulated_robot"]
