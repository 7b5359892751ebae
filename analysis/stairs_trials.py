"""Blind stairs with debris over several random debris layouts: the
stairs.yaml scenario (flying trot up 4 steps, across the landing and down,
on the state estimator) once per debris seed. Prints, per layout, whether
the robot fell, how far it got, its highest body point and its largest roll
and pitch; the paper's test is 3 attempts.

  .venv/bin/python analysis/stairs_trials.py [--seeds 1 2 3] [--workers 2] [--seconds S]
"""

import argparse
from concurrent.futures import ProcessPoolExecutor

import numpy as np


def attempt(seed: int, seconds: float | None = None) -> dict:
    """One layout of debris (`seed`): the stairs scenario, for `seconds`
    simulated (default: the scenario's), and how it went."""
    from cheetah3.diagrams import SCENARIOS_DIR
    from cheetah3.diagrams.metrics import body_motion
    from cheetah3.diagrams.runner import build_diagram, run_diagram
    from cheetah3.diagrams.scenario import load_scenario

    scenario = load_scenario(SCENARIOS_DIR / "stairs.yaml")
    scenario.terrain.debris.seed = seed
    if seconds is not None:
        scenario.duration = seconds
    run = run_diagram(build_diagram(scenario))
    motion = body_motion(run)
    stairs = scenario.terrain.stairs
    far_side = stairs.start + 2 * stairs.steps * stairs.tread + stairs.landing
    return {
        "seed": seed,
        "fell": run.fell,
        "final_x": float(run.robot_states[-1, 4]),
        "crossed": bool(run.robot_states[-1, 4] > far_side and not run.fell),
        "top_z": float(run.robot_states[:, 6].max()),
        "max_roll_deg": float(np.degrees(np.abs(motion["roll"]).max())),
        "max_pitch_deg": float(np.degrees(np.abs(motion["pitch"]).max())),
    }


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 3])
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--seconds", type=float, help="simulated seconds of each attempt (default: the scenario's)")
    args = parser.parse_args(argv)
    with ProcessPoolExecutor(args.workers) as pool:
        results = list(pool.map(attempt, args.seeds, [args.seconds] * len(args.seeds)))
    print(f"{'seed':>5} {'result':>10} {'final x':>8} {'top z':>6} {'max roll':>9} {'max pitch':>10}")
    for r in results:
        outcome = "FELL" if r["fell"] else ("crossed" if r["crossed"] else "stopped")
        print(
            f"{r['seed']:5d} {outcome:>10} {r['final_x']:8.2f} {r['top_z']:6.2f} "
            f"{r['max_roll_deg']:8.1f}d {r['max_pitch_deg']:9.1f}d"
        )
    print(f"\n{sum(r['crossed'] for r in results)} of {len(results)} layouts: up and down the stairs without a fall")


if __name__ == "__main__":
    main()
