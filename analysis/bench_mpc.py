"""MPC update time over problems recorded from closed-loop runs, before and
after the interior solve, back to back.

For each gait (trot, bound, gallop, and the Mini Cheetah's standing plans of
240 forces) and horizon (10, 16; the Mini Cheetah its own 20), runs the
gait's scenario and records every force-planning problem the ConvexMpc
solved (analysis/mpc_problems.py). It prints distributions (median, p99,
max, in ms):

- closed loop: the whole periodic update as it ran in the simulation
  (inputs, the reference included, leg kinematics, condensing, solve);
- replay: the MPC's own computation (the reference from ReferenceTrajectory's
  recorded inputs, then CondensedForcePlanner.solve: condensing in the core,
  the core's solve, the program's where the core cannot) re-run on the
  recorded problems, for each solver, in alternating passes of `before`
  (every plan from the MathematicalProgram's solver, as the planner did
  before the core's solves), `interior` (the unconstrained minimiser first,
  the program where a bound binds) and `after` (the interior, then the
  core's dual active-set solve where a bound binds), with the ratio of each
  median to before's, and the shares of plans the interior and the active
  set solved;
- the QP alone: on each recorded problem's H and g, the program's solve
  (coefficients updated, Drake's solver, warm-started from the recorded
  plan) against the core's (the interior minimiser, or the dual active set
  from it where a bound binds), alternating.

Before and after it prints the machine's phase (the seconds that
`python -c "sum(range(3*10**7))"` takes) and its load average: the machine
is shared, so compare the ratios, and medians over many solves.

  .venv/bin/python analysis/bench_mpc.py [--gaits trot bound gallop mini_cheetah_stand] [--horizons 10 16]
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import time

import numpy as np

from analysis.mpc_problems import GAIT_RUNS, RecordedProblems, record_problems
from cheetah3 import _core
from cheetah3.controller_config import SOLVERS, MpcConfig
from cheetah3.mpc.condensed_qp import CondensedHorizon, condensed_cost, stance_columns
from cheetah3.mpc.force_planner import FORCE_SCALE, YAW, CondensedForcePlanner

OWN_HORIZON = ("mini_cheetah_stand",)  # gaits benchmarked at their scenario's own horizon


def machine_phase() -> str:
    """The machine's phase: the wall time of sum(range(3e7)) in a fresh
    interpreter, and the load average over 1 minute."""
    start = time.perf_counter()
    subprocess.run([sys.executable, "-c", "sum(range(3*10**7))"], check=True)
    return f"phase {time.perf_counter() - start:.2f} s (sum(range(3*10**7))), load {os.getloadavg()[0]:.2f}"


def replay_times(problems: RecordedProblems, solver: str, repeats: int) -> dict[str, np.ndarray]:
    """Update times (ms) over the recorded problems, the reference from
    ReferenceTrajectory's recorded inputs, then the planner's solve, each
    problem warm-started from the plan before it: "before" (every plan from
    the solver), "interior" (the interior first, else the solver) and
    "after" (the interior, else the core's active set), pooled over
    `repeats` alternating passes of each so that all see the machine in the
    same state; also "inside" and "active_set", 1 where the after planner's
    plan was the interior solution, the active set's."""
    config = MpcConfig(horizon=problems.horizon, solver=solver, **problems.weights)
    planners = {
        "before": CondensedForcePlanner(config, *problems.body, interior_first=False),
        "interior": CondensedForcePlanner(config, *problems.body, active_set=False),
        "after": CondensedForcePlanner(config, *problems.body),
    }
    times: dict[str, list] = {"before": [], "interior": [], "after": [], "inside": [], "active_set": []}
    for _ in range(repeats):
        for label, planner in planners.items():
            previous = None
            for index in range(len(problems)):
                x0, recorded_reference, *rest = problems.arguments(index)
                start = time.perf_counter()
                reference = problems.recompute_reference(index)
                plan = planner.solve(
                    x0,
                    reference,
                    *rest,
                    previous_forces=previous,
                    steps_since_last_solve=problems.warm_start_shift(index),
                )
                times[label].append(time.perf_counter() - start)
                previous = plan.forces
                if label == "after":
                    times["inside"].append(float(plan.interior))
                    times["active_set"].append(float(plan.active_set))
                np.testing.assert_allclose(reference, recorded_reference, atol=1e-9)
    shares = ("inside", "active_set")
    return {label: np.array(values) * (1.0 if label in shares else 1e3) for label, values in times.items()}


def qp_alone_times(problems: RecordedProblems, solver: str, repeats: int) -> dict[str, np.ndarray]:
    """Times (ms) of the QP alone on each recorded problem's H and g:
    "program" (UpdateCoefficients and Drake's Solve, warm-started from the
    recorded plan) and "core" (the core's solve: the interior minimiser,
    the dual active set from it where a bound binds), alternating,
    `repeats` times each."""
    config = MpcConfig(horizon=problems.horizon, solver=solver, **problems.weights)
    planner = CondensedForcePlanner(config, *problems.body, prebuild=False)
    mass, inertia, _ = problems.body
    inverse = np.linalg.inv(inertia)
    weights = np.append(np.asarray(config.state_weights, dtype=float), 0.0)
    mu, f_min, f_max = config.mu, config.f_min / FORCE_SCALE, config.f_max / FORCE_SCALE
    times: dict[str, list] = {"program": [], "core": []}
    for index in range(len(problems)):
        x0, reference, schedule, feet, dt = problems.arguments(index)
        columns = stance_columns(schedule)
        alpha = config.force_weight * FORCE_SCALE**2
        horizon = CondensedHorizon(reference[:, YAW], feet, columns, mass, inverse, dt)
        H, g = condensed_cost(horizon, x0, reference, weights, alpha, FORCE_SCALE)
        program = planner._program(len(columns))
        guess = problems.forces[index].ravel()[columns] / FORCE_SCALE
        for _ in range(repeats):
            start = time.perf_counter()
            program.cost.evaluator().UpdateCoefficients(H, g, 0.0, is_convex=True)
            planner._solver.Solve(program.prog, guess, planner._options)
            middle = time.perf_counter()
            _core.pyramid_qp(H, g, mu, f_min, f_max)
            times["program"].append(middle - start)
            times["core"].append(time.perf_counter() - middle)
    return {label: np.array(values) * 1e3 for label, values in times.items()}


def _row(label: str, times: np.ndarray, baseline: np.ndarray | None = None) -> str:
    ratio = f"{np.median(baseline) / np.median(times):8.2f}x" if baseline is not None else ""
    return (
        f"  {label:30s} {np.median(times):8.3f} {np.percentile(times, 99):8.3f} {np.max(times):8.3f} "
        f"{len(times):6d} {ratio}"
    )


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--gaits", nargs="+", default=list(GAIT_RUNS), choices=list(GAIT_RUNS))
    parser.add_argument("--horizons", nargs="+", type=int, default=[10, 16])
    parser.add_argument("--repeats", type=int, default=10, help="replay passes over the recorded problems")
    parser.add_argument("--seconds", type=float, default=None, help="seconds of each run (default: the gait's)")
    parser.add_argument("--solvers", nargs="+", default=list(SOLVERS), choices=list(SOLVERS))
    args = parser.parse_args(argv)
    print(f"before: {machine_phase()}")
    print(f"  {'':30s} {'median':>8} {'p99':>8} {'max':>8} {'count':>6} {'speed-up':>9}   (ms)")
    for gait in args.gaits:
        for horizon in [None] if gait in OWN_HORIZON else args.horizons:
            problems, run = record_problems(gait, horizon, seconds=args.seconds)
            fell = f" (fell at {run.time_of_fall:.1f} s)" if run.fell else ""
            forces = int(np.median([problems.contact_schedule[i].sum() * 3 for i in range(len(problems))]))
            print(
                f"{gait}, horizon {problems.horizon}: {len(problems)} problems from {GAIT_RUNS[gait][0]}{fell}, "
                f"median {forces} forces"
            )
            start = GAIT_RUNS[gait][2]
            records = [r for r in run.mpc_records if r.time >= start]
            print(_row("closed loop, whole update", np.array([r.update_time for r in records]) * 1e3))
            for solver in args.solvers:
                times = replay_times(problems, solver, args.repeats)
                print(_row(f"replay {solver}, before", times["before"], times["before"]))
                print(_row(f"replay {solver}, interior", times["interior"], times["before"]))
                print(_row(f"replay {solver}, after", times["after"], times["before"]))
                print(
                    f"  {'':30s} (after: {100 * times['inside'].mean():.0f} % of plans solved in the interior, "
                    f"{100 * times['active_set'].mean():.0f} % by the active set)"
                )
                alone = qp_alone_times(problems, solver, args.repeats)
                print(_row(f"QP alone, {solver} program", alone["program"], alone["program"]))
                print(_row("QP alone, the core's solve", alone["core"], alone["program"]))
    print(f"after: {machine_phase()}")


if __name__ == "__main__":
    main()
