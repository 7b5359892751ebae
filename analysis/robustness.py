"""Monte Carlo robustness study on the sweep runner: random kicks (direction,
magnitude, timing), ground friction, an unmodelled payload, and rough ground
(random block heights up to an amplitude, a fresh layout each trial), each
over a range of levels with N random trials per level. Reports the success rate per
level with a 95 % Wilson interval, as a table and a plot.

A trial succeeds when the robot does not fall and, at the end, walks within
0.25 m/s of its command.

  .venv/bin/python analysis/robustness.py [--trials 20] [--out out/robustness] [--scheduler ADDRESS]
"""

import argparse
import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from analysis.sweep import SweepRunner  # noqa: E402

BASE = """
duration: 6.0
commands:
  - {time: 0.0, gait: trot}
  - {time: 0.5, gait: trot, vx: 0.5}
disturbances:
  - {time: 3.0, duration: 0.1, force: [0.0, 0.0, 0.0]}
payload: {mass: 0.0, position: [0.0, 0.0, 0.1]}
"""
KICK_IMPULSES = [40.0, 60.0, 80.0, 100.0, 120.0, 150.0]  # N s over 0.1 s
FRICTIONS = [0.3, 0.35, 0.4, 0.5, 0.7]  # trotting at 1 m/s
PAYLOADS = [5.0, 10.0, 15.0, 20.0, 25.0, 30.0, 40.0]  # kg
ROUGH_AMPLITUDES = [0.02, 0.04, 0.06, 0.08, 0.10, 0.12]  # m, trotting blind at 0.5 m/s
# condition -> (axis label, whether a higher level is harder)
CONDITIONS = {
    "kick": ("kick impulse (N s)", True),
    "friction": ("friction", False),
    "payload": ("payload (kg)", True),
    "rough": ("rough ground amplitude (m)", True),
}


def trial_points(trials: int, seed: int = 7) -> list[dict]:
    """Every (condition, level, trial) as a sweep point with its random draws."""

    def rng_for(condition: int, level: float) -> np.random.Generator:
        # one stream per (condition, level): adding levels leaves the others' draws alone
        return np.random.default_rng([seed, condition, int(round(level * 1000))])

    def kick(rng, impulse):
        angle = rng.uniform(0, 2 * np.pi)
        force = [round(10 * impulse * math.cos(angle), 3), round(10 * impulse * math.sin(angle), 3), 0.0]
        return {"disturbances.0.force": force, "disturbances.0.time": round(float(rng.uniform(2.0, 4.0)), 3)}

    def friction(rng, level):
        return {
            "terrain.friction": level,
            "commands.1.vx": 1.0,
            "commands.1.vy": round(float(rng.uniform(-0.2, 0.2)), 3),
        }

    def payload(rng, mass):
        position = [round(float(v), 3) for v in rng.uniform(-0.1, 0.1, 2)] + [0.1]
        return {"payload.mass": mass, "payload.position": position}

    def rough(rng, amplitude):
        seed = int(rng.integers(1_000_000))
        return {"terrain.kind": "rough", "terrain.rough.amplitude": amplitude, "terrain.rough.seed": seed}

    draws = [
        ("kick", KICK_IMPULSES, kick),
        ("friction", FRICTIONS, friction),
        ("payload", PAYLOADS, payload),
        ("rough", ROUGH_AMPLITUDES, rough),
    ]
    points = []
    for index, (condition, levels, draw) in enumerate(draws):
        for level in levels:
            rng = rng_for(index, level)
            for trial in range(trials):
                points.append({"_condition": condition, "_level": level, "_trial": trial, **draw(rng, level)})
    return points


def first_level_below(rows, condition: str, rate: float = 0.95) -> float | None:
    """The easiest level of `condition` whose success rate is below `rate`
    (levels ordered from easy to hard), or None if every level reaches it."""
    harder_is_higher = CONDITIONS[condition][1]
    levels = sorted((r for r in rows if r[0] == condition), key=lambda r: r[1], reverse=not harder_is_higher)
    return next((r[1] for r in levels if r[4] < rate), None)


def wilson_interval(successes: int, trials: int, z: float = 1.96) -> tuple[float, float]:
    """95 % Wilson score interval of a success rate."""
    if trials == 0:
        return 0.0, 1.0
    p = successes / trials
    center = (p + z * z / (2 * trials)) / (1 + z * z / trials)
    half = z * math.sqrt(p * (1 - p) / trials + z * z / (4 * trials * trials)) / (1 + z * z / trials)
    return max(0.0, center - half), min(1.0, center + half)


def summarize(table):
    """Rows of (condition, level, successes, trials, rate, low, high)."""
    rows = []
    for (condition, level), part in table.groupby(["_condition", "_level"]):
        command = part["commands.1.vx"].fillna(0.5) if "commands.1.vx" in part else 0.5
        ok = (~part["fell"].astype(bool)) & (np.abs(part["mean_vx"] - command) < 0.25)
        successes, trials = int(ok.sum()), len(part)
        rows.append(
            (condition, float(level), successes, trials, successes / trials, *wilson_interval(successes, trials))
        )
    return rows


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--trials", type=int, default=20)
    parser.add_argument("--out", default="out/robustness")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--scheduler")
    args = parser.parse_args()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    base = out / "base.yaml"
    base.write_text(BASE)
    points = trial_points(args.trials)
    # the sweep runner sets the dotted paths; _condition, _level and _trial are labels
    table = SweepRunner(base, points, out / "trials.csv").run(scheduler=args.scheduler, workers=args.workers)
    rows = summarize(table)
    print(f"\n{'condition':>10} {'level':>7} {'success':>9} {'rate':>6} {'95 % interval':>15}")
    for condition, level, successes, trials, rate, low, high in rows:
        print(f"{condition:>10} {level:7.2f} {successes:4d}/{trials:<4d} {rate:6.2f}   [{low:.2f}, {high:.2f}]")
    print()
    for condition in CONDITIONS:
        level = first_level_below(rows, condition)
        print(f"{condition:>10}: success first below 95 % at {'no level tried' if level is None else level}")
    figure, axes = plt.subplots(1, len(CONDITIONS), figsize=(17, 4))
    for axis, (condition, (label, _)) in zip(axes, CONDITIONS.items()):
        selected = [r for r in rows if r[0] == condition]
        levels = [r[1] for r in selected]
        rates = [r[4] for r in selected]
        errors = [[max(r[4] - r[5], 0.0) for r in selected], [max(r[6] - r[4], 0.0) for r in selected]]
        axis.errorbar(levels, rates, yerr=errors, fmt="o-", capsize=4)
        axis.axhline(0.95, color="red", linestyle="--", linewidth=1)
        axis.set_xlabel(label)
        axis.set_ylabel("success rate")
        axis.set_ylim(-0.05, 1.05)
        axis.grid(True)
    figure.suptitle(f"Robustness of the trot, {args.trials} trials per level (95 % Wilson intervals)")
    figure.tight_layout()
    figure.savefig(out / "robustness.png", dpi=100)
    print(f"\nwrote {out}/trials.csv and robustness.png")


if __name__ == "__main__":
    main()
