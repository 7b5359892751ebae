"""Swing-leg control of Sec. II-D: eq. 1 with the feedforward of eq. 2 and
the gain scaling of eq. 3, for all legs at once (body-frame quantities)."""

from __future__ import annotations

import numpy as np

from cheetah3.robot.leg_kinematics import LegState


def swing_gains(
    operational_space_inertias: np.ndarray, natural_frequency: np.ndarray, damping_ratio: float
) -> tuple[np.ndarray, np.ndarray]:
    """Diagonal Kp = omega^2 Lambda_ii (eq. 3) and Kd = 2 zeta omega Lambda_ii,
    each (n, 3), from the (n, 3, 3) operational-space inertias."""
    apparent_mass = np.diagonal(operational_space_inertias, axis1=1, axis2=2)
    omega = np.asarray(natural_frequency, dtype=float)
    return omega**2 * apparent_mass, 2.0 * damping_ratio * omega * apparent_mass


def swing_leg_torques(
    legs: LegState,
    position_reference: np.ndarray,
    velocity_reference: np.ndarray,
    acceleration_reference: np.ndarray,
    natural_frequency: np.ndarray,
    damping_ratio: float,
) -> np.ndarray:
    """(n, 3) joint torques of eq. 1:
    tau = J^T [Kp (p_ref - p) + Kd (v_ref - v)] + tau_ff, with
    tau_ff = J^T Lambda (a_ref - Jdot qdot) + C qdot + G (eq. 2).

    References are foot position, velocity and acceleration relative to the
    body, in body coordinates."""
    kp, kd = swing_gains(legs.operational_space_inertias, natural_frequency, damping_ratio)
    feedback = kp * (position_reference - legs.foot_positions) + kd * (velocity_reference - legs.foot_velocities)
    desired = np.einsum("lij,lj->li", legs.operational_space_inertias, acceleration_reference - legs.bias_accelerations)
    return np.einsum("lji,lj->li", legs.jacobians, feedback + desired) + legs.coriolis_gravity


class SwingLegController:
    """Eq. 1-3 with one configuration of natural frequency and damping ratio
    for every gait (cheetah3.controller_config.SwingConfig)."""

    def __init__(self, natural_frequency: np.ndarray, damping_ratio: float):
        self.natural_frequency = np.asarray(natural_frequency, dtype=float)
        self.damping_ratio = float(damping_ratio)

    def torques(
        self,
        legs: LegState,
        position_reference: np.ndarray,
        velocity_reference: np.ndarray,
        acceleration_reference: np.ndarray,
    ) -> np.ndarray:
        """(n, 3) joint torques tracking body-frame foot references."""
        return swing_leg_torques(
            legs,
            position_reference,
            velocity_reference,
            acceleration_reference,
            self.natural_frequency,
            self.damping_ratio,
        )
