"""Latency study: how late may the MPC's plans reach the leg controller
(controller.mpc.latency: a plan sampled at t is used from t + latency, as on
a robot whose MPC computes beside its 1 kHz loop) before a gait no longer
holds at its shipped speed? For the Cheetah 3's trot (1 m/s), bound
(2.5 m/s) and gallop (3 m/s) and the Mini Cheetah's trot (0.75 m/s), on the
state estimator with 4 sensor seeds: a latency holds when no seed falls and
each one's steady speed (the last command segment's mean, after a second to
settle) is within 10 % of the command. Runs on the sweep runner (Dask, the
seeds of one latency on one built diagram by Drake's RandomSimulation),
keeps each case's table in OUT/latency_<case>.csv (re-running resumes),
and writes the table (OUT/latency.md) and a plot (OUT/latency.png).

  .venv/bin/python analysis/latency_study.py [--out out/latency] [--workers 2] [--scheduler ADDRESS]
      [--cases cheetah3_trot ...] [--latencies 0.0 0.02 ...] [--seeds 1 2 ...] [--seconds S]

`--latencies`, `--seeds` and `--seconds` (each case's scenario cut short
there) make a smaller study: a smoke run.
"""

import argparse
import dataclasses
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from analysis import results_file  # noqa: E402
from analysis.sweep import SweepRunner, grid, open_client, point_key  # noqa: E402

LATENCIES = [0.0, 0.01, 0.02, 0.025, 0.03, 0.035, 0.04, 0.06, 0.08, 0.1, 0.13, 0.16]  # s
SEEDS = [1, 2, 3, 4]
SPEED_TOLERANCE = 0.1  # of the command


@dataclasses.dataclass(frozen=True)
class LatencyCase:
    """A gait at its shipped speed: the scenario (its last segment the
    steady one measured) and that speed (m/s)."""

    name: str
    label: str
    speed: float
    scenario: str


CASES = (
    LatencyCase(
        "cheetah3_trot",
        "Cheetah 3 trot, 1 m/s",
        1.0,
        """
duration: 6.0
commands:
  - {time: 0.0, gait: trot}
  - {time: 1.0, gait: trot, vx: 1.0}
  - {time: 3.0, gait: trot, vx: 1.0}
""",
    ),
    LatencyCase(
        "cheetah3_bound",
        "Cheetah 3 bound, 2.5 m/s",
        2.5,
        """
duration: 7.0
commands:
  - {time: 0.0, gait: stand}
  - {time: 0.5, gait: bound}
  - {time: 1.5, gait: bound, vx: 2.5}
  - {time: 4.5, gait: bound, vx: 2.5}
""",
    ),
    LatencyCase(
        "cheetah3_gallop",
        "Cheetah 3 gallop, 3 m/s",
        3.0,
        """
duration: 9.0
command_limits: {acceleration: 1.0}
commands:
  - {time: 0.0, gait: stand}
  - {time: 0.5, gait: trot}
  - {time: 1.0, gait: trot, vx: 1.0}
  - {time: 2.5, gait: gallop, vx: 1.0}
  - {time: 3.5, gait: gallop, vx: 3.0}
  - {time: 6.5, gait: gallop, vx: 3.0}
""",
    ),
    LatencyCase(
        "mini_cheetah_trot",
        "Mini Cheetah trot, 0.75 m/s",
        0.75,
        """
robot: mini_cheetah
duration: 6.0
commands:
  - {time: 0.0, gait: stand}
  - {time: 0.5, gait: trot}
  - {time: 1.0, gait: trot, vx: 0.75}
  - {time: 3.5, gait: trot, vx: 0.75}
""",
    ),
)


def holds(part: pd.DataFrame, speed: float, seeds: int = len(SEEDS)) -> bool:
    """Every one of the `seeds` seeds up and within SPEED_TOLERANCE of the speed."""
    fell = part["fell"].astype(bool)
    close = (part["last_segment_vx"] - speed).abs() <= SPEED_TOLERANCE * speed
    return bool(len(part) == seeds and not fell.any() and close.all())


def largest_holding(table: pd.DataFrame, speed: float, seeds: int = len(SEEDS)) -> float | None:
    """The largest latency up to which every latency holds (None: not even 0)."""
    held = None
    for latency in sorted(table["controller.mpc.latency"].unique()):
        if not holds(table[table["controller.mpc.latency"] == latency], speed, seeds):
            break
        held = float(latency)
    return held


def summary(case: LatencyCase, table: pd.DataFrame, seeds: int = len(SEEDS)) -> dict:
    """The case's rows per latency (falls, speed ratios, whether it holds
    over `seeds` seeds) and the largest latency held."""
    rows = []
    for latency, part in table.groupby("controller.mpc.latency"):
        rows.append(
            {
                "latency": float(latency),
                "falls": int(part["fell"].astype(bool).sum()),
                "speed_ratio": part["last_segment_vx"].to_numpy() / case.speed,
                "holds": holds(part, case.speed, seeds),
            }
        )
    return {"case": case, "largest": largest_holding(table, case.speed, seeds), "rows": rows, "seeds": seeds}


def write_table(summaries: list[dict], path: Path) -> str:
    lines = [
        "| gait | largest latency held | first that fails | there |",
        "|---|---|---|---|",
    ]
    for entry in summaries:
        largest = entry["largest"]
        failing = [row for row in entry["rows"] if not row["holds"] and (largest is None or row["latency"] > largest)]
        first = failing[0] if failing else None
        there = (
            "-"
            if first is None
            else f"{first['falls']} of {entry['seeds']} fell; speed {np.min(first['speed_ratio']):.0%} to "
            f"{np.max(first['speed_ratio']):.0%} of the command"
        )
        held = "none" if largest is None else f"{1000 * largest:.0f} ms"
        fails = "-" if first is None else f"{1000 * first['latency']:.0f} ms"
        lines.append(f"| {entry['case'].label} | {held} | {fails} | {there} |")
    text = "\n".join(lines) + "\n"
    results_file.write_text(path, text)
    return text


def plot(summaries: list[dict], path: Path) -> None:
    figure, axis = plt.subplots(figsize=(8, 4.5))
    for entry in summaries:
        latencies = [1000 * row["latency"] for row in entry["rows"]]
        lows = [np.min(row["speed_ratio"]) for row in entry["rows"]]
        (line,) = axis.plot(latencies, [np.median(row["speed_ratio"]) for row in entry["rows"]], "o-")
        axis.fill_between(latencies, lows, [np.max(row["speed_ratio"]) for row in entry["rows"]], alpha=0.2)
        fell = [(x, y) for x, y, row in zip(latencies, lows, entry["rows"]) if row["falls"]]
        if fell:
            axis.plot(*zip(*fell), "x", color=line.get_color(), markersize=9)
        line.set_label(entry["case"].label)
    axis.axhspan(1 - SPEED_TOLERANCE, 1 + SPEED_TOLERANCE, color="green", alpha=0.08)
    axis.set_xlabel("MPC plan latency (ms)")
    axis.set_ylabel(f"steady speed / command ({summaries[0]['seeds'] if summaries else len(SEEDS)} seeds)")
    axis.set_ylim(0.0, 1.3)
    axis.grid(True)
    axis.legend(fontsize=8)
    axis.set_title("Plans used late: speed held (band: within 10 %), x: a seed fell")
    figure.tight_layout()
    figure.savefig(path, dpi=90)
    plt.close(figure)


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--out", default="out/latency")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--scheduler", help="address of a running Dask scheduler (default: a local cluster)")
    parser.add_argument("--cases", nargs="*", default=[case.name for case in CASES], choices=[c.name for c in CASES])
    parser.add_argument("--latencies", type=float, nargs="+", default=LATENCIES, help="plan latencies (s)")
    parser.add_argument("--seeds", type=int, nargs="+", default=SEEDS, help="sensor seeds of each latency")
    parser.add_argument("--seconds", type=float, help="end each case's scenario here (default: its own duration)")
    args = parser.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    client, cluster = open_client(args.scheduler, args.workers)
    summaries = []
    try:
        for case in (case for case in CASES if case.name in args.cases):
            base = out / f"{case.name}.yaml"
            base.write_text(case.scenario)
            # a shortened run is a point of its own (its duration in its key and its row)
            shortened = {} if args.seconds is None else {"duration": [args.seconds]}
            points = grid(controller__mpc__latency=args.latencies, sensors__seed=args.seeds, **shortened)
            print(f"{case.label}: {len(points)} runs")
            table = SweepRunner(base, points, out / f"latency_{case.name}.csv").run(client=client, by_diagram=True)
            table = table[table["key"].astype(str).isin({point_key(point) for point in points})]
            summaries.append(summary(case, table, len(args.seeds)))
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
    print()
    print(write_table(summaries, out / "latency.md"))
    plot(summaries, out / "latency.png")
    print(f"wrote {out / 'latency.md'} and {out / 'latency.png'}")


if __name__ == "__main__":
    main()
