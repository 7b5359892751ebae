"""The single-rigid-body model of the paper (Sec. III) and its zero-order-hold
discretisation (Sec. IV-C).

State x (13) = [Theta (roll, pitch, yaw), p (3), omega (3, world), pdot (3),
-g], with the constant gravity state of eq. 17. Input u (3n) = the world-frame
ground reaction forces f_i on the robot, foot by foot.
"""

from __future__ import annotations

import functools
import math

import numpy as np
import scipy.linalg

from cheetah3.robot.robot_state import rotation_z

STATE_SIZE = 13
ORIENTATION = slice(0, 3)
POSITION = slice(3, 6)
ANGULAR_VELOCITY = slice(6, 9)
LINEAR_VELOCITY = slice(9, 12)
GRAVITY_STATE = 12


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
_STATE_MATRIX_WITHOUT_YAW[POSITION, LINEAR_VELOCITY] = np.eye(3)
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


def free_response(x0: np.ndarray, A_c: np.ndarray, dt: float, horizon: int) -> np.ndarray:
    """A_qp x0 of eq. 27 (k 13): the states of steps 1..k with no force, in
    closed form (A_d^j = exp(A_c j dt), A_c^3 = 0)."""
    elapsed = dt * np.arange(1, horizon + 1)
    drift = A_c @ x0
    response = x0 + np.multiply.outer(elapsed, drift)
    response += np.multiply.outer(0.5 * elapsed * elapsed, A_c @ drift)
    return response.ravel()


def condensed_input_columns(
    yaws: np.ndarray,
    foot_positions_relative: np.ndarray,
    columns: np.ndarray,
    mass: float,
    inertia_body_inverse: np.ndarray,
    dt: float,
    state_yaw: float,
) -> np.ndarray:
    """The columns of B_qp (eq. 27) of the model, (k 13 x len(columns)),
    formed from its structure rather than by propagating B_d through A_d.

    A force u on foot f at step j, held for one step, changes the state of
    step i >= j (lag d = i - j) by: omega dt M u, velocity dt / m u,
    orientation dt^2 (d + 1/2) Rz(psi)^T M u and position dt^2 (d + 1/2) / m u,
    with M = I_world,j^-1 [r_jf]x (eq. 15-16) and psi the yaw of A_c; nothing
    before step j. This equals `condensed_prediction` of the zero-order hold
    (a test checks it) with about half the numpy calls.

    Args:
      yaws: (k,) reference yaw of each step (for I_world of eq. 15).
      foot_positions_relative: (k, n, 3) r per step and foot (m).
      columns: the force variables kept (3 per foot per step, step-major).
      state_yaw: the yaw of A_c (the reference's average, Sec. IV-C).
    """
    k, num_feet, _ = foot_positions_relative.shape
    steps, feet, axes, lags = _column_structure(k, num_feet, np.asarray(columns, dtype=np.int64).tobytes())
    cos, sin = np.cos(yaws[steps]), np.sin(yaws[steps])
    # [r]x e_a, then I_world^-1 of the column's step: Rz I_B^-1 Rz^T
    skews = (foot_positions_relative[steps, feet] @ _SKEW_OF_VECTOR).reshape(-1, 3, 3)
    torque_arm = skews[np.arange(len(steps)), :, axes]  # (c, 3)
    x, y, z = torque_arm.T
    in_yaw_frame = np.stack([cos * x + sin * y, cos * y - sin * x, z])
    body = inertia_body_inverse @ in_yaw_frame  # (3, c)
    angular = np.stack([cos * body[0] - sin * body[1], sin * body[0] + cos * body[1], body[2]])  # M u, (3, c)
    orientation = rotation_z(state_yaw).T @ angular
    count = len(steps)
    # the columns' change per unit of dt^2 (d + 1/2) (orientation, position)
    # and per unit of dt (angular and linear velocity)
    per_lever = np.zeros((STATE_SIZE, count))
    per_hold = np.zeros((STATE_SIZE, count))
    per_lever[ORIENTATION] = orientation
    per_lever[POSITION] = per_hold[LINEAR_VELOCITY] = _AXIS_ROWS[axes].T / mass
    per_hold[ANGULAR_VELOCITY] = angular
    held = (lags >= 0) * dt  # (k, c): dt where the force acts on step i
    B = (held * dt * (lags + 0.5))[:, None] * per_lever
    B += held[:, None] * per_hold
    return B.reshape(k * STATE_SIZE, count)


_AXIS_ROWS = np.eye(3)


@functools.lru_cache(maxsize=4096)
def _column_structure(k: int, num_feet: int, columns_bytes: bytes) -> tuple[np.ndarray, ...]:
    """Step, foot and axis of each force column (int64 bytes), and the lag
    i - j of every step i (k, c). Gait schedules repeat, so these repeat."""
    columns = np.frombuffer(columns_bytes, dtype=np.int64)
    steps, rest = np.divmod(columns, 3 * num_feet)
    feet, axes = np.divmod(rest, 3)
    return steps, feet, axes, np.arange(k)[:, None] - steps[None, :]


def srb_state(
    rpy: np.ndarray, position: np.ndarray, angular_velocity: np.ndarray, velocity: np.ndarray, gravity: float
):
    """Assembles the 13-state of eq. 17 (the last entry is -g)."""
    return np.concatenate([rpy, position, angular_velocity, velocity, [-gravity]])
