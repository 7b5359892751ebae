"""The condensed QP of the paper (Sec. IV-D, eq. 27-32), as the compiled
core computes it (core/src/condensed_qp.cpp, the one definition of the MPC's
cost and dynamics; a Python transcription is tests/mpc_oracle.py).

With x_{i+1} = A x_i + B_i u_i over a horizon of k steps, the stacked states
are X = A_qp x0 + B_qp U (eq. 27) and the cost (eq. 28) becomes
1/2 U^T H U + U^T g with H = 2 (B_qp^T L B_qp + K) (eq. 31) and
g = 2 B_qp^T L (A_qp x0 - x_ref) (eq. 32), L weighing each step's state in
the heading frame of A_c's yaw (the CoM position, angular and linear
velocity turned by Rz(psi)^T, so that the cost is the same whichever way
the robot faces). Columns of B_qp that belong to feet in swing are
dropped, which removes those force variables from the problem altogether.

Each function takes the horizon's model (CondensedHorizon) and
`force_scale`, the newtons per unit of the decision variables U.
"""

from __future__ import annotations

import dataclasses
import functools

import numpy as np

from cheetah3 import _core
from cheetah3.mpc.single_rigid_body import STATE_SIZE

NUM_FEET = 4


@dataclasses.dataclass(frozen=True)
class CondensedHorizon:
    """The model over the horizon: the yaws (k,) of each step's world
    inertia (eq. 15) and `state_yaw`, the yaw of A_c (None: their average,
    Sec. IV-C); the feet r (k, 4, 3) from the CoM of each step, world (m);
    the kept force columns (`stance_columns`); the body's mass (kg) and
    inverse body inertia (3 x 3, kg^-1 m^-2); the MPC step dt (s)."""

    yaws: np.ndarray
    foot_positions_relative: np.ndarray
    columns: np.ndarray
    mass: float
    inertia_body_inverse: np.ndarray
    dt: float
    state_yaw: float | None = None

    def arguments(self, x0, reference, state_weights, force_weight: float, force_scale: float) -> tuple:
        """The core's arguments (x0, the reference and the weights None: zeros)."""
        yaws = np.ascontiguousarray(self.yaws, dtype=float)
        return (
            np.zeros(STATE_SIZE) if x0 is None else np.ascontiguousarray(x0, dtype=float),
            np.zeros((len(yaws), STATE_SIZE)) if reference is None else np.ascontiguousarray(reference, dtype=float),
            yaws,
            # the mean's sum and division (ndarray.mean's, without its Python wrapper)
            float(np.add.reduce(yaws) / len(yaws) if self.state_yaw is None else self.state_yaw),
            np.ascontiguousarray(self.foot_positions_relative, dtype=float),
            np.ascontiguousarray(self.columns, dtype=np.int64),
            float(self.mass),
            np.ascontiguousarray(self.inertia_body_inverse, dtype=float),
            float(self.dt),
            np.zeros(STATE_SIZE) if state_weights is None else np.ascontiguousarray(state_weights, dtype=float),
            float(force_weight),
            float(force_scale),
        )


def condensed_cost(
    horizon: CondensedHorizon,
    x0: np.ndarray,
    reference: np.ndarray,
    state_weights: np.ndarray,
    force_weight: float,
    force_scale: float = 1.0,
) -> tuple[np.ndarray, np.ndarray]:
    """H (c x c) and g (c) of eq. 31-32 for the present state x0 (13) and the
    reference (k, 13) of steps 1..k; L = diag(state_weights) (13, the same
    every step, 0 for the gravity state) and K = force_weight I, in the
    variables U = f / force_scale."""
    return _core.condensed_cost(*horizon.arguments(x0, reference, state_weights, force_weight, force_scale))


def condensed_prediction(horizon: CondensedHorizon, force_scale: float = 1.0) -> tuple[np.ndarray, np.ndarray]:
    """A_qp (13k x 13) and B_qp (13k x c) of eq. 27: block row i of A_qp is
    A^(i+1); block (i, j) of B_qp is A^(i-j) B_j for j <= i."""
    return _core.condensed_prediction(*horizon.arguments(None, None, None, 0.0, force_scale))


def condensed_gradient_maps(
    horizon: CondensedHorizon, state_weights: np.ndarray, force_scale: float = 1.0
) -> tuple[np.ndarray, np.ndarray]:
    """G_x (c x 13) and G_ref (c x 13k): the gradient of eq. 32 is
    g = G_x x0 + G_ref vec(x_ref), so that where no constraint is active
    the plan U = -H^-1 g is a linear law in the state and the reference."""
    return _core.condensed_gradient_maps(*horizon.arguments(None, None, state_weights, 0.0, force_scale))


def stance_columns(contact_schedule: np.ndarray) -> np.ndarray:
    """Indices of the force variables (3 per foot per step, step-major) of
    the feet in stance; `contact_schedule` is (k, 4) of 0/1. Read-only (the
    same array for the same schedule: gait schedules repeat)."""
    schedule = np.asarray(contact_schedule) > 0.5
    return _stance_columns(schedule.tobytes(), schedule.shape)


@functools.lru_cache(maxsize=4096)
def _stance_columns(schedule_bytes: bytes, shape: tuple[int, ...]) -> np.ndarray:
    steps, feet = np.nonzero(np.frombuffer(schedule_bytes, dtype=bool).reshape(shape))
    base = 3 * (steps * shape[1] + feet)
    columns = (base[:, None] + np.arange(3)).ravel().astype(np.int64)
    columns.flags.writeable = False
    return columns
