"""Ground-force control of Sec. II-E (eq. 4)."""

from __future__ import annotations

import numpy as np

from cheetah3.robot.leg_kinematics import LegState


def stance_leg_torques(
    jacobians: np.ndarray, rotation: np.ndarray, forces_world: np.ndarray, coriolis_gravity: np.ndarray
) -> np.ndarray:
    """(n, 3) joint torques tau_i = -J_i^T R^T f_i + C_i qdot_i + G_i that make
    foot i push on the ground so that the ground pushes back on the robot
    with f_i (world frame, as planned by the MPC).

    Eq. 4 of the paper, whose f is the force the foot applies (here f is the
    reaction on the robot, hence the sign), plus the leg's own Coriolis and
    gravity torque: without it the leg's weight (3.6 kg with rotors on the
    Cheetah 3) shifts the realised foot force by J^-T G, about 7 N sideways
    and forwards per foot when standing."""
    forces_body = forces_world @ rotation  # rows are R^T f_i
    return coriolis_gravity - np.einsum("lji,lj->li", jacobians, forces_body)


class StanceController:
    """Eq. 4 plus an optional Cartesian damping of the foot velocity relative
    to the body, foot_damping (N s/m), as the MIT code adds in stance."""

    def __init__(self, foot_damping: float = 0.0):
        self.foot_damping = float(foot_damping)

    def torques(self, legs: LegState, rotation: np.ndarray, forces_world: np.ndarray) -> np.ndarray:
        """(n, 3) joint torques realising the planned forces (world, on the robot)."""
        torques = stance_leg_torques(legs.jacobians, rotation, forces_world, legs.coriolis_gravity)
        if self.foot_damping > 0:
            torques -= self.foot_damping * np.einsum("lji,lj->li", legs.jacobians, legs.foot_velocities)
        return torques
