"""The simulated world: the one factory of the robot's simulated side, for a
scenario on any physics engine (diagrams.physics_engines), used by
`simulate` (diagrams.simulated_station), by the emulated robot behind the
motor boards (diagrams.emulated_robot: `hardware --emulate` and `cheetah3
emulate`) and by the analysis.

The engine adds the robot on the scenario's terrain with its payload,
starting at rest (standing, or as the caller's RobotStart says); everything
else is wired here, the same on every engine and for every caller: the
actuators (cheetah3.world.actuators, the scenario's torque-speed model)
between the joint_torques input and the plant, the scenario's kicks
(DrawnBodyWrenches, drawn from the context's random state) on the body,
and, with `sensors`, the joint encoders and the IMU with the scenario's
noise. All of it is state of the world's context: cloning the context
clones the world (the kicks' draws and the sensors' noise and holds too),
and `SetRandomContext` with the scenario's seed draws one run's noise and
kicks. The systems are added in one order on every engine (the plant, the
IMU, the encoders, the actuators, the kicks), which is the order the random
sources draw their seeds in: one seed gives the same noise and kicks on
every engine, in simulation and in emulation.

Input ports:
  joint_torques (12): the commanded joint torques (N m, canonical order).
Output ports:
  ground_truth (RobotStateVector): the plant's state, canonical layout.
  measured_torques (12): the torques the actuators deliver (N m).
  foot_contacts (24): the ground's force on each foot and its contact
    point (diagrams.contact_logger), computed only when read.
  imu (ImuSampleVector), joint_encoders (JointEncoderVector): with sensors.
  and what the engine exports for its live view (Drake's query_object).
"""

from __future__ import annotations

import numpy as np
from pydrake.systems.framework import Diagram, DiagramBuilder

from cheetah3.diagrams.live_view import draw_ground
from cheetah3.diagrams.physics_engines import EnginePlant, RobotStart, engine_plant
from cheetah3.diagrams.scenario import Payload, Scenario
from cheetah3.robot.robot_description import RobotDescription
from cheetah3.world.actuators import Actuators
from cheetah3.world.body_wrench_schedule import BodyWrench, DrawnBodyWrenches
from cheetah3.world.simulated_sensors import JointEncoders


class SimulatedWorld(Diagram):
    """See the module docstring. `plant`: the engine's EnginePlant (its
    systems are this diagram's); `terrain`: the scenario's;
    `has_sensors`: whether it has the imu and joint_encoders ports."""

    def __init__(
        self,
        scenario: Scenario,
        description: RobotDescription,
        *,
        sensors: bool = True,
        start: RobotStart | None = None,
    ):
        """The world of `scenario` on its physics engine, the robot starting
        at `start` (default: standing at the scenario's starting height)."""
        super().__init__()
        builder = DiagramBuilder()
        if start is None:
            start = RobotStart.standing(description, scenario.starting_body_height)
        plant = engine_plant(scenario.physics).add_to(
            builder, scenario, description, start, scenario_payload(scenario), bool(scenario.disturbances)
        )
        truth = plant.ground_truth
        if sensors:
            imu = plant.add_imu(builder, scenario.sensors.imu)
            encoders = builder.AddNamedSystem("joint_encoders", JointEncoders(scenario.sensors.encoders))
            builder.Connect(truth, imu.GetInputPort("robot_state"))
            builder.Connect(truth, encoders.get_input_port())
            builder.ExportOutput(imu.get_output_port(), "imu")
            builder.ExportOutput(encoders.get_output_port(), "joint_encoders")
        actuators = builder.AddNamedSystem("actuators", Actuators(scenario.actuators))
        builder.ExportInput(actuators.GetInputPort("commanded_torques"), "joint_torques")
        builder.Connect(truth, actuators.GetInputPort("robot_state"))
        builder.Connect(actuators.GetOutputPort("joint_torques"), plant.joint_torques)
        builder.ExportOutput(actuators.GetOutputPort("joint_torques"), "measured_torques")
        kicks = add_disturbances(builder, scenario, plant.pushed_body)
        if kicks is not None:
            builder.Connect(kicks.get_output_port(), plant.applied_spatial_force)
        builder.ExportOutput(truth, "ground_truth")
        builder.ExportOutput(plant.foot_contacts, "foot_contacts")
        builder.BuildInto(self)
        self.set_name("simulated_world")
        self.plant: EnginePlant = plant
        self.terrain = scenario.terrain
        self.has_sensors = sensors

    def robot_state(self, root_context) -> np.ndarray:
        """The ground truth (37) in the world's part of `root_context`."""
        return self.GetOutputPort("ground_truth").Eval(self.GetMyContextFromRoot(root_context))

    def add_live_view(self, builder, world_system, description: RobotDescription, meshcat) -> None:
        """Draws the world (`world_system`: this world, in `builder`) in
        `meshcat`: the robot, the terrain's blocks and the ground."""
        self.plant.add_live_view(builder, world_system, description, meshcat, self.terrain)
        draw_ground(meshcat, self.terrain)


def scenario_payload(scenario: Scenario) -> Payload | None:
    """The scenario's payload, or None without one (or a massless one)."""
    return scenario.payload if scenario.payload is not None and scenario.payload.mass > 0 else None


def add_disturbances(builder, scenario: Scenario, body_index) -> DrawnBodyWrenches | None:
    """The scenario's kicks on the body (`body_index`: as the plant names
    it), or None without any; its output is the plant's
    applied_spatial_force."""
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


__all__ = ["SimulatedWorld", "RobotStart", "add_disturbances", "scenario_payload"]
