"""The ground-reaction-force planner: the condensed QP of Sec. IV-D solved
through persistent Drake MathematicalPrograms.

Swing-foot forces are eliminated (Sec. IV-D), so the number of decision
variables is 3 x (stance foot-steps in the horizon). One MathematicalProgram is
built per such size the first time it is needed and reused afterwards: per
solve only the cost coefficients (H, g) change, in place
(`QuadraticCost.UpdateCoefficients`); the friction-pyramid constraint of a
given size never changes. Each solve is warm-started from the previous plan,
shifted by the steps that have elapsed; the caller keeps that plan (in a
Drake context: ConvexMpc's state) and passes it in, so that a solve is a
function of its arguments.

For speed (analysis/bench_mpc.py): the programs of every size are built when
the planner is, the decision variables are the forces in units of
FORCE_SCALE (so that the solver sees coefficients near one), and OSQP runs
with a small rho and no Ruiz scaling of its own, which brings a warm-started
trot problem from about 125 ADMM iterations to 20.

Before the program, the core: H is positive definite, so the cost's
unconstrained minimiser U = -H^-1 g (one Cholesky factorisation) is the
QP's solution whenever it lies within the constraints (the KKT conditions
hold with every multiplier zero; the QP is strictly convex, so its solution
is unique, and it is the point the solvers converge to). Of the problems of
analysis/bench_mpc.py's runs, 87 % of the trot's, 60 % of the bound's, 80 %
of the gallop's and every standing plan of the Mini Cheetah (240 forces)
are solved so. Where a force is at a bound of the pyramid, the core goes on
from that minimiser to the exact solution by Goldfarb and Idnani's dual
active-set method (cheetah3/pyramid_qp.hpp: the most violated bound made
active at each step; MIT's MPC solves the QP with qpOASES, an active-set
method too); a plan with joint-torque bounds (config.torque_limits) that
the core's plan breaks, or one the core cannot solve, goes to the
MathematicalProgram and its solver (config.solver: OSQP or Clarabel). On
the Mini Cheetah's 240 forces the program took 4 to 36 ms where a bound
binds (OSQP's set-up and iterations), the core 0.5 to 1.9 ms.
"""

from __future__ import annotations

import dataclasses
import time

import numpy as np
from pydrake.solvers import ClarabelSolver, MathematicalProgram, OsqpSolver, SolverOptions

from cheetah3 import _core
from cheetah3.config_fields import validate
from cheetah3.controller_config import MpcConfig
from cheetah3.mpc import single_rigid_body as srb
from cheetah3.mpc.condensed_qp import (
    NUM_FEET,
    CondensedHorizon,
    condensed_cost,
    condensed_prediction,
    stance_columns,
)
from cheetah3.mpc.friction_pyramid import friction_pyramid
from cheetah3.mpc.lumped_body import stance_sets

YAW = srb.ORIENTATION.start + 2  # the yaw in the single-rigid-body state
FORCE_SCALE = 100.0  # N per unit of the decision variables
# OSQP settings (see the module docstring); eps in the scaled units, 1e-3 N
OSQP_OPTIONS = (
    ("eps_abs", 1e-5),
    ("eps_rel", 1e-5),
    ("max_iter", 4000),
    ("rho", 0.01),
    ("scaling", 0),
    ("check_termination", 5),
    ("verbose", 0),
    ("polishing", 0),
)


class SolveStatus:
    """Status codes of a force plan (the `status` output of ConvexMpc)."""

    SOLVED = 0
    FAILED = 1  # the solver failed; the plan is the fallback
    NO_CONTACT = 2  # no foot in stance anywhere in the horizon: zero forces
    NON_FINITE = 3  # a non-finite state, reference or foothold: the last good plan, shifted


@dataclasses.dataclass
class ForcePlan:
    """forces (k, 4, 3) world-frame GRFs on the robot (N); status; solve_time
    (s, the whole update: model, condensing, solve); num_variables;
    interior: solved as the cost's unconstrained minimiser (no constraint
    active), without the solver; active_set: solved in the core with
    constraints of the pyramid active (the dual active-set method), without
    the solver."""

    forces: np.ndarray
    status: int
    solve_time: float
    num_variables: int
    interior: bool = False
    active_set: bool = False


@dataclasses.dataclass
class TorqueBounds:
    """Joint-torque limits as linear bounds on the forces: for foot i,
    lower_i <= maps_i f_i <= upper_i (maps (4, 3, 3), lower and upper (4, 3)),
    applied at the foot-steps where `applies` (k, 4) is true."""

    maps: np.ndarray
    lower: np.ndarray
    upper: np.ndarray
    applies: np.ndarray


@dataclasses.dataclass
class _Program:
    prog: MathematicalProgram
    variables: np.ndarray
    cost: object
    torque: object


class CondensedForcePlanner:
    """Plans the ground reaction forces over the horizon (eq. 18-32)."""

    def __init__(
        self,
        config: MpcConfig,
        mass: float,
        inertia_body: np.ndarray,
        gravity: float = 9.81,
        prebuild: bool = True,
        interior_first: bool = True,
        stance_inertias: np.ndarray | None = None,
        active_set: bool = True,
    ):
        """prebuild: build the programs of every size now (else each when
        first needed). interior_first: try the unconstrained minimiser
        before the program (the module docstring); False: every plan from
        the solver (the planner before the interior solve, for the
        benchmark). active_set: where a bound of the pyramid binds, the
        core's dual active-set solve before the program (False: the program,
        as the planner did before it). stance_inertias: (16, 3, 3) the body's inertia for each
        set of feet in stance (LumpedBody.stance_inertias), each step's B_c
        then that of its stance; None: inertia_body at every step."""
        validate(config, "mpc")
        self.config = config
        self.mass = float(mass)
        self.inertia_body = np.asarray(inertia_body, dtype=float)
        self._inertia_body_inverse = np.linalg.inv(self.inertia_body)
        self._stance_inverses = None if stance_inertias is None else np.linalg.inv(stance_inertias)
        self.gravity = gravity
        self.interior_first = bool(interior_first)
        self.active_set = bool(active_set)
        self._step_weights = np.append(np.asarray(config.state_weights, dtype=float), 0.0)
        self._state_weights = np.tile(self._step_weights, config.horizon)
        self._solver = OsqpSolver() if config.solver == "osqp" else ClarabelSolver()
        self._options = SolverOptions()
        if config.solver == "osqp":
            for name, value in OSQP_OPTIONS:
                self._options.SetOption(OsqpSolver.id(), name, value)
        self._programs: dict[int, _Program] = {}
        for num_foot_steps in range(1, NUM_FEET * config.horizon + 1 if prebuild else 1):
            self._program(3 * num_foot_steps)

    def _program(self, num_variables: int) -> _Program:
        program = self._programs.get(num_variables)
        if program is None:
            prog = MathematicalProgram()
            variables = prog.NewContinuousVariables(num_variables, "f")
            cost = prog.AddQuadraticCost(np.eye(num_variables), np.zeros(num_variables), variables, is_convex=True)
            C, lower, upper = friction_pyramid(
                num_variables // 3, self.config.mu, self.config.f_min / FORCE_SCALE, self.config.f_max / FORCE_SCALE
            )
            prog.AddLinearConstraint(C, lower, upper, variables)
            torque = None
            if self.config.torque_limits:
                unbounded = np.full(num_variables, np.inf)
                torque = prog.AddLinearConstraint(np.eye(num_variables), -unbounded, unbounded, variables)
            program = self._programs[num_variables] = _Program(prog, variables, cost, torque)
        return program

    @staticmethod
    def _torque_rows(columns: np.ndarray, bounds: TorqueBounds | None):
        """The block-diagonal constraint (n x n) and its bounds over the stance
        variables: the torque map of each bounded foot-step, else free rows."""
        n = len(columns)
        matrix = np.eye(n)
        lower = np.full(n, -np.inf)
        upper = np.full(n, np.inf)
        if bounds is not None:  # maps f = maps FORCE_SCALE u: bounds on maps u
            foot_steps = columns[::3] // 3
            steps, feet = np.divmod(foot_steps, NUM_FEET)
            for row, (step, foot) in enumerate(zip(steps, feet)):
                if bounds.applies[step, foot]:
                    block = slice(3 * row, 3 * row + 3)
                    matrix[block, block] = bounds.maps[foot]
                    lower[block] = bounds.lower[foot] / FORCE_SCALE
                    upper[block] = bounds.upper[foot] / FORCE_SCALE
        return matrix, lower, upper

    def prediction_matrices(
        self,
        reference: np.ndarray,
        foot_positions_relative: np.ndarray,
        dt: float,
        columns: np.ndarray | None = None,
        contact_schedule: np.ndarray | None = None,
    ) -> tuple[np.ndarray, np.ndarray]:
        """A_qp, B_qp (eq. 27) for the reference (k, 13) and feet r (k, 4, 3);
        only the given columns of B_qp if `columns` is set.

        A_c uses the average yaw of the reference; B_c of step j the yaw and
        foot positions of step j (Sec. IV-C), and the inertia of its stance
        in `contact_schedule` (k, 4) where the planner has stance inertias
        (None: all four feet's)."""
        k = len(reference)
        columns = np.arange(3 * NUM_FEET * k) if columns is None else columns
        return condensed_prediction(self._horizon(reference, foot_positions_relative, columns, dt, contact_schedule))

    def _horizon(
        self,
        reference: np.ndarray,
        feet: np.ndarray,
        columns: np.ndarray,
        dt: float,
        contact_schedule: np.ndarray | None = None,
    ) -> CondensedHorizon:
        """The condensed QP's model of this body over the reference's steps:
        each step's inertia that of its stance where the planner has stance
        inertias and a schedule is given, else the body's."""
        inverse = self._inertia_body_inverse
        if self._stance_inverses is not None and contact_schedule is not None:
            inverse = self._stance_inverses[stance_sets(contact_schedule)]
        return CondensedHorizon(reference[:, YAW], feet, columns, self.mass, inverse, dt)

    def solve(
        self,
        x0: np.ndarray,
        reference: np.ndarray,
        contact_schedule: np.ndarray,
        foot_positions_relative: np.ndarray,
        dt: float,
        previous_forces: np.ndarray | None = None,
        steps_since_last_solve: int = 1,
        torque_bounds: TorqueBounds | None = None,
    ) -> ForcePlan:
        """Solves eq. 29-30 and returns the force plan.

        Args:
          x0: the current 13-state.
          reference: (k, 13) reference states x_{1..k, ref}; k at most the
            config's horizon (a gait's own, shorter horizon: GaitTable.horizon).
          contact_schedule: (k, 4) 1 where a foot is in stance at a step.
          foot_positions_relative: (k, 4, 3) r_i per step, world frame (m).
          dt: the MPC step (s).
          previous_forces: (k, 4, 3) the last plan (None before the first):
            shifted by `steps_since_last_solve`, the warm start, and the plan
            kept when nothing finite is given to plan on.
          torque_bounds: joint-torque limits on the forces, or None; the
            programs carry the rows for them only with config.torque_limits.
        """
        start = time.perf_counter()
        if torque_bounds is not None and not self.config.torque_limits:
            raise ValueError("torque_bounds given to a planner built without mpc.torque_limits")
        contact_schedule = np.asarray(contact_schedule, dtype=float)
        k = len(contact_schedule)
        columns = stance_columns(contact_schedule)
        forces = np.zeros(k * NUM_FEET * 3)
        if len(columns) == 0:
            return ForcePlan(forces.reshape(k, NUM_FEET, 3), SolveStatus.NO_CONTACT, time.perf_counter() - start, 0)
        total = np.add.reduce  # np.sum's reduction, without its Python wrapper
        if not np.isfinite(total(x0, None) + total(reference, None) + total(foot_positions_relative, None)):
            # nothing to plan on: the last good plan, shifted to now
            plan = self._warm_start(previous_forces, contact_schedule, steps_since_last_solve).reshape(k, NUM_FEET, 3)
            return ForcePlan(plan, SolveStatus.NON_FINITE, time.perf_counter() - start, len(columns))
        # eq. 27-32 from the model's structure, in the compiled core; in the
        # scaled variables u = f / FORCE_SCALE: B_qp u FORCE_SCALE, K FORCE_SCALE^2
        H, g = condensed_cost(
            self._horizon(reference, foot_positions_relative, columns, dt, contact_schedule),
            x0,
            reference,
            self._step_weights,
            self.config.force_weight * FORCE_SCALE**2,
            FORCE_SCALE,
        )
        torque_rows = None if torque_bounds is None else self._torque_rows(columns, torque_bounds)
        if self.interior_first:
            mu, f_min, f_max = self.config.mu, self.config.f_min / FORCE_SCALE, self.config.f_max / FORCE_SCALE
            if self.active_set:
                U, solved, active = _core.pyramid_qp(H, g, mu, f_min, f_max)
            else:
                U, solved, active = _core.interior_minimizer(H, g, mu, f_min, f_max)
            if solved and torque_rows is not None:
                # the pyramid's solution is the torque-bounded QP's where it keeps those bounds too
                matrix, lower, upper = torque_rows
                torques = matrix @ U
                solved = bool(np.all(torques >= lower) and np.all(torques <= upper))
            if solved:
                forces[columns] = U * FORCE_SCALE
                plan = forces.reshape(k, NUM_FEET, 3)
                return ForcePlan(
                    plan,
                    SolveStatus.SOLVED,
                    time.perf_counter() - start,
                    len(columns),
                    interior=active == 0,
                    active_set=active > 0,
                )
        program = self._program(len(columns))
        program.cost.evaluator().UpdateCoefficients(H, g, 0.0, is_convex=True)
        if program.torque is not None:
            program.torque.evaluator().UpdateCoefficients(*(torque_rows or self._torque_rows(columns, None)))
        guess = self._warm_start(previous_forces, contact_schedule, steps_since_last_solve)[columns]
        try:
            result = self._solver.Solve(program.prog, guess / FORCE_SCALE, self._options)
            solution = result.get_x_val() if result.is_success() else None
        except RuntimeError:  # a solver that raises instead of reporting a failure: a failed solve
            solution = None
        if solution is not None and np.isfinite(solution.sum()):
            forces[columns] = solution * FORCE_SCALE  # the program's only variables
            status = SolveStatus.SOLVED
        else:
            forces[columns] = guess
            status = SolveStatus.FAILED
        return ForcePlan(forces.reshape(k, NUM_FEET, 3), status, time.perf_counter() - start, len(columns))

    def _warm_start(self, previous: np.ndarray | None, contact_schedule: np.ndarray, shift: int) -> np.ndarray:
        """The previous plan (k, 4, 3) shifted by `shift` steps, its last step
        repeated; without one, the weight shared among the feet in stance."""
        k = len(contact_schedule)
        if previous is None:
            guess = self.fallback_plan(contact_schedule)
        else:
            previous = np.asarray(previous, dtype=float).reshape(k, NUM_FEET, 3)
            shift = min(max(int(shift), 0), k - 1)
            guess = np.concatenate([previous[shift:], np.repeat(previous[-1:], shift, axis=0)])
            missing = (guess[:, :, 2] < self.config.f_min) & (contact_schedule > 0.5)
            guess[missing, 2] = self.config.f_min
        return guess.ravel()

    def fallback_plan(self, contact_schedule: np.ndarray) -> np.ndarray:
        """Forces that hold the body still: weight shared among the feet in
        stance at each step, (k, 4, 3)."""
        stance = np.maximum(contact_schedule.sum(axis=1, keepdims=True), 1.0)
        forces = np.zeros((len(contact_schedule), NUM_FEET, 3))
        forces[:, :, 2] = self.mass * self.gravity / stance * contact_schedule
        return forces
