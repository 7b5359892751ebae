"""Soak run: 10 simulated minutes of trotting with a gait switch every 20 s
(trot, flying trot, pace, trot, ...), with the process's memory measured
every simulated minute. Reports falls, non-finite states and the memory
growth after the first minute.

  .venv/bin/python analysis/soak.py [--minutes 10] [--estimator]
"""

import argparse
import resource
import time

import numpy as np

from diagrams.runner import build_diagram, start_simulator
from diagrams.scenario import parse_scenario
from diagrams.simulated_robot import has_fallen

GAITS = ["trot", "flying_trot", "pace"]


def soak_scenario(minutes: float, estimator: bool) -> str:
    lines = [f"duration: {60.0 * minutes}", "log_period: 1.0", "commands:"]
    t = 0.0
    index = 0
    while t < 60.0 * minutes:
        vx = 0.8 if index % 2 == 0 else 0.4
        lines.append(f"  - {{time: {t}, gait: {GAITS[index % len(GAITS)]}, vx: {vx}}}")
        t += 20.0
        index += 1
    if estimator:
        lines.append("state_source: estimator")
    return "\n".join(lines) + "\n"


def resident_megabytes() -> float:
    """Current resident set size (MB), from /proc (peak RSS where unavailable)."""
    try:
        with open("/proc/self/statm") as statm:
            return int(statm.read().split()[1]) * resource.getpagesize() / 1e6
    except OSError:
        return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1e3


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--minutes", type=float, default=10.0)
    parser.add_argument("--estimator", action="store_true")
    args = parser.parse_args()
    scenario = parse_scenario(soak_scenario(args.minutes, args.estimator), "soak")
    simulation = build_diagram(scenario)
    simulator = start_simulator(simulation)
    context = simulator.get_mutable_context()
    truth = simulation.station.robot.ground_truth
    start = time.perf_counter()
    memory = []
    fell_at = None
    finite = True
    for minute in range(1, int(np.ceil(args.minutes)) + 1):
        for second in range(60):
            simulator.AdvanceTo(min(60.0 * (minute - 1) + second + 1.0, scenario.duration))
            state = truth.get_output_port().Eval(truth.GetMyContextFromRoot(context))
            finite = finite and bool(np.all(np.isfinite(state)))
            if has_fallen(state):
                fell_at = context.get_time()
                break
        memory.append(resident_megabytes())
        print(f"  minute {minute}: t = {context.get_time():.0f} s, RSS {memory[-1]:.1f} MB", flush=True)
        if fell_at is not None:
            break
    wall = time.perf_counter() - start
    growth = memory[-1] - memory[0] if len(memory) > 1 else 0.0
    per_minute = growth / max(len(memory) - 1, 1)
    print(
        f"soak: {context.get_time():.0f} s simulated in {wall:.0f} s; fell: {fell_at is not None}"
        + (f" at {fell_at:.1f} s" if fell_at else "")
        + f"; all states finite: {finite}; memory {memory[0]:.1f} -> {memory[-1]:.1f} MB "
        f"({per_minute:+.2f} MB per simulated minute after the first); "
        f"MPC solves recorded {len(simulation.controller.mpc.records)}"
    )


if __name__ == "__main__":
    main()
