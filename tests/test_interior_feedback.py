"""The unconstrained MPC law: it reproduces the QP's solution where no
constraint binds, and stabilises standing."""

import numpy as np

from cheetah3.controller_config import MpcConfig
from cheetah3.linearization.interior_feedback import interior_feedback
from cheetah3.mpc import single_rigid_body as srb
from cheetah3.mpc.force_planner import CondensedForcePlanner
from cheetah3.mpc.reference_trajectory import reference_trajectory
from cheetah3.signals import OperatorCommandVector

MASS = 47.4
INERTIA = np.diag([1.2, 3.3, 3.8])
FEET = np.array([[0.3, -0.17, -0.43], [0.3, 0.17, -0.43], [-0.3, -0.17, -0.43], [-0.3, 0.17, -0.43]])
DT = 0.033


def test_gain_reproduces_the_qp_solution_in_the_interior():
    config = MpcConfig(solver="clarabel")
    schedule = np.ones((config.horizon, 4))
    law = interior_feedback(config, MASS, INERTIA, FEET, schedule, DT)
    x0 = srb.srb_state([0.02, -0.01, 0.0], [0.01, 0.0, 0.44], [0.05, 0.0, 0.02], [0.05, -0.02, 0.01], 9.81)
    reference = reference_trajectory(x0, OperatorCommandVector.of(body_height=0.45), DT, config.horizon)
    plan = CondensedForcePlanner(config, MASS, INERTIA).solve(
        x0, reference, schedule, np.repeat(FEET[None], config.horizon, axis=0), DT
    )
    first = plan.forces[0].ravel()
    assert np.all(first[2::3] > config.f_min + 5)  # the interior: no bound is active
    predicted = -law.K @ x0 + law.K_ref @ reference.ravel()
    np.testing.assert_allclose(predicted, first, atol=0.05)


def test_standing_closed_loop_is_stable_and_horizon_matters():
    config = MpcConfig()
    radii = {}
    for horizon in (1, 4, 10):
        law = interior_feedback(MpcConfig(horizon=horizon), MASS, INERTIA, FEET, np.ones((horizon, 4)), DT)
        radii[horizon] = law.spectral_radius()
    assert radii[10] < 1.0 and radii[4] < 1.0
    assert radii[1] != radii[10]
    law = interior_feedback(config, MASS, INERTIA, FEET, np.ones((config.horizon, 4)), DT)
    eigenvalues = np.abs(np.linalg.eigvals(law.closed_loop()))
    assert np.sum(np.isclose(eigenvalues, 1.0, atol=1e-9)) >= 3  # gravity state, x, y (yaw rate is weighted)
