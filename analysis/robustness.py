"""How much disturbance the trot takes: per disturbance kind, the largest
level at which the robot walks on in at least 90 % of trials, shown with
a 95 % Wilson lower bound, on the sweep runner (Dask).

The kinds (each a ladder of levels from easy to hard):
  kick_fore_aft    a 0.1 s push along the body's x axis (forwards or
                   backwards at random), at a random time in 2-4 s: N s
  kick_lateral     the same push from the side
  friction         ground friction coefficient, trotting at 1 m/s with a
                   random sideways command up to 0.2 m/s
  payload_mass     an unmodelled mass at the body's centre, 0.1 m up: kg
  payload_offset   15 kg moved off the centre in a random horizontal
                   direction: m
  rough            blind trot over blocks of random height up to the
                   level (a fresh layout each trial): m

Every trial also draws its own seed: its sensor noise and, for the kicks,
the kick's time and direction come from it, in the Drake context. The
trials of a level that differ only in their seed (the kicks, the central
payload) run on one built diagram in one Dask task, each by Drake's
RandomSimulation (diagrams.monte_carlo); the others (friction with its
sideways command, the payload's offset, the rough layout) build their own.
A trial succeeds when the robot does not fall and, over the last second
(after every kick), walks within 0.25 m/s of its command in x and in y.

A level passes when the 95 % Wilson lower bound of its success rate reaches
0.9: at least 35 trials without a failure, or 55 with one; a second
failure fails it. Levels are tried in batches of 7 trials, starting at
each kind's middle level and stepping up after a pass, down after a fail,
until the largest passing level has a failing level above it (or is the
top of the ladder). The trials are kept in `trials.csv`, so an interrupted
study resumes where it stopped, and a later one with more levels reuses
every trial run before.

It writes OUT/trials.csv, OUT/robustness.png and OUT/robustness.md (the
table, stamped with the commit and date it was measured on, which
`analysis/docs_tables.py` renders into docs/studies/robustness.md once
copied to analysis/results/).

  .venv/bin/python analysis/robustness.py [--out out/robustness] [--workers 2] [--scheduler ADDRESS]
      [--kinds KIND ...] [--rounds N] [--batch N]

`--kinds`, `--rounds` and `--batch` make a partial study (some kinds, at most
N rounds, N trials a round): a smoke run, whose table says which levels are
still open.
"""

import argparse
import dataclasses
import math
from collections.abc import Callable
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from analysis import results_file  # noqa: E402
from analysis.sweep import SweepRunner, open_client  # noqa: E402

BASE = """
duration: 6.0
commands:
  - {time: 0.0, gait: trot}
  - {time: 0.5, gait: trot, vx: 0.5}
  - {time: 5.0, gait: trot, vx: 0.5}
disturbances:
  - {time: 3.0, duration: 0.1, force: [0.0, 0.0, 0.0]}
payload: {mass: 0.0, position: [0.0, 0.0, 0.1]}
"""
BASE_SPEED = 0.5  # m/s, the command of segments 1 and 2 unless a kind sets it
SPEED_TOLERANCE = 0.25  # m/s, in x and in y over the last segment
PASSING_LOWER_BOUND = 0.9
MAX_TRIALS = 56  # a level with one failure passes at 55 trials; two failures fail it
BATCH = 7  # trials a level gets per round
KICK_WINDOW = (2.0, 4.0)  # s, when a kick may come


def _kick(axis: int) -> Callable[[np.random.Generator, float], dict]:
    """A kick of the impulse along `axis`; its time in [2, 4] s and its
    direction are drawn by each trial's seed in the Drake context
    (Disturbance.time_window, random_direction), so that the trials of a
    level share one built diagram."""

    def draw(rng: np.random.Generator, impulse: float) -> dict:
        force = [0.0, 0.0, 0.0]
        force[axis] = impulse / 0.1
        return {
            "disturbances.0.force": force,
            "disturbances.0.time_window": list(KICK_WINDOW),
            "disturbances.0.random_direction": True,
        }

    return draw


def _friction(rng: np.random.Generator, friction: float) -> dict:
    vy = round(float(rng.uniform(-0.2, 0.2)), 3)
    return {
        "terrain.friction": friction,
        **{f"commands.{i}.{axis}": value for i in (1, 2) for axis, value in (("vx", 1.0), ("vy", vy))},
    }


def _payload_mass(rng: np.random.Generator, mass: float) -> dict:
    return {"payload.mass": mass}


def _payload_offset(rng: np.random.Generator, offset: float) -> dict:
    angle = rng.uniform(0.0, 2.0 * math.pi)
    position = [round(offset * math.cos(angle), 4), round(offset * math.sin(angle), 4), 0.1]
    return {"payload.mass": 15.0, "payload.position": position}


def _rough(rng: np.random.Generator, amplitude: float) -> dict:
    seed = int(rng.integers(1_000_000))
    return {"terrain.kind": "rough", "terrain.rough.amplitude": amplitude, "terrain.rough.seed": seed}


@dataclasses.dataclass(frozen=True)
class DisturbanceKind:
    """One kind of disturbance: its levels from easy to hard, the level
    index tried first, and the draw of one trial's scenario changes."""

    name: str
    label: str
    levels: tuple[float, ...]
    first: int
    draw: Callable[[np.random.Generator, float], dict]


KINDS = (
    DisturbanceKind("kick_fore_aft", "fore-aft kick impulse (N s)", (40, 60, 80, 100, 120, 150, 180), 2, _kick(0)),
    DisturbanceKind("kick_lateral", "lateral kick impulse (N s)", (40, 60, 80, 100, 120, 150, 180), 2, _kick(1)),
    DisturbanceKind("friction", "friction coefficient", (0.7, 0.5, 0.4, 0.35, 0.3, 0.25, 0.2, 0.15, 0.1), 2, _friction),
    DisturbanceKind("payload_mass", "payload at the centre (kg)", (10, 20, 30, 40, 50, 60, 80, 100), 1, _payload_mass),
    DisturbanceKind(
        "payload_offset", "15 kg payload offset (m)", (0.05, 0.1, 0.15, 0.2, 0.25, 0.3), 1, _payload_offset
    ),
    DisturbanceKind("rough", "rough ground height (m)", (0.02, 0.04, 0.06, 0.08, 0.10, 0.12), 2, _rough),
)
KIND_BY_NAME = {kind.name: kind for kind in KINDS}


def trial_point(kind: DisturbanceKind, level: float, trial: int, seed: int = 7) -> dict:
    """The sweep point of one trial: its own random stream, so that a trial
    is the same whatever else the study runs."""
    index = KINDS.index(kind)
    rng = np.random.default_rng([seed, index, int(round(level * 1000)), trial])
    return {
        "_kind": kind.name,
        "_level": level,
        "_trial": trial,
        "sensors.seed": int(rng.integers(1, 2**31)),
        **kind.draw(rng, level),
    }


def wilson_interval(successes: int, trials: int, z: float = 1.96) -> tuple[float, float]:
    """95 % Wilson score interval of a success rate."""
    if trials == 0:
        return 0.0, 1.0
    p = successes / trials
    center = (p + z * z / (2 * trials)) / (1 + z * z / trials)
    half = z * math.sqrt(p * (1 - p) / trials + z * z / (4 * trials * trials)) / (1 + z * z / trials)
    return max(0.0, center - half), min(1.0, center + half)


def level_verdict(successes: int, trials: int) -> str:
    """ "pass", "fail" or "open" (more trials needed) for one level."""
    if trials and wilson_interval(successes, trials)[0] >= PASSING_LOWER_BOUND:
        return "pass"
    best_case = successes + MAX_TRIALS - trials  # every trial still to run succeeds
    if trials >= MAX_TRIALS or wilson_interval(best_case, MAX_TRIALS)[0] < PASSING_LOWER_BOUND:
        return "fail"
    return "open"


@dataclasses.dataclass
class LevelSearch:
    """Where one kind's search stands, from its trials' outcomes:
    `outcomes[level index] = (successes, trials)`."""

    kind: DisturbanceKind
    outcomes: dict[int, tuple[int, int]]

    def verdict(self, index: int) -> str:
        return level_verdict(*self.outcomes.get(index, (0, 0)))

    def level_to_try(self) -> int | None:
        """The index of the level that needs trials next, None when settled."""
        index = self.kind.first
        while True:
            verdict = self.verdict(index)
            if verdict == "open":
                return index
            step = 1 if verdict == "pass" else -1
            neighbour = index + step
            if not 0 <= neighbour < len(self.kind.levels):
                return None
            if self.verdict(neighbour) != "open" and self.verdict(neighbour) != verdict:
                return None  # a pass next to a fail: the boundary
            index = neighbour

    def largest_passing(self) -> float | None:
        passing = [i for i in self.outcomes if self.verdict(i) == "pass"]
        return self.kind.levels[max(passing)] if passing else None

    def first_failing(self) -> float | None:
        failing = [i for i in self.outcomes if self.verdict(i) == "fail"]
        return self.kind.levels[min(failing)] if failing else None


def trial_succeeded(row: pd.Series) -> bool:
    """Did not fall, and walked on at its command over the last segment."""
    if bool(row["fell"]):
        return False
    vx = row.get("commands.2.vx", BASE_SPEED)
    vy = row.get("commands.2.vy", 0.0)
    vx = BASE_SPEED if pd.isna(vx) else vx
    vy = 0.0 if pd.isna(vy) else vy
    return abs(row["last_segment_vx"] - vx) < SPEED_TOLERANCE and abs(row["last_segment_vy"] - vy) < SPEED_TOLERANCE


def searches(table: pd.DataFrame) -> list[LevelSearch]:
    """Every kind's search, from the trials run so far."""
    result = []
    for kind in KINDS:
        outcomes = {}
        if len(table):
            for level, part in table[table["_kind"] == kind.name].groupby("_level"):
                index = kind.levels.index(next(v for v in kind.levels if math.isclose(v, level)))
                outcomes[index] = (int(part.apply(trial_succeeded, axis=1).sum()), len(part))
        result.append(LevelSearch(kind, outcomes))
    return result


def next_round(table: pd.DataFrame, kinds: tuple[str, ...] | None = None, batch: int = BATCH) -> list[dict]:
    """The trials of the next round: `batch` trials at each unsettled kind's
    level (of `kinds`, by name; None: every kind)."""
    points = []
    for search in searches(table):
        if kinds is not None and search.kind.name not in kinds:
            continue
        index = search.level_to_try()
        if index is not None:
            done = search.outcomes.get(index, (0, 0))[1]
            level = search.kind.levels[index]
            points += [trial_point(search.kind, level, trial) for trial in range(done, done + batch)]
    return points


def summary_rows(table: pd.DataFrame) -> list[dict]:
    """Per kind: the largest passing level, the first failing one, and the
    tried levels' counts and intervals."""
    rows = []
    for search in searches(table):
        tried = []
        for index in sorted(search.outcomes):
            successes, trials = search.outcomes[index]
            tried.append((search.kind.levels[index], successes, trials, *wilson_interval(successes, trials)))
        rows.append(
            {
                "kind": search.kind,
                "largest_passing": search.largest_passing(),
                "first_failing": search.first_failing(),
                "settled": search.level_to_try() is None,
                "tried": tried,
            }
        )
    return rows


def summary_table(rows: list[dict]) -> str:
    """The Markdown table of the study: per kind, the largest level held, its
    trials and 95 % lower bound, the first level that failed, and every
    level tried."""
    lines = [
        "| kind | largest level held | its successes / trials | 95 % lower bound "
        "| first level failed (successes / trials) | levels tried (successes / trials) |",
        "|---|---|---|---|---|---|",
    ]
    for row in rows:
        held = row["largest_passing"]
        tried = {level: (successes, trials, low) for level, successes, trials, low, _ in row["tried"]}
        successes, trials, low = tried.get(held, (0, 0, 0.0))
        failing = row["first_failing"]
        failing_text = "-" if failing is None else f"{failing:g} ({tried[failing][0]}/{tried[failing][1]})"
        held_text = "none" if held is None else f"{held:g}"
        if not row["settled"]:
            held_text += " (search open)"
        lines.append(
            f"| `{row['kind'].name}` ({row['kind'].label}) | {held_text} | {successes}/{trials} | {low:.3f} "
            f"| {failing_text} | {', '.join(f'{level:g}: {s}/{n}' for level, s, n, _, _ in row['tried'])} |"
        )
    return "\n".join(lines) + "\n"


def plot(rows: list[dict], path: Path) -> None:
    figure, axes = plt.subplots(2, 3, figsize=(15, 7.5))
    for axis, row in zip(axes.flat, rows):
        if not row["tried"]:
            continue
        levels, rates, low, high = zip(*[(lv, s / n, lo, hi) for lv, s, n, lo, hi in row["tried"]])
        # the Wilson bounds round to a hair inside a rate of 0 or 1: no negative bar
        errors = [[max(0.0, r - lo_) for r, lo_ in zip(rates, low)], [max(0.0, hi_ - r) for r, hi_ in zip(rates, high)]]
        axis.errorbar(levels, rates, yerr=errors, fmt="o", capsize=4)
        for level, s, n, *_ in row["tried"]:
            axis.annotate(f"{s}/{n}", (level, s / n), textcoords="offset points", xytext=(6, -12), fontsize=8)
        axis.axhline(PASSING_LOWER_BOUND, color="red", linestyle="--", linewidth=1)
        if row["largest_passing"] is not None:
            axis.axvline(row["largest_passing"], color="green", linewidth=1)
        axis.set_xticks(row["kind"].levels)
        if row["kind"].levels[0] > row["kind"].levels[-1]:
            axis.invert_xaxis()  # easy to hard, left to right
        axis.set_xlabel(row["kind"].label)
        axis.set_ylabel("success rate")
        axis.set_ylim(-0.05, 1.05)
        axis.grid(True)
    figure.suptitle(
        "Trot at 0.5 m/s on the estimator: success rate per level (95 % Wilson intervals); "
        "green: largest level whose lower bound reaches 0.9 (red)"
    )
    figure.tight_layout()
    figure.savefig(path, dpi=90)
    plt.close(figure)


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--out", default="out/robustness")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--scheduler")
    parser.add_argument("--kinds", nargs="+", choices=list(KIND_BY_NAME), help="only these kinds (default: all)")
    parser.add_argument("--rounds", type=int, help="at most this many rounds (default: until settled)")
    parser.add_argument("--batch", type=int, default=BATCH, help=f"trials a level gets per round (default {BATCH})")
    args = parser.parse_args(argv)
    kinds = None if args.kinds is None else tuple(args.kinds)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    base = out / "base.yaml"
    base.write_text(BASE)
    results = out / "trials.csv"
    client, cluster = open_client(args.scheduler, args.workers)
    try:
        round_number = 0
        while (args.rounds is None or round_number < args.rounds) and (
            points := next_round(SweepRunner(base, [], results).finished(), kinds, args.batch)
        ):
            round_number += 1
            print(f"round {round_number}: {len(points)} trials")
            table = SweepRunner(base, points, results).run(client=client, by_diagram=True)
            rejected = table["error"].notna() & (table["error"].astype(str) != "") if "error" in table else None
            errors = table.iloc[:0] if rejected is None else table[rejected]
            if len(errors):
                raise SystemExit(f"robustness: a trial's scenario was rejected: {errors['error'].iloc[0]}")
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
    rows = summary_rows(SweepRunner(base, [], results).finished())
    if kinds is not None:
        rows = [row for row in rows if row["kind"].name in kinds]
    table = summary_table(rows)
    print("\n" + table)
    results_file.write_text(out / "robustness.md", table)
    plot(rows, out / "robustness.png")
    print(f"wrote {results}, {out / 'robustness.md'} and {out / 'robustness.png'}")


if __name__ == "__main__":
    main()
