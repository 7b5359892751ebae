"""The MPC's feedback law where no constraint is active, as a linear gain,
and the closed loop it makes with the discrete single-rigid-body model.

Without active constraints the condensed QP (eq. 29) is solved by
U* = -H^-1 g, and g (eq. 32) is linear in x0 and x_ref, so the first step's
forces are u0 = -K x0 + K_ref x_ref. With the plan applied for one MPC step
(zero-order hold, eq. 26) the closed loop is x+ = (A - B K) x + B K_ref x_ref.
"""

import dataclasses

import numpy as np

from cheetah3.controller_config import MpcConfig
from cheetah3.mpc import single_rigid_body as srb
from cheetah3.mpc.condensed_qp import CondensedHorizon, condensed_cost, condensed_gradient_maps, stance_columns

# Modes the standing MPC leaves alone by design: the gravity state, and x, y
# and yaw, which Table I does not weigh (only yaw rate and velocity).
NEUTRAL_STATES = (
    srb.ORIENTATION.start + 2,
    srb.COM_POSITION.start,
    srb.COM_POSITION.start + 1,
    srb.GRAVITY_STATE,
)


@dataclasses.dataclass
class InteriorFeedback:
    """K (m x 13) and K_ref (m x 13k) for the m first-step stance forces,
    and the discrete model (A, B) of the first step, with B restricted to
    those forces."""

    K: np.ndarray
    K_ref: np.ndarray
    A: np.ndarray
    B: np.ndarray

    def closed_loop(self) -> np.ndarray:
        """A - B K, the closed-loop state matrix at the MPC step."""
        return self.A - self.B @ self.K

    def spectral_radius(self) -> float:
        """Largest |eigenvalue| of the closed loop once the neutral modes
        (gravity state, x, y, yaw) are removed."""
        keep = [i for i in range(srb.STATE_SIZE) if i not in NEUTRAL_STATES]
        closed = self.closed_loop()[np.ix_(keep, keep)]
        return float(np.max(np.abs(np.linalg.eigvals(closed))))


def interior_feedback(
    config: MpcConfig,
    mass: float,
    inertia_body: np.ndarray,
    foot_positions: np.ndarray,
    contact_schedule: np.ndarray,
    dt: float,
    yaw: float = 0.0,
    step: int = 0,
) -> InteriorFeedback:
    """The unconstrained MPC law for feet at `foot_positions` from the CoM
    (world frame: (n, 3) held over the horizon, or (k, n, 3) per step, as
    ConvexMpc gives them) and a (k, n) contact schedule. step: the horizon
    step whose stance forces K and K_ref give (0, the first: the forces
    applied; 1 the next, which the leg controller applies in the last tick of
    a step, before the next plan reaches it)."""
    k = len(contact_schedule)
    foot_positions = np.asarray(foot_positions, dtype=float)
    if foot_positions.ndim == 2:
        foot_positions = np.repeat(foot_positions[None], k, axis=0)
    num_feet = foot_positions.shape[1]
    yaws = np.full(k, float(yaw))
    inertia_inverse = np.linalg.inv(inertia_body)
    columns = stance_columns(contact_schedule)
    horizon = CondensedHorizon(yaws, foot_positions, columns, mass, inertia_inverse, dt)
    weights = np.append(config.state_weights, 0.0)
    # the condensed cost and its gradient's maps of the core, the MPC's own
    # (U = -H^-1 g with g = G_x x0 + G_ref x_ref), L in the heading frame of yaw
    H, _ = condensed_cost(horizon, None, None, weights, config.force_weight)
    G_x, G_ref = condensed_gradient_maps(horizon, weights)
    first = np.flatnonzero((columns >= 3 * num_feet * step) & (columns < 3 * num_feet * (step + 1)))
    K = np.linalg.solve(H, G_x)[first]
    K_ref = -np.linalg.solve(H, G_ref)[first]
    A, B = srb.model(yaw, foot_positions[step], mass, inertia_body, dt)
    return InteriorFeedback(K=K, K_ref=K_ref, A=A, B=B[:, columns[first] - 3 * num_feet * step])
