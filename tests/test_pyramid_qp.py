"""The core's dual active-set solve of the condensed QP under the friction
pyramid (core/src/pyramid_qp.cpp, `_core.pyramid_qp`) against Clarabel's
interior-point solve of the same MathematicalProgram at tight tolerances:
on random problems with many bounds active, and on the recorded trot,
bound and gallop problems where a bound binds."""

import numpy as np
import pytest
from pydrake.solvers import ClarabelSolver, MathematicalProgram, SolverOptions

from analysis.mpc_problems import load_fixture
from cheetah3 import _core
from cheetah3.controller_config import MpcConfig
from cheetah3.mpc.condensed_qp import CondensedHorizon, condensed_cost, stance_columns
from cheetah3.mpc.force_planner import FORCE_SCALE, YAW, CondensedForcePlanner, SolveStatus
from cheetah3.mpc.friction_pyramid import friction_pyramid, satisfies_friction_pyramid
from tests.mpc_oracle import objective

MU, F_MIN, F_MAX = 0.6, 0.1, 5.0


def _clarabel(H, g, mu, f_min, f_max) -> np.ndarray:
    """The QP's solution by Clarabel, its tolerances at 1e-12."""
    prog = MathematicalProgram()
    U = prog.NewContinuousVariables(len(g))
    prog.AddQuadraticCost(H, g, U, is_convex=True)
    C, lower, upper = friction_pyramid(len(g) // 3, mu, f_min, f_max)
    prog.AddLinearConstraint(C.toarray(), lower, upper, U)
    options = SolverOptions()
    for name in ("tol_gap_abs", "tol_gap_rel", "tol_feas"):
        options.SetOption(ClarabelSolver.id(), name, 1e-12)
    result = ClarabelSolver().Solve(prog, None, options)
    assert result.is_success()
    return result.get_x_val()


def _cost(H, g, U) -> float:
    return 0.5 * U @ H @ U + g @ U


def _random_problem(rng, num_forces: int):
    """A positive definite H (condition about 1e3) and a g whose
    unconstrained minimiser breaks many bounds (forces too large, too small,
    pulling sideways)."""
    n = 3 * num_forces
    root = rng.normal(size=(n, n))
    H = root @ root.T / n + np.diag(rng.uniform(0.05, 50.0, n))
    target = np.column_stack(
        [rng.normal(0.0, 2.0, num_forces), rng.normal(0.0, 2.0, num_forces), rng.uniform(-2.0, 8.0, num_forces)]
    ).ravel()
    return H, -H @ target


def test_the_active_set_solve_is_the_qps_solution_on_random_problems(rng):
    for num_forces in (1, 4, 20, 80):
        for _ in range(5):
            H, g = _random_problem(rng, num_forces)
            U, solved, active = _core.pyramid_qp(H, g, MU, F_MIN, F_MAX)
            assert solved and active > 0
            reference = _clarabel(H, g, MU, F_MIN, F_MAX)
            assert satisfies_friction_pyramid(U.reshape(-1, 3), MU, F_MIN, F_MAX, 1e-9)
            np.testing.assert_allclose(U, reference, atol=1e-6)
            # exact: it costs no more than the interior-point solution
            assert _cost(H, g, U) <= _cost(H, g, reference) + 1e-9 * abs(_cost(H, g, reference))


def test_without_an_active_bound_it_is_the_interior_minimizer(rng):
    root = rng.normal(size=(12, 12))
    H = root @ root.T + 12 * np.eye(12)
    g = -H @ np.tile([0.1, -0.2, 2.0], 4)
    U, solved, active = _core.pyramid_qp(H, g, MU, F_MIN, F_MAX)
    interior, inside, _ = _core.interior_minimizer(H, g, MU, F_MIN, F_MAX)
    assert solved and inside and active == 0
    np.testing.assert_array_equal(U, interior)


def test_a_problem_it_cannot_solve_is_reported_unsolved(rng):
    H, g = _random_problem(rng, 4)
    assert not _core.pyramid_qp(-H, g, MU, F_MIN, F_MAX)[1]  # not positive definite
    assert not _core.pyramid_qp(H, np.full(12, np.nan), MU, F_MIN, F_MAX)[1]
    assert not _core.pyramid_qp(H, g, MU, F_MAX, F_MIN)[1]  # f_min above f_max: no pyramid
    with pytest.raises(ValueError, match="H"):
        _core.pyramid_qp(H[:6, :6], g, MU, F_MIN, F_MAX)


def test_the_recorded_problems_where_a_bound_binds_are_solved_exactly():
    """Each recorded problem's H and g (the trot's, bound's and gallop's):
    where the unconstrained minimiser breaks a bound, the active-set solve
    matches Clarabel's to 1e-6 of 100 N."""
    binding = {}
    for problems in load_fixture():
        config = MpcConfig(horizon=problems.horizon, **problems.weights)
        mass, inertia, _ = problems.body
        weights = np.append(np.asarray(config.state_weights, dtype=float), 0.0)
        mu, f_min, f_max = config.mu, config.f_min / FORCE_SCALE, config.f_max / FORCE_SCALE
        name = f"{problems.gait}-h{problems.horizon}"
        binding[name] = 0
        for index in range(len(problems)):
            x0, reference, schedule, feet, dt = problems.arguments(index)
            columns = stance_columns(schedule)
            horizon = CondensedHorizon(reference[:, YAW], feet, columns, mass, np.linalg.inv(inertia), dt)
            H, g = condensed_cost(horizon, x0, reference, weights, config.force_weight * FORCE_SCALE**2, FORCE_SCALE)
            if _core.interior_minimizer(H, g, mu, f_min, f_max)[1]:
                continue
            binding[name] += 1
            U, solved, active = _core.pyramid_qp(H, g, mu, f_min, f_max)
            assert solved and active > 0
            assert satisfies_friction_pyramid(U.reshape(-1, 3), mu, f_min, f_max, 1e-9)
            np.testing.assert_allclose(U, _clarabel(H, g, mu, f_min, f_max), atol=1e-6)
    assert sum(binding.values()) >= 10


def test_a_binding_plan_is_the_cores_and_the_programs_to_its_tolerance():
    """The planner's plan where a bound binds: the core's (active_set),
    within the pyramid, and the program's (OSQP) within OSQP's tolerance."""
    problems = next(p for p in load_fixture() if p.gait == "bound")
    config = MpcConfig(horizon=problems.horizon, **problems.weights)
    core = CondensedForcePlanner(config, *problems.body, prebuild=False)
    program = CondensedForcePlanner(config, *problems.body, prebuild=False, active_set=False)
    compared = 0
    for index in range(len(problems)):
        arguments = problems.arguments(index)
        exact, iterated = core.solve(*arguments), program.solve(*arguments)
        assert exact.status == iterated.status == SolveStatus.SOLVED
        if exact.interior:
            continue
        compared += 1
        assert exact.active_set and not iterated.active_set and not iterated.interior
        # OSQP stops at eps 1e-5 (of 100 N) on its residuals; its forces lie up to 0.12 N from the exact ones
        np.testing.assert_allclose(exact.forces, iterated.forces, atol=0.5)  # N, of forces to 666 N
        stance = arguments[2].astype(bool)
        assert satisfies_friction_pyramid(exact.forces[stance], config.mu, config.f_min, config.f_max, 1e-7)
        # OSQP's answer may lie outside a bound by its tolerance, and cost that little less
        cost, program_cost = (objective(core, *arguments, plan.forces) for plan in (exact, iterated))
        assert cost <= program_cost + 1e-5 * abs(program_cost)
    assert compared >= 3
