"""Force constraints of the paper (Sec. IV-A, eq. 22-24) for the feet in
stance: f_min <= f_z <= f_max and the square friction pyramid
|f_x| <= mu f_z, |f_y| <= mu f_z."""

from __future__ import annotations

import numpy as np
import scipy.sparse


def friction_pyramid_block(mu: float, f_min: float, f_max: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The 5 x 3 constraint block of one foot and its lower and upper bounds:
    rows f_x - mu f_z <= 0, f_x + mu f_z >= 0, f_y - mu f_z <= 0,
    f_y + mu f_z >= 0, f_min <= f_z <= f_max."""
    C = np.array(
        [
            [1.0, 0.0, -mu],
            [1.0, 0.0, mu],
            [0.0, 1.0, -mu],
            [0.0, 1.0, mu],
            [0.0, 0.0, 1.0],
        ]
    )
    lower = np.array([-np.inf, 0.0, -np.inf, 0.0, f_min])
    upper = np.array([0.0, np.inf, 0.0, np.inf, f_max])
    return C, lower, upper


def friction_pyramid(num_forces: int, mu: float, f_min: float, f_max: float):
    """Block-diagonal constraints (eq. 30) for `num_forces` stance-foot forces
    stacked as [f_1; f_2; ...]: returns (C as a scipy CSC matrix, lower, upper)."""
    block, lower, upper = friction_pyramid_block(mu, f_min, f_max)
    C = scipy.sparse.block_diag([block] * num_forces, format="csc")
    return C, np.tile(lower, num_forces), np.tile(upper, num_forces)


def satisfies_friction_pyramid(forces: np.ndarray, mu: float, f_min: float, f_max: float, tolerance: float = 1e-6):
    """True when every row of `forces` (n x 3) meets eq. 22-24."""
    forces = np.atleast_2d(forces)
    fz = forces[:, 2]
    return bool(
        np.all(fz >= f_min - tolerance)
        and np.all(fz <= f_max + tolerance)
        and np.all(np.abs(forces[:, 0]) <= mu * fz + tolerance)
        and np.all(np.abs(forces[:, 1]) <= mu * fz + tolerance)
    )
