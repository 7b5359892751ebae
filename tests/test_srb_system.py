"""The single-rigid-body system: scalar conversion, Linearize against the
paper's analytic A_c and B_c, and controllability of the force input."""

import numpy as np
from pydrake.systems.primitives import Linearize

from cheetah3.linearization.single_rigid_body_system import SingleRigidBodyDynamics
from cheetah3.mpc import single_rigid_body as srb

MASS = 47.4
INERTIA = np.diag([1.2, 3.3, 3.8])
FEET = np.array([[0.3, -0.17, -0.43], [0.3, 0.17, -0.43], [-0.3, -0.17, -0.43], [-0.3, 0.17, -0.43]])


def _standing(yaw=0.4):
    system = SingleRigidBodyDynamics(MASS, INERTIA, FEET)
    context = system.CreateDefaultContext()
    x0 = np.zeros(12)
    x0[2], x0[5] = yaw, 0.45
    context.SetContinuousState(x0)
    system.get_input_port().FixValue(context, np.tile([0.0, 0.0, MASS * 9.81 / 4], 4))
    return system, context


def test_standing_is_an_equilibrium_and_linearises_to_the_paper_model():
    yaw = 0.4
    system, context = _standing(yaw)
    np.testing.assert_allclose(system.EvalTimeDerivatives(context).CopyToVector(), 0.0, atol=1e-12)
    linear = Linearize(system, context)
    A_paper, B_paper = srb.model(yaw, FEET, MASS, INERTIA)
    A_paper, B_paper = A_paper[:12, :12], B_paper[:12]
    np.testing.assert_allclose(linear.A(), A_paper, atol=1e-12)
    np.testing.assert_allclose(linear.B(), B_paper, atol=1e-12)


def test_linearisation_matches_finite_differences_away_from_level():
    system, context = _standing()
    x = np.array([0.1, -0.15, 0.4, 0.0, 0.0, 0.45, 0.3, -0.2, 0.5, 1.0, 0.0, 0.1])
    context.SetContinuousState(x)
    u = np.tile([5.0, -3.0, 120.0], 4)
    system.get_input_port().FixValue(context, u)
    from pydrake.systems.primitives import FirstOrderTaylorApproximation

    taylor = FirstOrderTaylorApproximation(system, context)
    step = 1e-6
    for j in range(12):
        dx = np.zeros(12)
        dx[j] = step
        context.SetContinuousState(x + dx)
        ahead = system.EvalTimeDerivatives(context).CopyToVector()
        context.SetContinuousState(x - dx)
        behind = system.EvalTimeDerivatives(context).CopyToVector()
        np.testing.assert_allclose(taylor.A()[:, j], (ahead - behind) / (2 * step), rtol=1e-6, atol=1e-6)
    context.SetContinuousState(x)
    # away from level the exact model differs from the paper's approximation
    assert not np.allclose(taylor.A(), srb.model(0.4, FEET, MASS, INERTIA)[0][:12, :12], atol=1e-3)


def test_force_input_model_is_controllable():
    system, context = _standing()
    linear = Linearize(system, context)
    A, B = linear.A(), linear.B()
    blocks = [B]
    for _ in range(11):
        blocks.append(A @ blocks[-1])
    assert np.linalg.matrix_rank(np.hstack(blocks), tol=1e-9) == 12


def test_scalar_conversion_keeps_the_configuration():
    system, _ = _standing()
    autodiff = system.ToAutoDiffXd()
    symbolic = system.ToSymbolic()
    assert autodiff.mass == MASS and symbolic.foot_positions.shape == (4, 3)
