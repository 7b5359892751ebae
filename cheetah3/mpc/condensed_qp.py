"""The condensed QP of the paper (Sec. IV-D, eq. 27-32).

With x_{i+1} = A x_i + B_i u_i over a horizon of k steps, the stacked states
are X = A_qp x0 + B_qp U (eq. 27) and the cost (eq. 28) becomes
1/2 U^T H U + U^T g with H = 2 (B_qp^T L B_qp + K) (eq. 31) and
g = 2 B_qp^T L (A_qp x0 - x_ref) (eq. 32). Columns of B_qp that belong to feet
in swing are dropped before forming H and g, which removes those force
variables from the problem altogether.
"""

from __future__ import annotations

import functools

import numpy as np


def condensed_prediction(
    A: np.ndarray,
    B_steps: np.ndarray,
    columns: np.ndarray | None = None,
    powers: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """A_qp (k n x n) and B_qp (k n x k m) of eq. 27.

    Args:
      A: the discrete state matrix (n x n), the same for every step.
      B_steps: (k, n, m) the discrete input matrix of each step.
      columns: if given, only these columns of B_qp are formed and returned
        (k n x len(columns)), e.g. the stance forces of `stance_columns`.
      powers: A^0 .. A^k (k + 1, n, n), if the caller has them (in closed
        form, say); else they are formed from A.

    Block row i of A_qp is A^(i+1); block (i, j) of B_qp is A^(i-j) B_j for
    j <= i and zero above the diagonal. Each kept column of B_qp is A^d b for
    the lags d = i - j of its rows, in one batched product over all lags
    rather than k block products.
    """
    k, n, m = B_steps.shape
    if powers is None:
        powers = np.empty((k + 1, n, n))
        powers[0] = np.eye(n)
        for i in range(k):
            np.matmul(A, powers[i], out=powers[i + 1])
    A_qp = powers[1:].reshape(k * n, n)
    columns = np.arange(k * m) if columns is None else np.asarray(columns, dtype=np.int64)
    steps, inputs, gather = _lag_indices(k, n, m, columns.tobytes())
    # A^0 .. A^(k-1) and, at index k, a zero block for the blocks above the diagonal
    lagged_powers = np.concatenate([powers[:k], np.zeros((1, n, n))])
    propagated = lagged_powers @ B_steps[steps, :, inputs].T  # (k + 1, n, c): A^d b for every lag d
    return A_qp, np.take(propagated, gather)


@functools.lru_cache(maxsize=4096)
def _lag_indices(k: int, n: int, m: int, columns_bytes: bytes) -> tuple[np.ndarray, ...]:
    """For the columns of B_qp (int64 bytes): their step j and input, and
    where entry (i n + a, c) of B_qp lies in the propagated columns
    (k + 1, n, c): at lag i - j, or in the zero block k where i < j. Gait
    schedules repeat, so these repeat."""
    columns = np.frombuffer(columns_bytes, dtype=np.int64)
    count = len(columns)
    steps, inputs = np.divmod(columns, m)
    lags = np.arange(k)[:, None] - steps[None, :]  # (k, c)
    lag_rows = np.where(lags >= 0, lags, k)
    gather = (lag_rows[:, None, :] * n + np.arange(n)[None, :, None]) * count + np.arange(count)
    return steps, inputs, gather.reshape(k * n, count)


def condensed_cost(
    A_qp: np.ndarray,
    B_qp: np.ndarray,
    x0: np.ndarray,
    x_ref: np.ndarray,
    state_weights: np.ndarray,
    force_weights: np.ndarray | float,
    state_frame: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """H and g of eq. 31-32 for L = diag(state_weights) (length k n) and
    K = diag(force_weights) (one per column of B_qp, or one for all), the
    weights on each step's state turned by `state_frame` (n x n, the MPC's
    single_rigid_body.heading_frame; None: as it is)."""
    free_error = A_qp @ x0 - x_ref
    if state_frame is not None:
        n = len(state_frame)
        B_qp = (state_frame @ B_qp.reshape(-1, n, B_qp.shape[1])).reshape(B_qp.shape)
        free_error = (free_error.reshape(-1, n) @ state_frame.T).ravel()
    return condensed_hessian_and_gradient(B_qp, free_error, state_weights, force_weights)


def condensed_hessian_and_gradient(
    B_qp: np.ndarray,
    free_error: np.ndarray,
    state_weights: np.ndarray,
    force_weights: np.ndarray | float,
) -> tuple[np.ndarray, np.ndarray]:
    """H and g of eq. 31-32 given the unforced error A_qp x0 - x_ref. Rows
    of zero weight (x, y, gravity, ...) add nothing and are left out."""
    rows = np.flatnonzero(state_weights)
    B_weighted_rows = B_qp[rows]
    weighted = B_weighted_rows.T * state_weights[rows]
    H = weighted @ B_weighted_rows
    H.flat[:: len(H) + 1] += force_weights
    H *= 2.0
    g = weighted @ free_error[rows]
    g *= 2.0
    return H, g


def stance_columns(contact_schedule: np.ndarray) -> np.ndarray:
    """Indices of the force variables (3 per foot per step, step-major) of
    the feet in stance; `contact_schedule` is (k, n_feet) of 0/1."""
    steps, feet = np.nonzero(np.asarray(contact_schedule) > 0.5)
    base = 3 * (steps * contact_schedule.shape[1] + feet)
    return (base[:, None] + np.arange(3)).ravel()
