"""Real-time factor of the closed-loop trot (plant 1 ms, leg control 1 kHz,
MPC at the gait's step, estimator on), and where the time goes.

Runs the trot scenario twice: once plain, for the real-time factor (best of
`--repeats`), once under cProfile, whose exclusive times are summed per
system (by the module the code lives in) to show each system's share.

  .venv/bin/python analysis/bench_sim.py [--seconds 4] [--repeats 2] [--ground-truth]
"""

import argparse
import collections
import cProfile
import pstats

from diagrams import SCENARIOS_DIR
from diagrams.scenario import load_scenario
from diagrams.simulation import build_simulation, run_simulation

# module path fragment -> the system (or part) it belongs to
OWNERS = [
    ("systems/leg_controller", "LegController"),
    ("legs/", "LegController (swing/stance laws)"),
    ("robot/leg_kinematics", "leg kinematics (Pinocchio)"),
    ("systems/state_estimator", "StateEstimator"),
    ("estimation/", "StateEstimator (Kalman filter)"),
    ("systems/simulated_sensors", "SimulatedImu / JointEncoders"),
    ("systems/convex_mpc", "ConvexMpc"),
    ("mpc/", "ConvexMpc (planner)"),
    ("pydrake/solvers", "ConvexMpc (QP solver)"),
    ("systems/footstep_planner", "FootstepPlanner"),
    ("systems/gait_clock", "GaitClock"),
    ("gait/", "GaitClock (gait table)"),
    ("systems/operator_command", "OperatorCommandSource"),
    ("systems/reference", "ReferenceTrajectory"),
    ("systems/actuators", "Actuators"),
    ("robot/actuator_model", "Actuators"),
    ("robot/robot_state", "robot-state unpacking"),
    ("contact_logger", "logging"),
    ("numpy", "numpy internals"),
]


def _scenario(seconds: float, estimator: bool):
    scenario = load_scenario(SCENARIOS_DIR / "trot.yaml")
    scenario.duration = seconds
    scenario.state_source = "estimator" if estimator else "ground_truth"
    return scenario


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--seconds", type=float, default=4.0)
    parser.add_argument("--repeats", type=int, default=2)
    parser.add_argument("--ground-truth", action="store_true", help="feed the controller the plant's state")
    args = parser.parse_args()
    estimator = not args.ground_truth
    factors = []
    for _ in range(args.repeats):
        run = run_simulation(build_simulation(_scenario(args.seconds, estimator)))
        factors.append(run.duration / run.wall_time)
    print(
        f"trot, {args.seconds:g} s simulated, estimator {'on' if estimator else 'off'}: real-time factor "
        f"best {max(factors):.2f}, all {[round(f, 2) for f in factors]} "
        f"({1e6 / max(factors) / 1000:.0f} us of wall time per 1 ms step)"
    )
    simulation = build_simulation(_scenario(args.seconds, estimator))
    profiler = cProfile.Profile()
    profiler.enable()
    run_simulation(simulation)
    profiler.disable()
    stats = pstats.Stats(profiler).stats
    shares = collections.defaultdict(float)
    total = 0.0
    for (filename, _, function), (_, _, exclusive, _, _) in stats.items():
        total += exclusive
        owner = next((name for fragment, name in OWNERS if fragment in filename), None)
        if owner is None:
            owner = "Drake (plant, framework, C++)" if "AdvanceTo" in function or filename == "~" else "other Python"
        shares[owner] += exclusive
    print(f"\nwhere the time goes (profiled, {total:.2f} s in all; profiling slows Python down):")
    for owner, seconds in sorted(shares.items(), key=lambda item: -item[1]):
        print(f"  {owner:38s} {seconds:7.3f} s  {100 * seconds / total:5.1f} %")


if __name__ == "__main__":
    main()
