"""Swing-leg control of Sec. II-D: eq. 1 with the feedforward of eq. 2 and
the gain scaling of eq. 3, computed by the compiled core (the per-tick
LegController calls it there; this is its Python face)."""

from __future__ import annotations

import numpy as np

from cheetah3 import _core
from cheetah3.robot.leg_kinematics import LegState


def swing_leg_torques(
    legs: LegState,
    position_reference: np.ndarray,
    velocity_reference: np.ndarray,
    acceleration_reference: np.ndarray,
    natural_frequency: np.ndarray,
    damping_ratio: float,
) -> np.ndarray:
    """(4, 3) joint torques of eq. 1:
    tau = J^T [Kp (p_ref - p) + Kd (v_ref - v)] + tau_ff, with
    tau_ff = J^T Lambda (a_ref - Jdot qdot) + C qdot + G (eq. 2) and the
    diagonal gains Kp = omega^2 Lambda_ii, Kd = 2 zeta omega Lambda_ii (eq. 3).

    References are foot position, velocity and acceleration relative to the
    body, in body coordinates."""
    return _core.swing_leg_torques(
        legs.jacobians,
        legs.operational_space_inertias,
        legs.foot_positions,
        legs.foot_velocities,
        legs.bias_accelerations,
        legs.coriolis_gravity,
        np.asarray(position_reference, dtype=float),
        np.asarray(velocity_reference, dtype=float),
        np.asarray(acceleration_reference, dtype=float),
        np.asarray(natural_frequency, dtype=float),
        float(damping_ratio),
    )
