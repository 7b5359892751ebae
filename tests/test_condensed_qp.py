"""The condensed prediction (eq. 27) and cost (eq. 28-32): the Python
transcription (tests/mpc_oracle.py) against a rollout and the objective, and
the core's (cheetah3.mpc.condensed_qp, which the planner and the analyses
call) against the transcription."""

import numpy as np

from cheetah3.mpc import condensed_qp as core_qp
from cheetah3.mpc.condensed_qp import stance_columns
from tests.mpc_oracle import condensed_cost, condensed_prediction, heading_frame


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


def test_the_cores_structured_cost_equals_the_dense_prediction_of_the_model(rng):
    """The core forms H and g (eq. 31-32) from the model's structure; they
    equal the cost of the zero-order-hold prediction (eq. 25-27) of the
    single-rigid-body model, formed densely, its state weighed in the
    heading frame of A_c's yaw."""
    from cheetah3 import _core
    from tests import mpc_oracle as oracle

    k, mass, scale = 10, 43.0, 100.0
    inertia_inverse = np.linalg.inv(np.diag([0.41, 2.1, 2.1]))
    weights = np.append(rng.uniform(0.0, 5.0, 12), 0.0)
    for _ in range(5):
        yaws = 0.3 + np.cumsum(rng.normal(0.0, 0.05, k))
        feet = rng.normal(0.0, 0.3, (k, 4, 3))
        x0 = np.append(rng.normal(size=12), -9.81)
        reference = rng.normal(size=(k, 13))
        reference[:, 12] = -9.81
        schedule = (rng.uniform(size=(k, 4)) > 0.4).astype(float)
        columns = stance_columns(schedule)
        dt = 0.033
        state_yaw = float(yaws.mean())
        A_c = oracle.continuous_state_matrix(state_yaw)
        B_c = oracle.continuous_input_matrices(yaws, feet, mass, inertia_inverse)
        A_d, B_steps = oracle.zero_order_hold_nilpotent(A_c, B_c, dt)
        A_qp, B_qp = condensed_prediction(A_d, B_steps, columns)
        horizon = core_qp.CondensedHorizon(yaws, feet, columns, mass, inertia_inverse, dt)
        core_A_qp, core_B_qp = core_qp.condensed_prediction(horizon, scale)
        np.testing.assert_allclose(core_A_qp, A_qp, rtol=0, atol=1e-13)
        np.testing.assert_allclose(core_B_qp, scale * B_qp, rtol=1e-11, atol=1e-12 * np.abs(B_qp).max())
        H, g = condensed_cost(
            A_qp,
            scale * B_qp,
            x0,
            reference.ravel(),
            np.tile(weights, k),
            1e-6 * scale**2,
            heading_frame(state_yaw),
        )
        core_H, core_g = _core.condensed_cost(
            x0, reference, yaws, state_yaw, feet, columns, mass, inertia_inverse, dt, weights, 1e-6 * scale**2, scale
        )
        np.testing.assert_allclose(core_H, H, rtol=1e-9, atol=1e-9 * np.abs(H).max())
        np.testing.assert_allclose(core_g, g, rtol=1e-9, atol=1e-9 * np.abs(g).max())
        assert len(columns) > 20
        # the gradient is linear in the state and the reference: its maps
        G_x, G_ref = core_qp.condensed_gradient_maps(horizon, weights, scale)
        np.testing.assert_allclose(G_x @ x0 + G_ref @ reference.ravel(), g, rtol=1e-9, atol=1e-9 * np.abs(g).max())


def test_the_interior_minimizer_solves_the_qp_where_no_constraint_binds(rng):
    """U = -H^-1 g, and whether it lies in the friction pyramid: inside, it
    is the solution; a force beyond a bound, outside."""
    from cheetah3 import _core

    root = rng.normal(size=(12, 12))
    H = root @ root.T + 12 * np.eye(12)
    U = np.tile([0.1, -0.2, 2.0], 4)
    g = -H @ U
    solution, inside, active = _core.interior_minimizer(H, g, 0.6, 0.1, 5.0)
    np.testing.assert_allclose(solution, U, rtol=1e-12)
    assert inside and active == 0
    for index, value in ((2, 5.5), (2, 0.05), (0, 1.3), (4, -1.3)):  # f_z above, below; |f_x|, |f_y| > mu f_z
        beyond = U.copy()
        beyond[index] = value
        assert not _core.interior_minimizer(H, -H @ beyond, 0.6, 0.1, 5.0)[1]
    assert not _core.interior_minimizer(-H, g, 0.6, 0.1, 5.0)[1]  # not positive definite
    assert not _core.interior_minimizer(H, np.full(12, np.nan), 0.6, 0.1, 5.0)[1]


def test_the_cores_cost_is_the_same_whichever_way_the_robot_faces(rng):
    """The state weights apply in the heading frame (a roll-rate weight to
    the roll rate, not the world x rate): the whole problem turned about z
    by 1 rad has the same cost of the same forces, turned."""
    from cheetah3 import _core
    from cheetah3.robot.robot_state import rotation_z

    k, mass, scale = 10, 43.0, 100.0
    inertia_inverse = np.linalg.inv(np.diag([0.41, 2.1, 2.1]))
    weights = np.array([5.0, 1.0, 1.0, 0.3, 0.7, 50.0, 0.05, 0.0, 1.0, 1.0, 0.5, 1.0, 0.0])  # x, y, roll rate, vy
    yaws = 0.3 + np.cumsum(rng.normal(0.0, 0.05, k))
    feet = rng.normal(0.0, 0.3, (k, 4, 3))
    x0 = np.append(rng.normal(size=12), -9.81)
    reference = rng.normal(size=(k, 13))
    reference[:, 12] = -9.81
    columns = stance_columns(np.ones((k, 4)))
    turn, angle = rotation_z(1.0), 1.0

    def turned(state):
        state = np.array(state, dtype=float)
        state[..., 2] += angle
        for block in (slice(3, 6), slice(6, 9), slice(9, 12)):
            state[..., block] = state[..., block] @ turn.T
        return state

    arguments = (columns, mass, inertia_inverse, 0.033, weights, 1e-6 * scale**2, scale)
    H, g = _core.condensed_cost(x0, reference, yaws, float(yaws.mean()), feet, *arguments)
    turned_H, turned_g = _core.condensed_cost(
        turned(x0), turned(reference), yaws + angle, float(yaws.mean()) + angle, feet @ turn.T, *arguments
    )
    forces = np.kron(np.eye(4 * k), turn)  # each foot-step's force turned
    np.testing.assert_allclose(forces.T @ turned_H @ forces, H, rtol=1e-9, atol=1e-9 * np.abs(H).max())
    np.testing.assert_allclose(forces.T @ turned_g, g, rtol=1e-9, atol=1e-9 * np.abs(g).max())
