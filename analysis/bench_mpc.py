"""MPC update time over problems recorded from closed-loop runs.

For each gait (trot, bound, gallop) and horizon (10, 16), runs the gait's
scenario and records every force-planning problem the ConvexMpc solved
(analysis/mpc_problems.py). It prints two distributions (median, p99, max):

- closed loop: the whole periodic update as it ran in the simulation
  (inputs, the reference included, leg kinematics, model matrices,
  condensing, coefficient updates, solve), default solver (OSQP);
- replay: the MPC's own computation (the reference from ReferenceTrajectory's
  recorded inputs, model matrices, condensing, coefficient updates, solve)
  re-run on the recorded problems with each solver, for the
  persistent planner and for a baseline that rebuilds its program from
  scratch every update, with the ratio of their medians, so that the figure
  holds on a noisy machine.

  .venv/bin/python analysis/bench_mpc.py [--gaits trot bound gallop] [--horizons 10 16]
"""

import argparse
import time

import numpy as np

from analysis.mpc_problems import GAIT_RUNS, RecordedProblems, record_problems
from cheetah3.controller_config import SOLVERS, MpcConfig
from cheetah3.mpc.force_planner import CondensedForcePlanner


def replay_times(problems: RecordedProblems, solver: str, repeats: int) -> tuple[np.ndarray, np.ndarray]:
    """Update times (ms) over the recorded problems: the reference from
    ReferenceTrajectory's recorded inputs, then the planner's solve. Returns
    (persistent, rebuilt), pooled over `repeats` passes of each, alternating,
    so that both see the machine in the same state."""
    config = MpcConfig(horizon=problems.horizon, solver=solver, **problems.weights)
    persistent, rebuilt = [], []
    for _ in range(repeats):
        for times, rebuild in ((rebuilt, True), (persistent, False)):
            planner = CondensedForcePlanner(config, *problems.body, prebuild=not rebuild)
            previous = None
            for index in range(len(problems)):
                x0, recorded_reference, *rest = problems.arguments(index)
                start = time.perf_counter()
                reference = problems.recompute_reference(index)
                if rebuild:
                    planner = CondensedForcePlanner(config, *problems.body, prebuild=False)
                previous = planner.solve(
                    x0,
                    reference,
                    *rest,
                    previous_forces=previous,
                    steps_since_last_solve=problems.warm_start_shift(index),
                ).forces
                times.append(time.perf_counter() - start)
                np.testing.assert_allclose(reference, recorded_reference, atol=1e-9)
    return np.array(persistent) * 1e3, np.array(rebuilt) * 1e3


def _row(label: str, times: np.ndarray, baseline: np.ndarray | None = None) -> str:
    ratio = f"{np.median(baseline) / np.median(times):8.2f}x" if baseline is not None else ""
    return (
        f"  {label:28s} {np.median(times):8.3f} {np.percentile(times, 99):8.3f} {np.max(times):8.3f} "
        f"{len(times):6d} {ratio}"
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--gaits", nargs="+", default=list(GAIT_RUNS), choices=list(GAIT_RUNS))
    parser.add_argument("--horizons", nargs="+", type=int, default=[10, 16])
    parser.add_argument("--repeats", type=int, default=3, help="replay passes over the recorded problems")
    args = parser.parse_args()
    print(f"  {'':28s} {'median':>8} {'p99':>8} {'max':>8} {'count':>6} {'speed-up':>9}   (ms)")
    for gait in args.gaits:
        for horizon in args.horizons:
            problems, run = record_problems(gait, horizon)
            fell = f" (fell at {run.time_of_fall:.1f} s)" if run.fell else ""
            print(f"{gait}, horizon {horizon}: {len(problems)} problems from {GAIT_RUNS[gait][0]}{fell}")
            records = [r for r in run.mpc_records if r.time >= 1.0]
            print(_row("closed loop, whole update", np.array([r.update_time for r in records]) * 1e3))
            for solver in SOLVERS:
                persistent, baseline = replay_times(problems, solver, args.repeats)
                print(_row(f"replay {solver}, rebuilt", baseline, baseline))
                print(_row(f"replay {solver}, persistent", persistent, baseline))


if __name__ == "__main__":
    main()
