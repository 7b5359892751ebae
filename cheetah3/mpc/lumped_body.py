"""The single rigid body the MPC plans for, and the map from the robot state
to its 13-state (Sec. III)."""

from __future__ import annotations

import dataclasses

import numpy as np

from cheetah3.controller_config import MpcConfig
from cheetah3.mpc import single_rigid_body as srb
from cheetah3.robot.robot_description import GRAVITY, RobotDescription, composite_rigid_body, planted_rigid_body
from cheetah3.robot.robot_state import RobotState, skew

FOOT_BITS = 1 << np.arange(4)  # a set of feet as an integer: bit i for foot i


def stance_sets(contact_schedule: np.ndarray) -> np.ndarray:
    """(k,) the feet in stance at each step of a (k, 4) schedule, as integers
    (bit i: foot i), the index of LumpedBody.stance_inertias."""
    return (np.asarray(contact_schedule) > 0.5) @ FOOT_BITS


def _feet_of(stance: int) -> tuple[bool, ...]:
    return tuple(bool(stance >> foot & 1) for foot in range(4))


@dataclasses.dataclass(frozen=True)
class LumpedBody:
    """mass (kg), inertia (3 x 3, body axes, about the CoM, kg m^2: the
    standing robot's), center_of_mass (body frame, m: the CoM of the standing
    robot), gravity; stance_inertias (16, 3, 3): the inertia a moment on the
    body meets with each set of feet in stance (index: bit i for foot i;
    planted_rigid_body of those feet), or None: `inertia` whatever the
    feet do."""

    mass: float
    inertia: np.ndarray
    center_of_mass: np.ndarray
    gravity: float = GRAVITY
    stance_inertias: np.ndarray | None = None

    @classmethod
    def from_model(cls, description: RobotDescription, config: MpcConfig) -> LumpedBody:
        """The model's rigid body at the standing pose (composite, or with
        the feet in stance planted: config.lumped_inertia), with mass and
        inertia replaced by the configuration's where it sets them (as the
        paper's Table I does; a set inertia holds whatever the feet do)."""
        standing = description.standing_joint_positions(description.nominal_body_height)
        planted = config.lumped_inertia == "planted"
        composite = (planted_rigid_body if planted else composite_rigid_body)(description, standing)
        mass = composite.mass if config.mass is None else config.mass
        stance_inertias = None
        if config.inertia is None:
            inertia = composite.inertia
            if planted:
                stance_inertias = np.array(
                    [planted_rigid_body(description, standing, _feet_of(stance)).inertia for stance in range(16)]
                )
        elif len(config.inertia) == 3:
            inertia = np.diag(config.inertia)
        else:
            raise ValueError(f"mpc.inertia: expected 3 values (Ixx, Iyy, Izz), got {len(config.inertia)}")
        if not mass > 0:
            raise ValueError(f"mpc.mass: must be positive, got {mass}")
        if np.any(np.linalg.eigvalsh(inertia) <= 0):
            raise ValueError("mpc.inertia: must be positive definite")
        return cls(
            float(mass), np.asarray(inertia, dtype=float), composite.center_of_mass, stance_inertias=stance_inertias
        )

    def inertias(self, contact_schedule: np.ndarray) -> np.ndarray:
        """(k, 3, 3): the inertia that each step of a (k, 4) contact schedule
        meets (its feet in stance planted, the others turning with the body;
        see stance_inertias)."""
        schedule = np.asarray(contact_schedule) > 0.5
        if self.stance_inertias is None:
            return np.broadcast_to(self.inertia, (len(schedule), 3, 3))
        return self.stance_inertias[stance_sets(schedule)]

    def state(self, robot: RobotState) -> np.ndarray:
        """The 13-state of eq. 17 for the robot state: Euler angles, CoM
        position and velocity (world), angular velocity (world), -g."""
        offset = robot.rotation @ self.center_of_mass
        com_velocity = robot.linear_velocity + skew(robot.angular_velocity) @ offset
        return srb.srb_state(robot.rpy, robot.position + offset, robot.angular_velocity, com_velocity, self.gravity)
