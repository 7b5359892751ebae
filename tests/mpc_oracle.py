"""A straightforward Python transcription of the MPC's model and condensed
QP (the paper's Sec. III and IV-C/D, eq. 16-17 and 25-32), kept as the
oracle the compiled core (core/src/condensed_qp.cpp, which the controller
uses) is tested against: dense matrices formed as the paper writes them,
the exact zero-order hold through the matrix exponential beside the closed
form."""

from __future__ import annotations

import functools
import math

import numpy as np
import scipy.linalg

from cheetah3.mpc.condensed_qp import stance_columns
from cheetah3.mpc.single_rigid_body import (
    ANGULAR_VELOCITY,
    COM_POSITION,
    GRAVITY_STATE,
    LINEAR_VELOCITY,
    ORIENTATION,
    STATE_SIZE,
)
from cheetah3.robot.robot_state import rotation_z


def heading_frame(yaw: float) -> np.ndarray:
    """(13 x 13) the state in the heading frame of psi (the world turned by
    the yaw): the CoM position, angular and linear velocity turned by
    Rz(psi)^T; the Euler angles and the gravity state as they are (the
    frame the core's cost weighs the state in)."""
    frame = np.eye(STATE_SIZE)
    turn = rotation_z(yaw).T
    for block in (COM_POSITION, ANGULAR_VELOCITY, LINEAR_VELOCITY):
        frame[block, block] = turn
    return frame


def objective(planner, x0, reference, contact_schedule, foot_positions_relative, dt, forces) -> float:
    """The cost of eq. 28 of a force plan (k, 4, 3) for the problem that
    `planner.solve` (a CondensedForcePlanner) takes, the states predicted by
    the core's A_qp, B_qp and weighed in the heading frame of the
    reference's average yaw (swing-foot forces are ignored, as in the QP)."""
    contact_schedule = np.asarray(contact_schedule, dtype=float)
    columns = stance_columns(contact_schedule)
    A_qp, B_qp = planner.prediction_matrices(reference, foot_positions_relative, dt, columns, contact_schedule)
    u = np.asarray(forces, dtype=float).ravel()[columns]
    error = A_qp @ x0 + B_qp @ u - reference.ravel()
    yaw = ORIENTATION.start + 2
    error = (error.reshape(-1, STATE_SIZE) @ heading_frame(float(np.mean(reference[:, yaw]))).T).ravel()
    weights = np.tile(np.append(np.asarray(planner.config.state_weights, dtype=float), 0.0), len(reference))
    return float(error @ (weights * error) + planner.config.force_weight * u @ u)


def skew(vector: np.ndarray) -> np.ndarray:
    """[v]x, the matrix with [v]x y = v x y."""
    x, y, z = vector
    return np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])


def continuous_state_matrix(yaw: float) -> np.ndarray:
    """A_c(psi) of eq. 16-17 (13 x 13): Theta_dot = Rz(psi)^T omega (eq. 12),
    p_dot = pdot, and pddot_z driven by the gravity state."""
    A = _STATE_MATRIX_WITHOUT_YAW.copy()
    c, s = math.cos(yaw), math.sin(yaw)
    A[0, 6], A[0, 7], A[1, 6], A[1, 7] = c, s, -s, c  # Rz(psi)^T
    return A


# A_c with the Rz^T block left for the yaw: p_dot = pdot, pddot_z = -g, omega_z -> yaw rate
_STATE_MATRIX_WITHOUT_YAW = np.zeros((STATE_SIZE, STATE_SIZE))
_STATE_MATRIX_WITHOUT_YAW[COM_POSITION, LINEAR_VELOCITY] = np.eye(3)
_STATE_MATRIX_WITHOUT_YAW[11, GRAVITY_STATE] = 1.0
_STATE_MATRIX_WITHOUT_YAW[2, 8] = 1.0


def continuous_input_matrix(
    yaw: float, foot_positions_relative: np.ndarray, mass: float, inertia_body: np.ndarray
) -> np.ndarray:
    """B_c(r_1..r_n, psi) of eq. 16-17 (13 x 3n).

    Args:
      yaw: psi (rad), used for the world inertia of eq. 15.
      foot_positions_relative: (n, 3) r_i, from the centre of mass to foot i,
        world frame (m).
      mass: m (kg).
      inertia_body: I_B (3 x 3) about the centre of mass, body axes (kg m^2).
    """
    yaw_rotation = rotation_z(yaw)
    inertia_world_inverse = np.linalg.inv(yaw_rotation @ inertia_body @ yaw_rotation.T)
    num_feet = len(foot_positions_relative)
    B = np.zeros((STATE_SIZE, 3 * num_feet))
    for i, r in enumerate(foot_positions_relative):
        B[ANGULAR_VELOCITY, 3 * i : 3 * i + 3] = inertia_world_inverse @ skew(r)
        B[LINEAR_VELOCITY, 3 * i : 3 * i + 3] = np.eye(3) / mass
    return B


def continuous_input_matrices(
    yaws: np.ndarray, foot_positions_relative: np.ndarray, mass: float, inertia_body_inverse: np.ndarray
) -> np.ndarray:
    """B_c of every horizon step at once, (k, 13, 3n): the same matrices as
    `continuous_input_matrix` for yaws (k,) and feet r (k, n, 3), with
    I_world^-1 = Rz I_B^-1 Rz^T (eq. 15)."""
    k, num_feet, _ = foot_positions_relative.shape
    cos, sin = np.cos(yaws), np.sin(yaws)
    yaw_rotations = np.zeros((k, 3, 3))
    yaw_rotations[:, 0, 0], yaw_rotations[:, 0, 1] = cos, -sin
    yaw_rotations[:, 1, 0], yaw_rotations[:, 1, 1] = sin, cos
    yaw_rotations[:, 2, 2] = 1.0
    inertia_world_inverse = yaw_rotations @ inertia_body_inverse @ yaw_rotations.transpose(0, 2, 1)
    skews = (foot_positions_relative @ _SKEW_OF_VECTOR).reshape(k, num_feet, 3, 3)
    B = np.zeros((k, STATE_SIZE, 3 * num_feet))
    angular = inertia_world_inverse[:, None] @ skews  # (k, n, 3, 3)
    B[:, ANGULAR_VELOCITY, :] = angular.transpose(0, 2, 1, 3).reshape(k, 3, 3 * num_feet)
    B[:, LINEAR_VELOCITY, :] = np.tile(np.eye(3) / mass, num_feet)
    return B


# r @ _SKEW_OF_VECTOR is [r]x (see `skew`) flattened row-major, for (..., 3) r
_SKEW_OF_VECTOR = np.array(
    [
        [0.0, 0.0, 0.0, 0.0, 0.0, -1.0, 0.0, 1.0, 0.0],  # x
        [0.0, 0.0, 1.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0],  # y
        [0.0, -1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0],  # z
    ]
)


def zero_order_hold(A_c: np.ndarray, B_c: np.ndarray, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """Exact discretisation through the matrix exponential of the extended
    system of eq. 25: exp(dt [[A, B], [0, 0]]) = [[A_d, B_d], [0, I]]."""
    n, m = B_c.shape
    extended = np.zeros((n + m, n + m))
    extended[:n, :n] = A_c
    extended[:n, n:] = B_c
    transition = scipy.linalg.expm(extended * dt)
    return transition[:n, :n], transition[:n, n:]


def zero_order_hold_nilpotent(A_c: np.ndarray, B_c: np.ndarray, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """The same discretisation as `zero_order_hold`, in closed form for the
    model of eq. 16: its extended matrix M satisfies M^3 = 0 (orientation and
    position are integrators of states that only the input drives), so
    exp(M dt) = I + M dt + M^2 dt^2 / 2 exactly. About 50x cheaper than expm.
    B_c may be one matrix or a stack (k, 13, m) of them."""
    A_d = np.eye(A_c.shape[0]) + A_c * dt + (A_c @ A_c) * (0.5 * dt * dt)
    B_d = B_c * dt + (A_c @ B_c) * (0.5 * dt * dt)
    return A_d, B_d


def transition_powers(A_c: np.ndarray, dt: float, count: int) -> np.ndarray:
    """A_d^0 .. A_d^count (count + 1, 13, 13) of the zero-order hold of
    `zero_order_hold_nilpotent`, in closed form: A_c^3 = 0 for the model of
    eq. 16, so A_d^j = exp(A_c j dt) = I + A_c j dt + A_c^2 (j dt)^2 / 2."""
    elapsed = dt * np.arange(count + 1)
    powers = np.multiply.outer(elapsed, A_c)
    powers += np.multiply.outer(0.5 * elapsed * elapsed, A_c @ A_c)
    diagonal = np.arange(A_c.shape[0])
    powers[:, diagonal, diagonal] += 1.0
    return powers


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
    heading_frame; None: as it is)."""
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
