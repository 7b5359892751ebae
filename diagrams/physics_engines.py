"""The physics engines a simulated robot runs on (a scenario's `physics`):
what each one adds to the simulated world (an EnginePlant), and the one
registry of them.

The simulated world (diagrams.simulated_world) asks an engine for the robot
on its terrain only (with the payload welded on and its start posture as its
default state) and wires everything else once around it: the actuator
model, the kicks, the joint encoders and the IMU's noise. ENGINES names each
engine's EnginePlant by module and class, imported only when a world uses it
(MuJoCo loads only for its runs): a third engine is one more entry here, and
its EnginePlant.

This module imports nothing heavy: diagrams.scenario reads the engines'
names from it.
"""

from __future__ import annotations

import abc
import dataclasses
import importlib
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from cheetah3.diagrams.scenario import Payload, Scenario
    from cheetah3.robot.robot_description import RobotDescription
    from cheetah3.world.simulated_sensors import ImuConfig

# engine name -> (module, EnginePlant class)
ENGINES = {
    "drake": ("cheetah3.diagrams.simulated_robot", "DrakePlant"),
    "mujoco": ("cheetah3.diagrams.mujoco_engine", "MujocoEnginePlant"),
}
PHYSICS_ENGINES = tuple(ENGINES)


@dataclasses.dataclass(frozen=True)
class RobotStart:
    """Where a world's robot starts, at rest and level: its body origin
    `height` (m) above the origin and its joints at `joint_positions` (12,
    canonical order): standing, or lying folded (a hardware scenario's
    emulated robot waiting to be stood up)."""

    height: float
    joint_positions: np.ndarray

    @classmethod
    def standing(cls, description: RobotDescription, height: float) -> RobotStart:
        return cls(height, description.standing_joint_positions(height))


class EnginePlant(abc.ABC):
    """The robot on its terrain in one engine, in a world's builder (added by
    `add_to`), its default state the start.

    system: the system whose state is the robot's (and the debris').
    ground_truth (output port, 37): the robot state, canonical layout.
    joint_torques (input port, 12): the torques on the joints (N m,
      canonical order), clipped to the model's effort limits.
    applied_spatial_force (input port, or None without pushes): abstract
      list[ExternallyAppliedSpatialForce] on the robot's body, naming
      `pushed_body` (world frame, as MultibodyPlant's port of that name).
    foot_contacts (output port, 24): the ground's force on each foot and its
      contact point (diagrams.contact_logger's layout), computed only when
      read.
    """

    def __init__(self, system, ground_truth, joint_torques, applied_spatial_force, pushed_body, foot_contacts):
        self.system = system
        self.ground_truth = ground_truth
        self.joint_torques = joint_torques
        self.applied_spatial_force = applied_spatial_force
        self.pushed_body = pushed_body
        self.foot_contacts = foot_contacts

    @classmethod
    @abc.abstractmethod
    def add_to(
        cls,
        builder,
        scenario: Scenario,
        description: RobotDescription,
        start: RobotStart,
        payload: Payload | None,
        pushes: bool,
    ) -> EnginePlant:
        """Adds the robot on the scenario's terrain at its plant time step,
        with `payload` welded to the body, starting at `start` (and the
        debris at its seeded places); with the applied_spatial_force input
        if `pushes`."""

    @abc.abstractmethod
    def add_imu(self, builder, config: ImuConfig):
        """Adds the simulated IMU on the body (cheetah3.world.simulated_sensors)
        with its body-motion inputs connected; its robot_state input is left
        to the world, and returned is the IMU system."""

    @abc.abstractmethod
    def add_live_view(self, builder, world_system, description: RobotDescription, meshcat, terrain) -> None:
        """Draws the robot (and the terrain's blocks) in `meshcat` from the
        ports of `world_system`, the built world in `builder`."""

    @abc.abstractmethod
    def robot_state(self, root_context) -> np.ndarray:
        """The robot state (37) held in the plant's part of `root_context`."""

    @abc.abstractmethod
    def set_robot_state(self, root_context, robot_state: np.ndarray) -> None:
        """Puts the robot in the plant's part of `root_context` at
        `robot_state` (37; the debris left where it is)."""


def engine_plant(physics: str) -> type[EnginePlant]:
    """The EnginePlant class of the engine named `physics` (one of
    PHYSICS_ENGINES)."""
    module, name = ENGINES[physics]
    return getattr(importlib.import_module(module), name)


__all__ = ["ENGINES", "PHYSICS_ENGINES", "EnginePlant", "RobotStart", "engine_plant"]
