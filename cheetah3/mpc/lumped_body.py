"""The single rigid body the MPC plans for, and the map from the robot state
to its 13-state (Sec. III)."""

from __future__ import annotations

import dataclasses

import numpy as np

from cheetah3.controller_config import MpcConfig
from cheetah3.mpc import single_rigid_body as srb
from cheetah3.robot.robot_description import GRAVITY, RobotDescription, composite_rigid_body, planted_rigid_body
from cheetah3.robot.robot_state import RobotState, skew


@dataclasses.dataclass(frozen=True)
class LumpedBody:
    """mass (kg), inertia (3 x 3, body axes, about the CoM, kg m^2),
    center_of_mass (body frame, m: the CoM of the standing robot), gravity."""

    mass: float
    inertia: np.ndarray
    center_of_mass: np.ndarray
    gravity: float = GRAVITY

    @classmethod
    def from_model(cls, description: RobotDescription, config: MpcConfig) -> LumpedBody:
        """The model's rigid body at the standing pose (composite, or with
        the feet planted: config.lumped_inertia), with mass and inertia
        replaced by the configuration's where it sets them (as the paper's
        Table I does)."""
        standing = description.standing_joint_positions(description.nominal_body_height)
        lump = planted_rigid_body if config.lumped_inertia == "planted" else composite_rigid_body
        composite = lump(description, standing)
        mass = composite.mass if config.mass is None else config.mass
        if config.inertia is None:
            inertia = composite.inertia
        elif len(config.inertia) == 3:
            inertia = np.diag(config.inertia)
        else:
            raise ValueError(f"mpc.inertia: expected 3 values (Ixx, Iyy, Izz), got {len(config.inertia)}")
        if not mass > 0:
            raise ValueError(f"mpc.mass: must be positive, got {mass}")
        if np.any(np.linalg.eigvalsh(inertia) <= 0):
            raise ValueError("mpc.inertia: must be positive definite")
        return cls(float(mass), np.asarray(inertia, dtype=float), composite.center_of_mass)

    def state(self, robot: RobotState) -> np.ndarray:
        """The 13-state of eq. 17 for the robot state: Euler angles, CoM
        position and velocity (world), angular velocity (world), -g."""
        offset = robot.rotation @ self.center_of_mass
        com_velocity = robot.linear_velocity + skew(robot.angular_velocity) @ offset
        return srb.srb_state(robot.rpy, robot.position + offset, robot.angular_velocity, com_velocity, self.gravity)
