"""The condensed QP of the paper (Sec. IV-D, eq. 27-32).

With x_{i+1} = A x_i + B_i u_i over a horizon of k steps, the stacked states
are X = A_qp x0 + B_qp U (eq. 27) and the cost (eq. 28) becomes
1/2 U^T H U + U^T g with H = 2 (B_qp^T L B_qp + K) (eq. 31) and
g = 2 B_qp^T L (A_qp x0 - x_ref) (eq. 32). Columns of B_qp that belong to feet
in swing are dropped before forming H and g, which removes those force
variables from the problem altogether.
"""

from __future__ import annotations

import numpy as np


def condensed_prediction(A: np.ndarray, B_steps: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """A_qp (k n x n) and B_qp (k n x k m) of eq. 27.

    Args:
      A: the discrete state matrix (n x n), the same for every step.
      B_steps: (k, n, m) the discrete input matrix of each step.

    Block row i of A_qp is A^(i+1); block (i, j) of B_qp is A^(i-j) B_j for
    j <= i and zero above the diagonal.
    """
    k, n, m = B_steps.shape
    powers = np.empty((k + 1, n, n))
    powers[0] = np.eye(n)
    for i in range(k):
        powers[i + 1] = A @ powers[i]
    A_qp = powers[1:].reshape(k * n, n)
    B_qp = np.zeros((k * n, k * m))
    for j in range(k):
        # column block j: A^0 B_j, A^1 B_j, ... down the rows i >= j
        B_qp[j * n :, j * m : (j + 1) * m] = (powers[: k - j] @ B_steps[j]).reshape((k - j) * n, m)
    return A_qp, B_qp


def condensed_cost(
    A_qp: np.ndarray,
    B_qp: np.ndarray,
    x0: np.ndarray,
    x_ref: np.ndarray,
    state_weights: np.ndarray,
    force_weights: np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:
    """H and g of eq. 31-32 for diagonal L = diag(state_weights) (length k n)
    and K = diag(force_weights) (one per column of B_qp)."""
    weighted = B_qp.T * state_weights
    H = 2.0 * (weighted @ B_qp + np.diag(force_weights))
    g = 2.0 * weighted @ (A_qp @ x0 - x_ref)
    return H, g


def stance_columns(contact_schedule: np.ndarray) -> np.ndarray:
    """Indices of the force variables (3 per foot per step, step-major) of
    the feet in stance; `contact_schedule` is (k, n_feet) of 0/1."""
    steps, feet = np.nonzero(np.asarray(contact_schedule) > 0.5)
    base = 3 * (steps * contact_schedule.shape[1] + feet)
    return (base[:, None] + np.arange(3)).ravel()
