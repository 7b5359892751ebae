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
    """Eq. 4 plus a Cartesian damping, foot_damping (N s/m), of each foot's
    velocity towards the velocity it has relative to the body while it
    stands still on the ground, as the MIT code's stance gains do. A foot on
    the ground moves that way already and feels nothing; one that slips, or
    leaves the ground while eq. 4 still pushes it (a leg out of reach at the
    end of a fast stance), is held back instead of whipping."""

    def __init__(self, foot_damping: float = 0.0):
        self.foot_damping = float(foot_damping)

    def torques(
        self,
        legs: LegState,
        rotation: np.ndarray,
        forces_world: np.ndarray,
        planted_velocities: np.ndarray | None = None,
    ) -> np.ndarray:
        """(n, 3) joint torques realising the planned forces (world, on the
        robot). planted_velocities: (n, 3) body-frame velocity of each foot
        relative to the body were it standing still, -R^T (v + omega x r)
        (m/s); None damps towards zero (a body at rest)."""
        torques = stance_leg_torques(legs.jacobians, rotation, forces_world, legs.coriolis_gravity)
        if self.foot_damping > 0:
            error = -legs.foot_velocities if planted_velocities is None else planted_velocities - legs.foot_velocities
            torques += self.foot_damping * np.einsum("lji,lj->li", legs.jacobians, error)
        return torques
