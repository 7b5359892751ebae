"""The single-rigid-body model (eq. 16-17) and its discretisation (eq. 25-26),
as the core computes them (cheetah3.mpc.single_rigid_body.model), against
the physics and the Python transcription (tests/mpc_oracle.py)."""

import numpy as np
import pytest

from cheetah3.mpc import single_rigid_body as srb
from tests import mpc_oracle as oracle

MASS = 43.0
INERTIA = np.diag([0.41, 2.1, 2.1])
FEET = np.array([[0.3, -0.17, -0.45], [0.3, 0.17, -0.45], [-0.3, -0.17, -0.45], [-0.3, 0.17, -0.45]])


def _model(yaw=0.7):
    return srb.model(yaw, FEET, MASS, INERTIA)


def test_the_cores_model_equals_the_transcription():
    for yaw in (0.0, 0.7, -2.5):
        A, B = srb.model(yaw, FEET, MASS, INERTIA)
        np.testing.assert_allclose(A, oracle.continuous_state_matrix(yaw), rtol=0, atol=1e-15)
        np.testing.assert_allclose(B, oracle.continuous_input_matrix(yaw, FEET, MASS, INERTIA), rtol=1e-13, atol=1e-15)
        A_d, B_d = srb.model(yaw, FEET, MASS, INERTIA, 0.033, state_yaw=yaw + 0.1)
        A_c = oracle.continuous_state_matrix(yaw + 0.1)
        B_c = oracle.continuous_input_matrix(yaw, FEET, MASS, INERTIA)
        expected = oracle.zero_order_hold_nilpotent(A_c, B_c, 0.033)
        np.testing.assert_allclose(A_d, expected[0], rtol=0, atol=1e-15)
        np.testing.assert_allclose(B_d, expected[1], rtol=1e-12, atol=1e-15)


def test_continuous_model_is_newton_euler():
    yaw = 0.7
    A, B = _model(yaw)
    rng = np.random.default_rng(3)
    forces = rng.normal(0, 50, 12)
    x = srb.srb_state([0.0, 0.0, yaw], [0, 0, 0.45], [0.1, -0.2, 0.3], [1.0, 0.5, 0.0], 9.81)
    xdot = A @ x + B @ forces
    f = forces.reshape(4, 3)
    inertia_world = np.array([[np.cos(yaw), -np.sin(yaw), 0], [np.sin(yaw), np.cos(yaw), 0], [0, 0, 1]])
    inertia_world = inertia_world @ INERTIA @ inertia_world.T
    np.testing.assert_allclose(xdot[9:12], f.sum(axis=0) / MASS + [0, 0, -9.81])  # eq. 5
    np.testing.assert_allclose(xdot[6:9], np.linalg.solve(inertia_world, np.cross(FEET, f).sum(axis=0)))  # eq. 6, 13
    np.testing.assert_allclose(xdot[3:6], x[9:12])
    # eq. 12: Theta_dot = Rz(yaw)^T omega
    c, s = np.cos(yaw), np.sin(yaw)
    np.testing.assert_allclose(xdot[0:3], np.array([[c, s, 0], [-s, c, 0], [0, 0, 1]]) @ x[6:9])


@pytest.mark.parametrize("dt", [0.01, 0.033, 0.05])
def test_closed_form_hold_equals_matrix_exponential(dt):
    A, B = _model()
    A_expm, B_expm = oracle.zero_order_hold(A, B, dt)
    A_closed, B_closed = srb.model(0.7, FEET, MASS, INERTIA, dt)
    np.testing.assert_allclose(A_closed, A_expm, atol=1e-12)
    np.testing.assert_allclose(B_closed, B_expm, atol=1e-12)
    # and the extended matrix of eq. 25 really is nilpotent of order 3
    M = np.zeros((25, 25))
    M[:13, :13], M[:13, 13:] = A, B
    assert np.abs(np.linalg.matrix_power(M, 3)).max() == 0.0
    assert np.abs(np.linalg.matrix_power(M, 2)).max() > 0.0
    # the powers of A_d in closed form
    powers = oracle.transition_powers(A, dt, 16)
    for j in (0, 1, 7, 16):
        np.testing.assert_allclose(powers[j], np.linalg.matrix_power(A_expm, j), atol=1e-10)


def test_discretisation_matches_a_fine_euler_rollout():
    dt = 0.033
    A, B = _model()
    A_d, B_d = srb.model(0.7, FEET, MASS, INERTIA, dt)
    rng = np.random.default_rng(4)
    x0 = srb.srb_state([0.05, -0.02, 0.7], [0.1, 0.2, 0.45], [0.3, -0.1, 0.5], [1.0, -0.3, 0.2], 9.81)
    u = rng.normal(0, 80, 12) + np.tile([0, 0, 100], 4)
    x = x0.copy()
    substeps = 100000
    h = dt / substeps
    for _ in range(substeps):
        x = x + h * (A @ x + B @ u)
    np.testing.assert_allclose(A_d @ x0 + B_d @ u, x, atol=1e-5)
    assert not np.allclose(A_d @ x0 + B_d @ u, x0 + dt * (A @ x0 + B @ u), atol=1e-5)  # not just one Euler step


def test_batched_input_matrices_equal_the_single_ones():
    rng = np.random.default_rng(5)
    yaws = rng.uniform(-3, 3, 6)
    feet = rng.normal(0, 0.3, (6, 4, 3))
    batched = oracle.continuous_input_matrices(yaws, feet, MASS, np.linalg.inv(INERTIA))
    for j in range(6):
        single = oracle.continuous_input_matrix(yaws[j], feet[j], MASS, INERTIA)
        np.testing.assert_allclose(batched[j], single, atol=1e-12)
        np.testing.assert_allclose(batched[j], srb.model(yaws[j], feet[j], MASS, INERTIA)[1], atol=1e-12)
