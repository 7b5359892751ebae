"""The force planner: standing forces, constraints, solver agreement and
the persistent, in-place-updated programs."""

import dataclasses

import numpy as np
import pytest

from cheetah3.controller_config import MpcConfig
from cheetah3.mpc import single_rigid_body as srb
from cheetah3.mpc.force_planner import CondensedForcePlanner, SolveStatus, TorqueBounds
from cheetah3.mpc.friction_pyramid import friction_pyramid, satisfies_friction_pyramid
from cheetah3.mpc.lumped_body import LumpedBody
from cheetah3.mpc.reference_trajectory import reference_trajectory
from cheetah3.robot.robot_description import RobotDescription, composite_rigid_body
from cheetah3.signals import OperatorCommandVector
from tests.mpc_oracle import objective

MASS, GRAVITY = 43.0, 9.81
DT = 0.033
INERTIA = np.diag([0.41, 2.1, 2.1])
FEET = np.array([[0.3, -0.17, -0.45], [0.3, 0.17, -0.45], [-0.3, -0.17, -0.45], [-0.3, 0.17, -0.45]])


def _problem(config, command=None, x0=None):
    x0 = srb.srb_state([0, 0, 0], [0, 0, 0.45], [0, 0, 0], [0, 0, 0], GRAVITY) if x0 is None else x0
    reference = reference_trajectory(x0, command or OperatorCommandVector.of(body_height=0.45), DT, config.horizon)
    feet = np.repeat(FEET[None], config.horizon, axis=0)
    return x0, reference, feet


@pytest.mark.parametrize("solver", ["osqp", "clarabel"])
def test_standing_forces_hold_the_weight_equally(solver):
    config = MpcConfig(solver=solver)
    planner = CondensedForcePlanner(config, MASS, INERTIA, GRAVITY)
    x0, reference, feet = _problem(config)
    plan = planner.solve(x0, reference, np.ones((config.horizon, 4)), feet, DT)
    assert plan.status == SolveStatus.SOLVED
    first = plan.forces[0]
    np.testing.assert_allclose(first[:, 2], MASS * GRAVITY / 4, rtol=0.01)
    np.testing.assert_allclose(first[:, :2], 0.0, atol=0.5)
    assert satisfies_friction_pyramid(plan.forces.reshape(-1, 3), config.mu, config.f_min, config.f_max, 1e-3)


def test_clarabel_and_osqp_agree_on_a_trotting_problem():
    plans = {}
    for solver in ("osqp", "clarabel"):
        config = MpcConfig(solver=solver)
        planner = CondensedForcePlanner(config, MASS, INERTIA, GRAVITY)
        x0 = srb.srb_state([0.02, -0.03, 0.1], [0, 0, 0.43], [0.1, 0.2, 0], [0.3, 0.1, 0.05], GRAVITY)
        x0, reference, feet = _problem(config, OperatorCommandVector.of(vx=1.0, yaw_rate=0.5, body_height=0.45), x0)
        schedule = np.array([[1, 0, 0, 1]] * 5 + [[0, 1, 1, 0]] * 5, dtype=float)
        plans[solver] = planner.solve(x0, reference, schedule, feet, DT)
        assert plans[solver].status == SolveStatus.SOLVED
        swing = np.repeat(schedule[:, :, None] < 0.5, 3, axis=2)
        assert np.all(plans[solver].forces[swing] == 0.0)
        assert plans[solver].num_variables == 60
    np.testing.assert_allclose(plans["osqp"].forces, plans["clarabel"].forces, atol=2.0)
    np.testing.assert_allclose(plans["osqp"].forces[0], plans["clarabel"].forces[0], rtol=0.02, atol=0.5)


def test_friction_pyramid_binds_when_the_reference_asks_for_too_much():
    config = MpcConfig(solver="clarabel", mu=0.3)
    planner = CondensedForcePlanner(config, MASS, INERTIA, GRAVITY)
    x0, reference, feet = _problem(config, OperatorCommandVector.of(vx=5.0, body_height=0.45))
    plan = planner.solve(x0, reference, np.ones((config.horizon, 4)), feet, DT)
    first = plan.forces[0]
    assert plan.active_set and not plan.interior  # a bound is active: the core's active-set solve
    # the planner pushes forward as hard as the pyramid allows
    np.testing.assert_allclose(first[:, 0], config.mu * first[:, 2], rtol=1e-3)
    assert satisfies_friction_pyramid(plan.forces.reshape(-1, 3), config.mu, config.f_min, config.f_max, 1e-4)


def test_programs_are_built_once_and_updated_in_place():
    config = MpcConfig()
    planner = CondensedForcePlanner(config, MASS, INERTIA, GRAVITY, interior_first=False)  # every plan a program's
    # one program per number of stance foot-steps, all built up front
    assert sorted(planner._programs) == list(range(3, 3 * 4 * config.horizon + 1, 3))
    built = dict(planner._programs)
    x0, reference, feet = _problem(config)
    trot = np.array([[1, 0, 0, 1]] * 5 + [[0, 1, 1, 0]] * 5, dtype=float)
    planner.solve(x0, reference, trot, feet, DT)
    program = planner._programs[60]
    hessian_before = program.cost.evaluator().Q().copy()
    moved = x0.copy()
    moved[5] -= 0.05
    planner.solve(moved, reference, trot, feet, DT)
    assert planner._programs == built and planner._programs[60] is program
    assert not np.allclose(program.cost.evaluator().b(), 0.0)
    np.testing.assert_allclose(program.cost.evaluator().Q(), hessian_before)  # same contact, same H


@pytest.mark.parametrize("solver", ["osqp", "clarabel"])
def test_the_interior_plan_is_the_solvers_plan_where_no_constraint_binds(solver):
    """The unconstrained minimiser, where it lies within the constraints,
    is the QP's solution: what the program's solver finds, to its
    tolerance, at no higher cost; with a bound active the plan is the
    solver's."""
    config = MpcConfig(solver=solver)
    interior = CondensedForcePlanner(config, MASS, INERTIA, GRAVITY, prebuild=False)
    iterated = CondensedForcePlanner(config, MASS, INERTIA, GRAVITY, prebuild=False, interior_first=False)
    x0 = srb.srb_state([0.02, -0.03, 0.1], [0, 0, 0.43], [0.1, 0.2, 0], [0.3, 0.1, 0.05], GRAVITY)
    x0, reference, feet = _problem(config, OperatorCommandVector.of(vx=0.3, body_height=0.45), x0)
    trot = np.array([[1, 0, 0, 1]] * 5 + [[0, 1, 1, 0]] * 5, dtype=float)
    for schedule in (trot, np.ones((config.horizon, 4))):
        exact = interior.solve(x0, reference, schedule, feet, DT)
        solved = iterated.solve(x0, reference, schedule, feet, DT)
        assert exact.interior and not solved.interior
        assert exact.status == solved.status == SolveStatus.SOLVED
        np.testing.assert_allclose(exact.forces, solved.forces, atol=0.05)  # N, of forces to 300 N
        arguments = (x0, reference, schedule, feet, DT)
        assert objective(interior, *arguments, exact.forces) <= objective(interior, *arguments, solved.forces) + 1e-9
    # an f_max below the weight's share: the bound binds and the core's active set plans
    config = dataclasses.replace(config, f_max=80.0)
    plan = CondensedForcePlanner(config, MASS, INERTIA, GRAVITY, prebuild=False).solve(
        x0, reference, np.ones((config.horizon, 4)), feet, DT
    )
    assert plan.active_set and not plan.interior and plan.status == SolveStatus.SOLVED
    assert plan.forces[:, :, 2].max() == pytest.approx(80.0, abs=1e-6)


def test_no_stance_foot_gives_zero_forces():
    config = MpcConfig()
    planner = CondensedForcePlanner(config, MASS, INERTIA, GRAVITY)
    x0, reference, feet = _problem(config)
    plan = planner.solve(x0, reference, np.zeros((config.horizon, 4)), feet, DT)
    assert plan.status == SolveStatus.NO_CONTACT and np.all(plan.forces == 0.0)


def test_friction_pyramid_rows():
    C, lower, upper = friction_pyramid(2, 0.5, 10.0, 600.0)
    assert C.shape == (10, 6)
    inside = np.array([4.0, -4.0, 20.0, 0.0, 0.0, 10.0])
    outside = np.array([6.0, 0.0, 10.0, 0.0, 0.0, 10.0])
    assert np.all((C @ inside >= lower - 1e-12) & (C @ inside <= upper + 1e-12))
    assert not np.all((C @ outside >= lower) & (C @ outside <= upper))


def test_bad_configuration_is_named():
    with pytest.raises(ValueError, match="mpc.solver"):
        CondensedForcePlanner(dataclasses.replace(MpcConfig(), solver="qpoases"), MASS, INERTIA)


def test_torque_bounds_cap_the_planned_forces_where_they_apply():
    config = MpcConfig(solver="clarabel", torque_limits=True)
    planner = CondensedForcePlanner(config, MASS, INERTIA, GRAVITY)
    x0, reference, feet = _problem(config, OperatorCommandVector.of(vx=3.0, body_height=0.45))
    rng = np.random.default_rng(3)
    maps = rng.normal(0.0, 0.3, (4, 3, 3)) + np.eye(3) * 0.4  # stand-ins for J^T R^T (m)
    # at most 40 N m through each "joint": binding for the 3 m/s push
    lower, upper = np.full((4, 3), -40.0), np.full((4, 3), 40.0)
    applies = np.zeros((config.horizon, 4), dtype=bool)
    applies[:3] = True  # only the first three steps are bounded
    bounds = TorqueBounds(maps, lower, upper, applies)
    free = planner.solve(x0, reference, np.ones((config.horizon, 4)), feet, DT)
    plan = planner.solve(x0, reference, np.ones((config.horizon, 4)), feet, DT, torque_bounds=bounds)
    assert plan.status == SolveStatus.SOLVED
    torques = np.einsum("fij,sfj->sfi", maps, plan.forces)
    assert np.all(np.abs(torques[:3]) <= 40.0 + 1e-2)
    assert np.abs(np.einsum("fij,sfj->sfi", maps, free.forces)[:3]).max() > 45.0  # the bound did bind
    assert np.abs(torques[3:]).max() > 40.5  # later steps are left free
    with pytest.raises(ValueError, match="torque_limits"):
        CondensedForcePlanner(MpcConfig(), MASS, INERTIA, GRAVITY).solve(
            x0, reference, np.ones((config.horizon, 4)), feet, DT, torque_bounds=bounds
        )


class _GivingUpSolver:
    """A solver that raises instead of returning a failed result."""

    def Solve(self, *args):
        raise RuntimeError("the solver could not start")


def test_a_solver_that_gives_up_leaves_the_warm_start_as_a_failed_plan():
    """A solver's exception is a failed solve whose plan is the warm start,
    not an error out of the control loop (which on a robot would end the
    run without the damped stop)."""
    config = MpcConfig()
    planner = CondensedForcePlanner(config, MASS, INERTIA, GRAVITY, interior_first=False)  # every plan a program's
    x0, reference, feet = _problem(config)
    schedule = np.ones((config.horizon, 4))
    solved = planner.solve(x0, reference, schedule, feet, DT)
    planner._solver = _GivingUpSolver()
    failed = planner.solve(x0, reference, schedule, feet, DT, previous_forces=solved.forces, steps_since_last_solve=1)
    assert failed.status == SolveStatus.FAILED
    np.testing.assert_allclose(failed.forces[:-1], solved.forces[1:])  # the last plan, shifted a step
    np.testing.assert_allclose(failed.forces[0, :, 2].sum(), MASS * GRAVITY, rtol=0.02)


def test_each_step_plans_on_the_inertia_of_its_stance():
    """With stance inertias (a body on `lumped_inertia: planted`), B_c of each
    step is that of the body whose feet in stance at that step are planted
    and whose other legs turn with it: the Go1's roll inertia is the planted
    body's with all four feet down, the composite body's with none, and in
    between for a trot's diagonal pair; the planner's prediction over a
    mixed schedule is, step by step, that of a planner on that step's
    inertia."""
    description = RobotDescription.from_robot("go1")
    standing = description.standing_joint_positions(description.nominal_body_height)
    body = LumpedBody.from_model(description, MpcConfig(lumped_inertia="planted"))
    composite = composite_rigid_body(description, standing).inertia
    np.testing.assert_allclose(body.stance_inertias[0b0000], composite, atol=1e-9)
    np.testing.assert_allclose(body.stance_inertias[0b1111], body.inertia, atol=1e-12)
    diagonal = body.stance_inertias[0b1001][0, 0]  # front left and hind right
    assert body.inertia[0, 0] * 1.5 < diagonal < composite[0, 0] * 0.8
    assert LumpedBody.from_model(description, MpcConfig()).stance_inertias is None  # composite: one inertia

    config = dataclasses.replace(MpcConfig(), horizon=4)
    trot = np.array([[1, 0, 0, 1], [1, 0, 0, 1], [0, 1, 1, 0], [1, 1, 1, 1]], dtype=float)
    x0, reference, feet = _problem(config)
    per_step = CondensedForcePlanner(
        config, body.mass, body.inertia, prebuild=False, stance_inertias=body.stance_inertias
    )
    _, B = per_step.prediction_matrices(reference, feet, DT, contact_schedule=trot)
    np.testing.assert_allclose(body.inertias(trot), body.stance_inertias[[0b1001, 0b1001, 0b0110, 0b1111]])
    for step, inertia in enumerate(body.inertias(trot)):
        _, B_step = CondensedForcePlanner(config, body.mass, inertia, prebuild=False).prediction_matrices(
            reference, feet, DT
        )
        forces = slice(12 * step, 12 * step + 12)
        np.testing.assert_allclose(B[:, forces], B_step[:, forces], rtol=1e-12, atol=1e-15)
    # a roll moment at a diagonal step turns the body less than on the planted body's inertia
    _, B_planted = CondensedForcePlanner(config, body.mass, body.inertia, prebuild=False).prediction_matrices(
        reference, feet, DT
    )
    roll_rate = srb.ANGULAR_VELOCITY.start
    assert abs(B[srb.STATE_SIZE + roll_rate, 1]) < 0.8 * abs(B_planted[srb.STATE_SIZE + roll_rate, 1])
