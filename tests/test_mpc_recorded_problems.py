"""The planner's solutions on MPC problems recorded from closed-loop trot,
bound and gallop runs (tests/data/mpc_problems.npz, written by
analysis/mpc_problems.py before the speed work) agree with the plans recorded
then: the same cost to 1e-4, the same forces to a few newtons where the
optimum is flat, within the friction pyramid."""

import numpy as np
import pytest

from analysis.mpc_problems import load_fixture
from cheetah3.controller_config import MpcConfig
from cheetah3.mpc.force_planner import CondensedForcePlanner, SolveStatus
from cheetah3.mpc.friction_pyramid import satisfies_friction_pyramid
from tests.mpc_oracle import objective

PROBLEM_SETS = load_fixture()


@pytest.mark.parametrize("solver", ["osqp", "clarabel"])
@pytest.mark.parametrize("problems", PROBLEM_SETS, ids=[f"{p.gait}-h{p.horizon}" for p in PROBLEM_SETS])
def test_plans_agree_with_the_recorded_plans(problems, solver):
    config = MpcConfig(horizon=problems.horizon, solver=solver, **problems.weights)
    planner = CondensedForcePlanner(config, *problems.body)
    force_errors, cost_errors = [], []
    previous = None  # each problem warm-started from the one before, as recorded
    for index in range(len(problems)):
        arguments = problems.arguments(index)
        plan = planner.solve(
            *arguments, previous_forces=previous, steps_since_last_solve=problems.warm_start_shift(index)
        )
        previous = plan.forces
        assert plan.status == SolveStatus.SOLVED
        stance = arguments[2].astype(bool)
        assert satisfies_friction_pyramid(plan.forces[stance], config.mu, config.f_min, config.f_max, 1e-2)
        new_cost = objective(planner, *arguments, plan.forces)
        recorded_cost = objective(planner, *arguments, problems.forces[index])
        cost_errors.append(abs(new_cost - recorded_cost) / recorded_cost)
        force_errors.append(np.abs(plan.forces - problems.forces[index]).max())
    assert len(problems) >= 20
    assert max(cost_errors) < 1e-4
    assert np.median(force_errors) < 0.05  # newtons, of forces up to 666 N
    assert max(force_errors) < 10.0
