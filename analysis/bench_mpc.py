"""MPC update time over problems recorded from a closed-loop trot.

Runs the trot scenario for a few seconds, records every force-planning
problem the ConvexMpc solved, then re-solves them with each solver and
prints the distribution of the whole update (model, condensing, solve) for
the persistent planner, beside a baseline that rebuilds the program from
scratch each update.

  .venv/bin/python analysis/bench_mpc.py [--seconds 4]
"""

import argparse
import time

import numpy as np

from cheetah3.controller_config import MpcConfig
from cheetah3.mpc.force_planner import CondensedForcePlanner
from diagrams import SCENARIOS_DIR
from diagrams.scenario import load_scenario
from diagrams.simulation import build_simulation, run_simulation


def record_problems(seconds: float) -> tuple[list[tuple], object]:
    scenario = load_scenario(SCENARIOS_DIR / "trot.yaml")
    scenario.duration = seconds
    simulation = build_simulation(scenario)
    planner = simulation.controller.mpc.planner
    problems = []
    solve = planner.solve

    def recording_solve(*args, **kwargs):
        problems.append(tuple(np.copy(a) if isinstance(a, np.ndarray) else a for a in args))
        return solve(*args, **kwargs)

    planner.solve = recording_solve
    run_simulation(simulation)
    return problems, simulation.controller.body


def time_updates(problems, body, solver: str, rebuild: bool) -> np.ndarray:
    config = MpcConfig(solver=solver)
    planner = CondensedForcePlanner(config, body.mass, body.inertia, body.gravity)
    times = []
    for problem in problems:
        if rebuild:
            start = time.perf_counter()
            planner = CondensedForcePlanner(config, body.mass, body.inertia, body.gravity)
            planner.solve(*problem)
            times.append(time.perf_counter() - start)
        else:
            times.append(planner.solve(*problem).solve_time)
    return np.array(times) * 1e3


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--seconds", type=float, default=4.0, help="simulated trot to record (s)")
    args = parser.parse_args()
    problems, body = record_problems(args.seconds)
    print(f"{len(problems)} MPC problems recorded from {args.seconds:g} s of trot (horizon 10, 33 ms)")
    print(f"{'solver':>9} {'variant':>11} {'median ms':>10} {'p99 ms':>8} {'max ms':>8} {'speed-up':>9}")
    for solver in ("osqp", "clarabel"):
        baseline = time_updates(problems, body, solver, rebuild=True)
        persistent = time_updates(problems, body, solver, rebuild=False)
        for name, times in (("rebuilt", baseline), ("persistent", persistent)):
            ratio = np.median(baseline) / np.median(times)
            print(
                f"{solver:>9} {name:>11} {np.median(times):10.3f} {np.percentile(times, 99):8.3f} "
                f"{np.max(times):8.3f} {ratio:8.2f}x"
            )


if __name__ == "__main__":
    main()
