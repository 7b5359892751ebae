"""Soak run: every gait in turn, over and over, for 10 simulated minutes,
with the process's memory measured at the end of every cycle. Reports
falls, non-finite states, the largest roll and pitch (the ground truth
checked every CHECK_PERIOD) and the memory growth per simulated minute after
the first cycle (the first use of each gait builds its MPC programs).

One cycle is GAIT_CYCLE: stand, then each gait at a speed well inside its
envelope, each entered from the trot (as an operator goes from gait to
gait), `--segment` seconds each.

  .venv/bin/python analysis/soak.py [--minutes 10 | --cycles N] [--segment 10] [--ground-truth]
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import resource
import time

import numpy as np

from cheetah3.diagrams.api import CommandSegment, Scenario
from cheetah3.diagrams.runner import build_diagram, start_simulator
from cheetah3.diagrams.simulated_robot import has_fallen
from cheetah3.robot.robot_state import RobotState

# (gait, forward speed m/s): every gait of the paper, each from the trot
GAIT_CYCLE = [
    ("stand", 0.0),
    ("trot", 0.8),
    ("flying_trot", 1.0),
    ("trot", 0.8),
    ("pace", 0.6),
    ("trot", 0.8),
    ("bound", 1.0),
    ("trot", 0.8),
    ("gallop", 1.5),
    ("trot", 0.8),
    ("pronk", 0.0),
    ("trot", 0.4),
    ("three_legged", 0.3),
    ("trot", 0.4),
]


def soak_scenario(cycles: int, segment: float, estimator: bool, physics: str = "drake") -> Scenario:
    """The scenario of `cycles` turns of GAIT_CYCLE, `segment` s a gait, on
    the `physics` engine."""
    commands, t = [], 0.0
    for _ in range(cycles):
        for gait, vx in GAIT_CYCLE:
            commands.append(CommandSegment(t, gait, vx=vx))
            t += segment
    return Scenario.for_robot(
        duration=cycles * len(GAIT_CYCLE) * segment,
        log_period=1.0,
        commands=commands,
        state_source="estimator" if estimator else "ground_truth",
        physics=physics,
    )


def resident_megabytes() -> float:
    """Current resident set size (MB), from /proc (peak RSS where unavailable)."""
    try:
        with open("/proc/self/statm") as statm:
            return int(statm.read().split()[1]) * resource.getpagesize() / 1e6
    except OSError:
        return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1e3


CHECK_PERIOD = 0.05  # s between the soak's looks at the ground truth


@dataclasses.dataclass
class SoakResult:
    """simulated and wall time (s), when it fell (None: it did not), whether
    every state was finite, the memory (MB) at the end of each cycle, and
    the largest |roll| and |pitch| seen (rad)."""

    simulated: float
    wall_time: float
    fell_at: float | None
    finite: bool
    memory: list[float]
    cycle_seconds: float
    max_roll: float = 0.0
    max_pitch: float = 0.0

    @property
    def growth_per_minute(self) -> float:
        """MB per simulated minute after the first cycle."""
        if len(self.memory) < 2:
            return 0.0
        return (self.memory[-1] - self.memory[0]) / ((len(self.memory) - 1) * self.cycle_seconds / 60.0)


def run_soak(
    cycles: int, segment: float = 10.0, estimator: bool = True, report=None, physics: str = "drake"
) -> SoakResult:
    """Runs `cycles` turns of GAIT_CYCLE (`segment` s a gait) on the
    `physics` engine, checking the ground truth every CHECK_PERIOD."""
    scenario = soak_scenario(cycles, segment, estimator, physics)
    simulation = build_diagram(scenario)
    simulator = start_simulator(simulation)
    context = simulator.get_mutable_context()
    world = simulation.station.world  # on the scenario's physics engine
    cycle_seconds = len(GAIT_CYCLE) * segment
    start = time.perf_counter()
    memory, fell_at, finite, tilt = [], None, True, np.zeros(2)
    for cycle in range(cycles):
        for check in range(math.ceil(cycle_seconds / CHECK_PERIOD - 1e-9)):
            simulator.AdvanceTo(min(cycle * cycle_seconds + (check + 1) * CHECK_PERIOD, (cycle + 1) * cycle_seconds))
            state = world.robot_state(context)
            finite = finite and bool(np.all(np.isfinite(state)))
            if finite:
                tilt = np.maximum(tilt, np.abs(RobotState.from_vector(state).rpy[:2]))
            if has_fallen(state, scenario.nominal_body_height):
                fell_at = context.get_time()
                break
        memory.append(resident_megabytes())
        if report is not None:
            report(f"  cycle {cycle + 1}: t = {context.get_time():.0f} s, RSS {memory[-1]:.1f} MB")
        if fell_at is not None:
            break
    return SoakResult(
        context.get_time(), time.perf_counter() - start, fell_at, finite, memory, cycle_seconds, *map(float, tilt)
    )


def main(argv: list[str] | None = None) -> SoakResult:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--minutes", type=float, default=10.0)
    parser.add_argument("--cycles", type=int, help="this many cycles instead of --minutes' worth")
    parser.add_argument("--segment", type=float, default=10.0, help="seconds in each gait")
    parser.add_argument("--ground-truth", action="store_true", help="feed the controller the plant's state")
    args = parser.parse_args(argv)
    cycles = args.cycles or max(1, math.ceil(60.0 * args.minutes / (len(GAIT_CYCLE) * args.segment) - 1e-9))
    result = run_soak(cycles, args.segment, not args.ground_truth, lambda line: print(line, flush=True))
    print(
        f"soak: {result.simulated:.0f} s simulated ({cycles} cycles of {len(GAIT_CYCLE)} gaits) in "
        f"{result.wall_time:.0f} s; fell: {result.fell_at is not None}"
        + (f" at {result.fell_at:.1f} s" if result.fell_at else "")
        + f"; largest roll {math.degrees(result.max_roll):.1f} deg, pitch {math.degrees(result.max_pitch):.1f} deg"
        + f"; all states finite: {result.finite}; memory {result.memory[0]:.1f} -> {result.memory[-1]:.1f} MB "
        f"({result.growth_per_minute:+.2f} MB per simulated minute after the first cycle)"
    )
    return result


if __name__ == "__main__":
    main()
