"""The robot on MuJoCo (a scenario's `physics: mujoco`): the robot on its
terrain in MuJoCo (diagrams.mujoco_plant, compiled from the same canonical
URDF by diagrams.mujoco_world), as the EnginePlant of the simulated world
(diagrams.simulated_world), which wires the same actuators, joint encoders,
IMU noise and kicks around it as around Drake's plant.

The scenario's `contact_approximation` is Drake's and not read here;
MuJoCo's contact model is diagrams.mujoco_world's CONTACT.
"""

from __future__ import annotations

import numpy as np
from pydrake.multibody.tree import BodyIndex

from cheetah3.diagrams.live_view import EstimatedRobotView
from cheetah3.diagrams.mujoco_plant import MujocoPlant
from cheetah3.diagrams.mujoco_world import build_mujoco_world, standing_qpos
from cheetah3.diagrams.physics_engines import EnginePlant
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


class MujocoEnginePlant(EnginePlant):
    """The MujocoPlant as the simulated world's plant (see EnginePlant): its
    foot_contacts worked out on the steps the run's log samples (the
    scenario's log period). `plant`: the MujocoPlant."""

    def __init__(self, plant: MujocoPlant, pushes: bool):
        super().__init__(
            plant,
            plant.GetOutputPort("robot_state"),
            plant.GetInputPort("joint_torques"),
            plant.GetInputPort("applied_spatial_force") if pushes else None,
            PUSHED_BODY,
            plant.GetOutputPort("foot_contacts"),
        )
        self.plant = plant

    @classmethod
    def add_to(cls, builder, scenario, description, start, payload, pushes) -> MujocoEnginePlant:
        plant = make_mujoco_plant(
            description,
            scenario.plant_time_step,
            scenario.terrain,
            start.height,
            start.joint_positions,
            payload=payload,
            pushes=pushes,
            contact_period=scenario.log_period,  # when the run's log samples its foot contacts
        )
        return cls(builder.AddNamedSystem("plant", plant), pushes)

    def add_imu(self, builder, config) -> MotionImu:
        imu = builder.AddNamedSystem("imu", MotionImu(config))
        builder.Connect(self.plant.GetOutputPort("body_motion"), imu.GetInputPort("body_motion"))
        return imu

    def add_live_view(self, builder, world_system, description, meshcat, terrain) -> None:
        """The ground truth and the terrain's blocks (MuJoCo's world has no
        SceneGraph)."""
        EstimatedRobotView(builder, description, world_system.GetOutputPort("ground_truth"), meshcat, terrain)

    def robot_state(self, root_context) -> np.ndarray:
        return self.plant.robot_state_of(self.plant.GetMyContextFromRoot(root_context))

    def set_robot_state(self, root_context, robot_state: np.ndarray) -> None:
        self.plant.set_robot_state(self.plant.GetMyMutableContextFromRoot(root_context), robot_state)


__all__ = ["MujocoEnginePlant", "make_mujoco_plant"]
