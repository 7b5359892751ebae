"""The robot side of a run, simulated or real, behind one set of ports.

In the manner of manipulation's `MakeHardwareStation(scenario, hardware)` and
Drake's `hardware_sim`: `make_station(scenario, description)` builds the
simulated robot (the MultibodyPlant on its terrain, the sensors, the
actuators, the scenario's kicks) and `make_station(scenario, description,
hardware=True)` the real one (the leg motors over CAN behind the safety
supervisor, and the IMU), each as one Diagram; the controller side connects
to either in the same way (diagrams.runner).

Input ports (both):
  joint_torques (12): the controller's joint torques (N m, canonical order).
Output ports (both):
  imu (10): quaternion w, x, y, z; body angular velocity (rad/s); body
    specific force (m/s^2) (cheetah3.systems.simulated_sensors).
  joint_encoders (24): joint positions (rad), then velocities (rad/s).
  measured_torques (12): the torques the joints deliver (N m).
The simulated station adds:
  ground_truth (37): the plant's state in the canonical robot-state layout.
  contact_results: the plant's ContactResults.
  query_object: SceneGraph's, for visualisers.
The hardware station adds the input
  mode_request (1): the operator mode asked for (see CanLegHardware),
and the outputs
  supervisor_state (1), operator_mode (1), reply_age (12): see CanLegHardware.

A simulated station for a ground-truth run (scenario.state_source
"ground_truth") has no sensors, and so no imu and joint_encoders ports:
nothing would read them, and their noise and sample-and-hold would still
cost every tick.
"""

from __future__ import annotations

import dataclasses
import tempfile
from pathlib import Path

import numpy as np
from pydrake.systems.framework import Diagram, DiagramBuilder
from pydrake.systems.primitives import MatrixGain

from cheetah3.controller_scaling import SAFETY_DIMENSIONS, scaled_fields
from cheetah3.hardware.can_transport import CanMotorTransport
from cheetah3.hardware.operator_modes import OperatorMode, OperatorModes, lying_posture
from cheetah3.hardware.safety_supervisor import SafetyLimits, SafetySupervisor
from cheetah3.hardware.vectornav import VectorNavImu, serial_reader
from cheetah3.robot.robot_description import NUM_JOINTS, RobotDescription
from cheetah3.systems.actuators import Actuators
from cheetah3.systems.body_wrench_schedule import BodyWrench, BodyWrenchSchedule
from cheetah3.systems.can_leg_hardware import CanLegHardware
from cheetah3.systems.imu_input import ImuInput
from cheetah3.systems.operator_command import scheduled_modes
from cheetah3.systems.simulated_sensors import JointEncoders, SimulatedImu
from diagrams.emulated_robot import EmulatedRobot
from diagrams.hardware import HardwareUnavailable, motor_layout, open_buses
from diagrams.scenario import Scenario
from diagrams.simulated_robot import (
    RobotOnTerrain,
    add_robot_on_terrain,
    permutation_matrix,
    place_debris,
    place_standing,
)


@dataclasses.dataclass
class Station:
    """The built station and the handles a run needs: `robot` and `imu` for
    a simulated one; `legs` (the CAN hardware, its supervisor and
    transport), `rig` (the in-process emulated robot, or None on a robot or
    the emulator process) and `connection` (its buses) for a real one."""

    diagram: Diagram
    hardware: bool
    robot: RobotOnTerrain | None = None
    imu: SimulatedImu | None = None
    legs: CanLegHardware | None = None
    rig: EmulatedRobot | None = None
    connection: RobotConnection | None = None

    def set_initial_state(self, scenario: Scenario, description: RobotDescription, context) -> None:
        """In the root `context`: the run's random state from its seed (the
        sensors' noise); in simulation the robot at rest, standing at the
        initial height at the origin, the debris at its seeded places, and
        the IMU holding its first measurement."""
        if self.robot is None:
            return
        robot = self.robot
        height = scenario.starting_body_height
        place_standing(robot.plant, robot.body, robot.drake_positions, description, context, height)
        place_debris(robot.plant, robot.debris, scenario.terrain, context)
        if self.imu is not None:
            self.imu.latch(context)

    def close(self) -> None:
        """Shuts the buses down (a real station)."""
        if self.connection is not None:
            self.connection.close()


def _make_simulated_station(scenario: Scenario, description: RobotDescription) -> Station:
    builder = DiagramBuilder()
    payload = scenario.payload if scenario.payload is not None and scenario.payload.mass > 0 else None
    robot = add_robot_on_terrain(
        builder, description, scenario.plant_time_step, scenario.terrain, payload, scenario.contact_approximation
    )
    plant, ground_truth = robot.plant, robot.ground_truth
    imu = None
    if scenario.state_source == "estimator":
        imu = builder.AddNamedSystem("imu", SimulatedImu(scenario.sensors.imu, robot.body))
        encoders = builder.AddNamedSystem("joint_encoders", JointEncoders(scenario.sensors.encoders))
        builder.Connect(plant.get_body_poses_output_port(), imu.GetInputPort("body_poses"))
        builder.Connect(plant.get_body_spatial_velocities_output_port(), imu.GetInputPort("body_spatial_velocities"))
        builder.Connect(
            plant.get_body_spatial_accelerations_output_port(), imu.GetInputPort("body_spatial_accelerations")
        )
        builder.Connect(ground_truth.get_output_port(), imu.GetInputPort("robot_state"))
        builder.Connect(ground_truth.get_output_port(), encoders.get_input_port())
        builder.ExportOutput(imu.get_output_port(), "imu")
        builder.ExportOutput(encoders.get_output_port(), "joint_encoders")
    actuators = builder.AddNamedSystem("actuators", Actuators(scenario.actuators))
    builder.ExportInput(actuators.GetInputPort("commanded_torques"), "joint_torques")
    builder.Connect(ground_truth.get_output_port(), actuators.GetInputPort("robot_state"))
    to_actuation = builder.AddNamedSystem(
        "joint_torques_to_actuation", MatrixGain(permutation_matrix(robot.actuation_rows, NUM_JOINTS).T)
    )
    builder.Connect(actuators.GetOutputPort("joint_torques"), to_actuation.get_input_port())
    builder.Connect(to_actuation.get_output_port(), plant.get_actuation_input_port(robot.model))
    builder.ExportOutput(actuators.GetOutputPort("joint_torques"), "measured_torques")
    if scenario.disturbances:
        wrenches = [
            BodyWrench(d.time, d.duration, np.array(d.force), np.array(d.torque)) for d in scenario.disturbances
        ]
        kicker = builder.AddNamedSystem("disturbances", BodyWrenchSchedule(robot.body.index(), wrenches))
        builder.Connect(kicker.get_output_port(), plant.get_applied_spatial_force_input_port())
    builder.ExportOutput(ground_truth.get_output_port(), "ground_truth")
    builder.ExportOutput(plant.get_contact_results_output_port(), "contact_results")
    builder.ExportOutput(robot.scene_graph.get_query_output_port(), "query_object")
    diagram = builder.Build()
    diagram.set_name("simulated_station")
    return Station(diagram, hardware=False, robot=robot, imu=imu)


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


def _make_hardware_station(scenario: Scenario, description: RobotDescription, emulate: bool) -> Station:
    settings = scenario.hardware
    period = scenario.controller.leg_control_period
    layout = motor_layout(scenario)
    connection = connect_robot(scenario, description, emulate)
    host_buses, rig, imu_read = connection.host_buses, connection.rig, connection.read_imu
    device_step = None if rig is None else rig.step
    modes = OperatorModes(description, settings.modes, scheduled_modes(scenario.commands)[0])

    builder = DiagramBuilder()
    # the supervisor's gains are the Cheetah 3's, scaled to the robot
    limits = scaled_fields(SafetyLimits.from_model(description), SAFETY_DIMENSIONS, scenario.robot_scale())
    supervisor = SafetySupervisor(limits)
    supervisor.request_enable()
    legs = builder.AddNamedSystem(
        "can_leg_hardware",
        CanLegHardware(
            CanMotorTransport(layout, host_buses),
            supervisor,
            period,
            settings.reply_budget,
            device_step,
            log_capacity=int(np.ceil(scenario.duration / period)) + 1000,
            modes=modes,
        ),
    )
    imu = builder.AddNamedSystem("imu", ImuInput(imu_read, period))
    builder.Connect(imu.get_output_port(), legs.GetInputPort("imu"))
    builder.ExportInput(legs.GetInputPort("joint_torques"), "joint_torques")
    builder.ExportInput(legs.GetInputPort("mode_request"), "mode_request")
    builder.ExportOutput(imu.get_output_port(), "imu")
    for name in ("joint_encoders", "measured_torques", "supervisor_state", "operator_mode", "reply_age"):
        builder.ExportOutput(legs.GetOutputPort(name), name)
    diagram = builder.Build()
    diagram.set_name("hardware_station")
    return Station(diagram, hardware=True, legs=legs, rig=rig, connection=connection)


def make_emulated_robot(
    scenario: Scenario,
    description: RobotDescription,
    layout,
    device_buses: dict,
    initial_mode: OperatorMode,
    meshcat=None,
) -> EmulatedRobot:
    """The emulated robot of a hardware scenario: standing at the initial
    height when the run starts in locomotion, else lying (folded, feet on
    the ground), as a robot waits to be stood up."""
    height = scenario.starting_body_height
    joint_positions = None
    if initial_mode != OperatorMode.LOCOMOTION:
        joint_positions, height = lying_posture(description, scenario.hardware.modes.fold_margin)
    return EmulatedRobot(
        description,
        layout,
        device_buses,
        scenario.controller.leg_control_period,
        scenario.plant_time_step,
        scenario.terrain,
        height,
        scenario.contact_approximation,
        joint_positions,
        meshcat,
    )


def make_station(
    scenario: Scenario, description: RobotDescription, hardware: bool = False, emulate: bool = False
) -> Station:
    """The simulated station (hardware=False), or the real one: on the
    scenario's buses and IMU port, or (emulate=True) on Unix-datagram buses
    (in a temporary folder) to emulated motors backed by a simulated robot,
    in this process.
    HardwareUnavailable (one line) for a bus or IMU port that cannot be
    opened."""
    if hardware:
        return _make_hardware_station(scenario, description, emulate)
    return _make_simulated_station(scenario, description)


__all__ = ["Station", "RobotConnection", "connect_robot", "make_station", "make_emulated_robot"]
