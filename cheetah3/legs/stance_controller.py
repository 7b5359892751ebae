"""Ground-force control of Sec. II-E (eq. 4), computed by the compiled core
(the per-tick LegController calls it there; this is its Python face)."""

from __future__ import annotations

import numpy as np

from cheetah3 import _core
from cheetah3.robot.leg_kinematics import LegState


def stance_leg_torques(
    legs: LegState,
    rotation: np.ndarray,
    forces_world: np.ndarray,
    planted_velocities: np.ndarray | None = None,
    foot_damping: float = 0.0,
) -> np.ndarray:
    """(4, 3) joint torques tau_i = C_i qdot_i + G_i - J_i^T R^T f_i that make
    foot i push on the ground so that the ground pushes back on the robot
    with f_i (world frame, as planned by the MPC): eq. 4 of the paper, whose
    f is the force the foot applies (here the reaction on the robot, hence
    the sign), plus the leg's own Coriolis and gravity torque (without it the
    leg's weight, 3.6 kg on the Cheetah 3, shifts the realised foot force by
    J^-T G, about 7 N per foot when standing).

    With foot_damping d (N s/m) it adds d J^T (v_planted - v), a Cartesian
    damping of each foot towards the velocity it has relative to the body
    while it stands still, as the MIT code's stance gains do: a foot on the
    ground feels nothing; one that slips, or leaves the ground while eq. 4
    still pushes it, is held back instead of whipping. planted_velocities:
    (4, 3) body-frame -R^T (v + omega x r) (m/s); None damps towards zero."""
    planted = np.zeros((4, 3)) if planted_velocities is None else np.asarray(planted_velocities, dtype=float)
    return _core.stance_leg_torques(
        legs.jacobians,
        legs.foot_velocities,
        legs.coriolis_gravity,
        np.asarray(rotation, dtype=float),
        np.asarray(forces_world, dtype=float),
        planted,
        float(foot_damping),
    )
