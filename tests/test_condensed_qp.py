"""The condensed prediction (eq. 27) and cost (eq. 28-32)."""

import numpy as np

from cheetah3.mpc.condensed_qp import condensed_cost, condensed_prediction, stance_columns


def _random_system(rng, n=13, m=12, k=6):
    A = np.eye(n) + 0.05 * rng.normal(size=(n, n))
    return A, 0.1 * rng.normal(size=(k, n, m))


def test_prediction_equals_step_by_step_rollout(rng):
    A, B_steps = _random_system(rng)
    k, n, m = B_steps.shape
    A_qp, B_qp = condensed_prediction(A, B_steps)
    x0 = rng.normal(size=n)
    U = rng.normal(size=k * m)
    X = A_qp @ x0 + B_qp @ U
    x = x0
    for i in range(k):
        x = A @ x + B_steps[i] @ U[i * m : (i + 1) * m]
        np.testing.assert_allclose(X[i * n : (i + 1) * n], x, rtol=1e-12, atol=1e-12)
    # causality: a future input never moves an earlier state
    assert np.all(B_qp[:n, m:] == 0.0)


def test_cost_matches_the_objective(rng):
    A, B_steps = _random_system(rng)
    k, n, m = B_steps.shape
    A_qp, B_qp = condensed_prediction(A, B_steps)
    x0, x_ref = rng.normal(size=n), rng.normal(size=k * n)
    L = rng.uniform(0, 5, k * n)
    K = np.full(k * m, 1e-3)
    H, g = condensed_cost(A_qp, B_qp, x0, x_ref, L, K)

    def J(U):  # eq. 28
        e = A_qp @ x0 + B_qp @ U - x_ref
        return e @ (L * e) + U @ (K * U)

    constant = J(np.zeros(k * m))
    for _ in range(3):
        U = rng.normal(size=k * m)
        np.testing.assert_allclose(0.5 * U @ H @ U + U @ g + constant, J(U), rtol=1e-10)
    np.testing.assert_allclose(H, H.T)


def test_stance_columns_drop_swing_feet():
    schedule = np.array([[1, 0, 0, 1], [0, 1, 1, 0]])
    np.testing.assert_array_equal(stance_columns(schedule), [0, 1, 2, 9, 10, 11, 15, 16, 17, 18, 19, 20])
    assert len(stance_columns(np.zeros((3, 4)))) == 0


def test_prediction_of_selected_columns_equals_the_full_matrix_sliced(rng):
    A, B_steps = _random_system(rng)
    _, B_qp = condensed_prediction(A, B_steps)
    schedule = np.array([[1, 0, 0, 1], [1, 1, 0, 0], [0, 0, 0, 0], [0, 1, 1, 1], [1, 1, 1, 1], [0, 0, 1, 0]])
    columns = stance_columns(schedule)
    A_qp, B_selected = condensed_prediction(A, B_steps, columns)
    np.testing.assert_array_equal(B_selected, B_qp[:, columns])
    assert A_qp.shape == (6 * 13, 13)
