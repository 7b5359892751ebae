"""The simulated station: the MultibodyPlant on its terrain, the sensors,
the actuators and the scenario's kicks, behind the station's ports
(diagrams.station).

Ports beyond the station's own:
  ground_truth (RobotStateVector): the plant's state, canonical layout.
  contact_results: the plant's ContactResults.
  query_object: SceneGraph's, for visualisers.

A station for a ground-truth run (scenario.state_source "ground_truth") has
no sensors, and so no imu and joint_encoders ports: nothing would read
them, and their noise and sample-and-hold would still cost every tick.
"""

from __future__ import annotations

import numpy as np
from pydrake.geometry import MeshcatVisualizer
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import LogVectorOutput, MatrixGain

from cheetah3.diagrams.contact_logger import FootContacts, split_foot_contacts
from cheetah3.diagrams.live_view import draw_ground
from cheetah3.diagrams.scenario import Payload, Scenario
from cheetah3.diagrams.simulated_robot import (
    RobotOnTerrain,
    add_robot_on_terrain,
    permutation_matrix,
    place_debris,
    place_standing,
)
from cheetah3.diagrams.station import Station, StationRecord
from cheetah3.diagrams.terrain import Terrain
from cheetah3.robot.robot_description import FOOT_FRAME_NAMES, NUM_JOINTS, RobotDescription
from cheetah3.world.actuators import Actuators
from cheetah3.world.body_wrench_schedule import BodyWrench, DrawnBodyWrenches
from cheetah3.world.simulated_sensors import JointEncoders, SimulatedImu


class SimulatedStation(Station):
    """What a simulated station does on any physics engine (Drake's here,
    MuJoCo's in diagrams.mujoco_station): it has the ground truth (fed to
    the controller when the scenario's state_source asks for it), no
    supervisor (it walks throughout), nothing to finish or close, and it
    records the foot contacts that its add_loggers logs in
    `_contact_logger`."""

    _contact_logger = None

    def feeds_ground_truth(self, scenario: Scenario) -> bool:
        return scenario.state_source == "ground_truth"

    def truth_port(self, station_system, estimate_port):
        return station_system.GetOutputPort("ground_truth")

    def connect_supervision(self, builder, station_system, control_system) -> None:
        """Nothing: a simulation walks throughout (the MPC's operator_mode
        left unconnected), and no supervisor stops it."""

    def finish(self, simulator, clock, interrupted: bool) -> None:
        """Nothing: a simulation just ends."""

    def close(self) -> None:
        """Nothing: a simulation holds nothing open."""

    def record(self, root_context) -> StationRecord:
        log = self._contact_logger.FindLog(root_context)
        forces, points = split_foot_contacts(log.data().T)
        return StationRecord(log.sample_times().copy(), forces, points)


class DrakeStation(SimulatedStation):
    """See the module docstring. `robot`: the plant and its handles; `imu`:
    the simulated IMU (None in a ground-truth run)."""

    def __init__(self, scenario: Scenario, description: RobotDescription):
        builder = DiagramBuilder()
        robot = add_robot_on_terrain(
            builder,
            description,
            scenario.plant_time_step,
            scenario.terrain,
            scenario_payload(scenario),
            scenario.contact_approximation,
        )
        plant, ground_truth = robot.plant, robot.ground_truth
        imu = None
        if scenario.state_source == "estimator":
            imu = builder.AddNamedSystem("imu", SimulatedImu(scenario.sensors.imu, robot.body))
            builder.Connect(plant.get_body_poses_output_port(), imu.GetInputPort("body_poses"))
            builder.Connect(
                plant.get_body_spatial_velocities_output_port(), imu.GetInputPort("body_spatial_velocities")
            )
            builder.Connect(
                plant.get_body_spatial_accelerations_output_port(), imu.GetInputPort("body_spatial_accelerations")
            )
        to_actuation = builder.AddNamedSystem(
            "joint_torques_to_actuation", MatrixGain(permutation_matrix(robot.actuation_rows, NUM_JOINTS).T)
        )
        builder.Connect(to_actuation.get_output_port(), plant.get_actuation_input_port(robot.model))
        add_sensors_and_actuators(builder, scenario, ground_truth.get_output_port(), imu, to_actuation.get_input_port())
        kicker = add_disturbances(builder, scenario, robot.body.index())
        if kicker is not None:
            builder.Connect(kicker.get_output_port(), plant.get_applied_spatial_force_input_port())
        builder.ExportOutput(plant.get_contact_results_output_port(), "contact_results")
        builder.ExportOutput(robot.scene_graph.get_query_output_port(), "query_object")
        _stand_by_default(robot, description, scenario)
        diagram = builder.Build()
        diagram.set_name("simulated_station")
        super().__init__(diagram)
        self.robot: RobotOnTerrain = robot
        self.imu: SimulatedImu | None = imu
        self.terrain: Terrain = scenario.terrain
        self._contact_logger = None

    def add_loggers(self, builder, station_system, period: float) -> None:
        plant, model = self.robot.plant, self.robot.model
        feet = [plant.GetBodyByName(name, model).index() for name in FOOT_FRAME_NAMES]
        contacts = builder.AddNamedSystem("foot_contacts", FootContacts(feet))
        builder.Connect(station_system.GetOutputPort("contact_results"), contacts.get_input_port())
        self._contact_logger = LogVectorOutput(contacts.get_output_port(), builder, period)
        self._contact_logger.set_name("foot_contact_logger")

    def add_live_view(self, builder, station_system, description, meshcat, estimate_port) -> None:
        """The plant's geometry (the robot, the terrain's blocks and the
        debris) and the ground."""
        MeshcatVisualizer.AddToBuilder(builder, station_system.GetOutputPort("query_object"), meshcat)
        draw_ground(meshcat, self.terrain)


def scenario_payload(scenario: Scenario) -> Payload | None:
    """The scenario's payload, or None without one (or a massless one)."""
    return scenario.payload if scenario.payload is not None and scenario.payload.mass > 0 else None


def add_sensors_and_actuators(builder, scenario: Scenario, ground_truth, imu, joint_torques) -> None:
    """Wires a simulated robot's side of the station's ports, on either
    engine: the actuators (cheetah3.world.actuators) from the exported
    joint_torques input to the plant's `joint_torques` input port
    (canonical order), their delivered torques exported as
    measured_torques; and, in an estimator run, the joint encoders on the
    `ground_truth` output port and the `imu` (its other inputs connected by
    the caller), exported as joint_encoders and imu. ground_truth is
    exported too."""
    if imu is not None:
        encoders = builder.AddNamedSystem("joint_encoders", JointEncoders(scenario.sensors.encoders))
        builder.Connect(ground_truth, imu.GetInputPort("robot_state"))
        builder.Connect(ground_truth, encoders.get_input_port())
        builder.ExportOutput(imu.get_output_port(), "imu")
        builder.ExportOutput(encoders.get_output_port(), "joint_encoders")
    actuators = builder.AddNamedSystem("actuators", Actuators(scenario.actuators))
    builder.ExportInput(actuators.GetInputPort("commanded_torques"), "joint_torques")
    builder.Connect(ground_truth, actuators.GetInputPort("robot_state"))
    builder.Connect(actuators.GetOutputPort("joint_torques"), joint_torques)
    builder.ExportOutput(actuators.GetOutputPort("joint_torques"), "measured_torques")
    builder.ExportOutput(ground_truth, "ground_truth")


def add_disturbances(builder, scenario: Scenario, body_index) -> DrawnBodyWrenches | None:
    """The scenario's kicks on the body (`body_index`: the plant's), or None
    without any; its output is the plant's applied_spatial_force."""
    if not scenario.disturbances:
        return None
    wrenches = [
        BodyWrench(
            d.time,
            d.duration,
            np.array(d.force),
            np.array(d.torque),
            None if d.time_window is None else tuple(d.time_window),
            d.random_direction,
        )
        for d in scenario.disturbances
    ]
    return builder.AddNamedSystem("disturbances", DrawnBodyWrenches(body_index, wrenches))


def _stand_by_default(robot: RobotOnTerrain, description: RobotDescription, scenario: Scenario) -> None:
    """Makes the plant's default state the scenario's start: the robot at
    rest, standing at the initial height at the origin, and the debris at
    its seeded places. Every context of the diagram then starts there,
    whatever made it (CreateDefaultContext, SetRandomContext, Drake's
    RandomSimulation and MonteCarloSimulation)."""
    plant = robot.plant
    context = plant.CreateDefaultContext()
    place_standing(plant, robot.body, robot.drake_positions, description, context, scenario.starting_body_height)
    place_debris(plant, robot.debris, scenario.terrain, context)
    plant.SetDefaultPositions(plant.GetPositions(context))
