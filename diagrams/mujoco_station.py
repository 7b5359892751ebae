"""The simulated station on MuJoCo (a scenario's `physics: mujoco`): the
robot on its terrain in MuJoCo (diagrams.mujoco_plant, compiled from the
same canonical URDF by diagrams.mujoco_world), with the same actuators,
joint encoders, IMU noise and kicks as the Drake station
(diagrams.simulated_station), behind the station's ports (diagrams.station).

Ports beyond the station's own:
  ground_truth (RobotStateVector): the robot's state, canonical layout.
  foot_contacts (24): the ground's force on each foot and its contact point
    (diagrams.mujoco_plant), which the run records.

The scenario's `contact_approximation` is Drake's and not read here;
MuJoCo's contact model is diagrams.mujoco_world's CONTACT. A ground-truth
run has no sensors, as on Drake.
"""

from __future__ import annotations

import numpy as np
from pydrake.multibody.tree import BodyIndex
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import LogVectorOutput

from cheetah3.diagrams.live_view import EstimatedRobotView, draw_ground
from cheetah3.diagrams.mujoco_plant import MujocoPlant
from cheetah3.diagrams.mujoco_world import build_mujoco_world, standing_qpos
from cheetah3.diagrams.scenario import Scenario
from cheetah3.diagrams.simulated_station import (
    SimulatedStation,
    add_disturbances,
    add_sensors_and_actuators,
    scenario_payload,
)
from cheetah3.diagrams.terrain import Terrain
from cheetah3.robot.robot_description import RobotDescription
from cheetah3.world.simulated_sensors import MotionImu

# what the wrench schedule names as the pushed body (MujocoPlant pushes its
# robot's body whatever the index)
PUSHED_BODY = BodyIndex(0)


def make_mujoco_plant(
    description: RobotDescription,
    time_step: float,
    terrain: Terrain,
    height: float,
    joint_positions: np.ndarray | None = None,
    payload=None,
    pushes: bool = False,
    contact_period: float | None = None,
) -> MujocoPlant:
    """The MuJoCo plant of the robot on `terrain` (with an unmodelled
    `payload`, a scenario's Payload, if given), stepping every `time_step`
    s, its default state the robot at rest with its body origin `height`
    (m) up, standing (or its joints at `joint_positions`, canonical order).
    `pushes`: with the applied_spatial_force input for kicks;
    `contact_period`: how often its foot_contacts are worked out (s; None:
    every step)."""
    world = build_mujoco_world(description, time_step, terrain, payload)
    if joint_positions is None:
        joint_positions = description.standing_joint_positions(height)
    qpos = standing_qpos(world, height, joint_positions)
    return MujocoPlant(world, qpos, description.effort_limits, pushes, contact_period)


class MujocoStation(SimulatedStation):
    """See the module docstring. `plant`: the MujocoPlant."""

    def __init__(self, scenario: Scenario, description: RobotDescription):
        builder = DiagramBuilder()
        plant = builder.AddNamedSystem(
            "plant",
            make_mujoco_plant(
                description,
                scenario.plant_time_step,
                scenario.terrain,
                scenario.starting_body_height,
                payload=scenario_payload(scenario),
                pushes=bool(scenario.disturbances),
                contact_period=scenario.log_period,  # what the run's contact logger samples
            ),
        )
        imu = None
        if scenario.state_source == "estimator":
            imu = builder.AddNamedSystem("imu", MotionImu(scenario.sensors.imu))
            builder.Connect(plant.GetOutputPort("body_motion"), imu.GetInputPort("body_motion"))
        ground_truth = plant.GetOutputPort("robot_state")
        add_sensors_and_actuators(builder, scenario, ground_truth, imu, plant.GetInputPort("joint_torques"))
        kicker = add_disturbances(builder, scenario, PUSHED_BODY)
        if kicker is not None:
            builder.Connect(kicker.get_output_port(), plant.GetInputPort("applied_spatial_force"))
        builder.ExportOutput(plant.GetOutputPort("foot_contacts"), "foot_contacts")
        diagram = builder.Build()
        diagram.set_name("mujoco_station")
        super().__init__(diagram)
        self.plant: MujocoPlant = plant
        self.terrain: Terrain = scenario.terrain
        self._contact_logger = None

    def add_loggers(self, builder, station_system, period: float) -> None:
        self._contact_logger = LogVectorOutput(station_system.GetOutputPort("foot_contacts"), builder, period)
        self._contact_logger.set_name("foot_contact_logger")

    def add_live_view(self, builder, station_system, description, meshcat, estimate_port) -> None:
        """Draws the ground truth, the terrain's blocks and the ground
        (MuJoCo's world has no SceneGraph)."""
        EstimatedRobotView(builder, description, station_system.GetOutputPort("ground_truth"), meshcat, self.terrain)
        draw_ground(meshcat, self.terrain)


__all__ = ["MujocoStation", "make_mujoco_plant"]
