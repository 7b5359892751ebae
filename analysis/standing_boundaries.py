"""Standing, every robot: the MPC step at which standing on ground truth
loses stability, predicted by the analysis and found in simulation.

Prediction (analysis.stability.StandingModel): the full MultibodyPlant
standing under the stance controller, linearised with the foot forces as
input, closed by the MPC's unconstrained law at each MPC step as the
simulation diagram hands the plans on (diagrams.linearization.
handed_over_closed_loop); the boundary is the shortest whole-ms step at
which its deciding mode leaves the unit circle (analysis.stability.
standing_mode: the largest but those that only move where the robot
stands), with the MPC's law as the simulation evaluates it (MpcLaw: the
feet from the CoM and the reference move with the state); the mode is
named by the body coordinate that moves most in it, and its kind: a flip
(a sway that changes sign every MPC step) or slow.

Simulation (analysis.stability.simulated_mode_growth): the robot standing on
ground truth, pushed by 0.05 m/s in x and y over 20 ms at 0.2 s; for a flip,
the named coordinate's alternating amplitude at the MPC's sample instants,
its growth a step fitted over the later half of 60 steps (within the linear
range); for a slow mode, a hundredth of that push and the root of the
coordinate's later 60 of 120 samples (slow_mode_root). On a
grid of GRID_MS, the simulated boundary is the first step whose growth
exceeds 1 above one whose growth does not. The two agree when they differ
by at most one grid step.

Each robot runs with its own MPC configuration (the Cheetah 3's scaled to it,
with its robot file's fields) and with both lumped inertias (MpcConfig.
lumped_inertia): "composite" finds the boundary the analysis has to predict
on every robot; "planted" is what the robots whose standing lost stability
below their own MPC step now run.

Predictions and simulations run on Dask (analysis.sweep.SweepRunner; local
by default, --scheduler ADDRESS for a cluster), resume from their tables
(OUT/standing_predictions.csv, OUT/standing_simulations.csv), and the
table is OUT/standing_boundaries.md.

  .venv/bin/python analysis/standing_boundaries.py [--out analysis/results] [--workers 1] [--robots go1 ...]
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

import pandas as pd

from analysis import results_file
from analysis.sweep import SweepRunner, open_client, point_key

ROBOTS = ("cheetah3", "mini_cheetah", "go1", "a1", "go2", "solo12", "anymal_c")
LUMPED_INERTIAS = ("composite", "planted")
GRID_MS = 2  # ms between the simulated MPC steps
SEARCH_LIMIT_MS = 400  # the longest MPC step the analysis searches


def predict(base: dict, point: dict) -> dict:
    """A worker's prediction for one (robot, lumped inertia): the boundary
    (ms; empty when none up to SEARCH_LIMIT_MS), the mode's eigenvalue there
    and its coordinate, and the ideal zero-order hold's boundary."""
    from analysis.stability import standing_model

    model = standing_model(point["robot"], point["lumped_inertia"])
    boundary = model.boundary(high=SEARCH_LIMIT_MS)
    ideal = model.boundary(high=SEARCH_LIMIT_MS, handover=False)
    mode = model.mode(boundary if boundary is not None else SEARCH_LIMIT_MS)
    return {
        **point,
        "key": point_key(point),
        "predicted_ms": boundary,
        "eigenvalue": abs(mode.eigenvalue),
        "angle_deg": mode.angle,
        "kind": mode.kind,
        "coordinate": mode.coordinate,
        "ideal_hold_ms": ideal,
    }


def simulate(base: dict, point: dict) -> dict:
    """A worker's simulation of one (robot, lumped inertia, step): the
    named coordinate's growth a step after a push."""
    from analysis.stability import simulated_mode_growth

    row = simulated_mode_growth(
        point["robot"], int(point["step_ms"]), point["coordinate"], point["lumped_inertia"], kind=point["kind"]
    )
    return {**point, "key": point_key(point), **row}


def grid_around(boundary: int | None) -> list[int]:
    """The grid steps that bracket a predicted boundary: two below it, two
    from it on (at SEARCH_LIMIT_MS only the last, for no boundary)."""
    if boundary is None:
        return [SEARCH_LIMIT_MS]
    below = GRID_MS * ((boundary - 1) // GRID_MS)
    return [step for step in (below - GRID_MS, below, below + GRID_MS, below + 2 * GRID_MS) if step >= 2]


def simulated_boundary(rows: pd.DataFrame) -> int | None:
    """The first simulated grid step whose growth exceeds 1 above one whose
    growth does not (None when the rows do not bracket one)."""
    rows = rows.sort_values("step_ms")
    steps, growth = list(rows["step_ms"]), list(rows["growth_per_step"])
    for (low, low_growth), (high, high_growth) in zip(zip(steps, growth), zip(steps[1:], growth[1:])):
        if low_growth <= 1.0 < high_growth and high - low == GRID_MS:
            return int(high)
    return None


EXPANSIONS = 8  # rounds of grid steps added where the simulations do not bracket a boundary yet


def _next_step(rows: pd.DataFrame) -> int | None:
    """The grid step to simulate next where `rows` do not bracket a
    boundary: between the longest stable step below the shortest unstable
    one (bisection), beyond the longest when all are stable, well below the
    shortest when all are unstable; None when bracketed or out of range."""
    if simulated_boundary(rows) is not None:
        return None
    growth = dict(zip(rows["step_ms"].astype(int), rows["growth_per_step"]))
    stable = [step for step, value in growth.items() if value <= 1.0]
    unstable = [step for step, value in growth.items() if value > 1.0]
    if not unstable:
        step = max(stable) + 4 * GRID_MS
        return step if step <= SEARCH_LIMIT_MS else None
    if not stable or min(unstable) < min(stable):
        step = min(unstable) // 2 // GRID_MS * GRID_MS
        return step if step >= GRID_MS and step not in growth else None
    low = max(step for step in stable if step < min(unstable))
    high = min(unstable)
    return GRID_MS * ((low + high) // (2 * GRID_MS)) if high - low > GRID_MS else None


def _bracket(predictions: pd.DataFrame, results: Path, client) -> tuple[pd.DataFrame, list[dict]]:
    """Simulates the grid around each predicted boundary, then, where the
    simulations do not bracket one, further grid steps beyond the last
    (above when all grew less than 1, below when all grew more), up to
    EXPANSIONS rounds; returns the simulations and their points."""
    steps = {
        (row["robot"], row["lumped_inertia"], row["coordinate"], row["kind"]): grid_around(
            None if row["predicted_ms"] is None else int(row["predicted_ms"])
        )
        for _, row in predictions.iterrows()
    }
    for _ in range(EXPANSIONS + 1):
        points = [
            {"robot": robot, "lumped_inertia": inertia, "coordinate": coordinate, "kind": kind, "step_ms": step}
            for (robot, inertia, coordinate, kind), grid in steps.items()
            for step in grid
        ]
        print("simulation: the named mode's growth a step after a push")
        simulations = SweepRunner({}, points, results, task=simulate).run(client=client)
        simulations = simulations[simulations["key"].astype(str).isin({point_key(point) for point in points})]
        grown = False
        for key, grid in steps.items():
            rows = simulations[
                (simulations["robot"] == key[0])
                & (simulations["lumped_inertia"] == key[1])
                & (simulations["kind"] == key[3])
            ]
            step = _next_step(rows) if len(rows) else None
            if step is not None and step not in grid:
                grid.append(step)
                grown = True
        if not grown:
            break
    return simulations, points


def _inertia_words(robot: str, inertia: str) -> str:
    """The lumped inertia, starred where it is the robot's own (its robot file's)."""
    from cheetah3.diagrams.scenario import Scenario

    return f"{inertia} *" if Scenario.for_robot(robot).controller.mpc.lumped_inertia == inertia else inertia


def _mode_words(prediction) -> str:
    """The named mode: "roll flip", or "roll, slow (4 deg a step)"."""
    if prediction["kind"] == "flip":
        return f"{prediction['coordinate']} flip"
    return f"{prediction['coordinate']}, slow ({prediction['angle_deg']:.0f} deg a step)"


def boundary_table(predictions: pd.DataFrame, simulations: pd.DataFrame) -> str:
    """The markdown table: per robot and lumped inertia, predicted and
    simulated boundary, the mode, and the simulated growth either side."""
    lines = [
        "| robot | lumped inertia (the robot's own: *) | predicted (ms) | simulated (ms) "
        "| mode there: analysis, simulation | agree |",
        "|---|---|---|---|---|---|",
    ]
    for _, prediction in predictions.iterrows():
        robot, inertia = prediction["robot"], prediction["lumped_inertia"]
        rows = simulations[
            (simulations["robot"] == robot)
            & (simulations["lumped_inertia"] == inertia)
            & (simulations["kind"] == prediction["kind"])
        ]
        rows = rows.sort_values("step_ms")
        predicted = prediction["predicted_ms"]
        if predicted is None or (isinstance(predicted, float) and math.isnan(predicted)):
            growth = ", ".join(f"{g:.3f} at {int(s)} ms" for s, g in zip(rows["step_ms"], rows["growth_per_step"]))
            lines.append(
                f"| {robot} | {_inertia_words(robot, inertia)} | none up to {SEARCH_LIMIT_MS} | "
                f"{'none' if (rows['growth_per_step'] <= 1.0).all() else 'lost'} | "
                f"{_mode_words(prediction)} {prediction['eigenvalue']:.3f}; simulated {growth} | "
                f"{'yes' if len(rows) and (rows['growth_per_step'] <= 1.0).all() else 'no'} |"
            )
            continue
        simulated = simulated_boundary(rows)
        there = rows.set_index("step_ms")["growth_per_step"]
        sides = ", ".join(f"{g:.3f} at {int(s)} ms" for s, g in there.items())
        agree = simulated is not None and abs(simulated - predicted) <= GRID_MS
        lines.append(
            f"| {robot} | {_inertia_words(robot, inertia)} | {int(predicted)} | "
            f"{simulated if simulated is not None else 'not bracketed'} | "
            f"{_mode_words(prediction)} {prediction['eigenvalue']:.3f} at {int(predicted)} ms; simulated {sides} | "
            f"{'yes' if agree else 'no'} |"
        )
    return "\n".join(lines) + "\n"


def write_table(out: Path) -> str:
    """The table of every robot and lumped inertia in the results files
    under `out` (this run's and earlier ones'), written beside them."""
    predictions = pd.read_csv(out / "standing_predictions.csv")
    predictions = predictions.astype(object).where(predictions.notna(), None)
    table = boundary_table(predictions, pd.read_csv(out / "standing_simulations.csv"))
    results_file.write_text(out / "standing_boundaries.md", table)
    return table


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--out", default="analysis/results")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--scheduler", default=None, help="a Dask scheduler's address (default: a local cluster)")
    parser.add_argument("--robots", nargs="+", default=list(ROBOTS), choices=ROBOTS)
    parser.add_argument("--inertias", nargs="+", default=list(LUMPED_INERTIAS), choices=LUMPED_INERTIAS)
    args = parser.parse_args(argv)
    out = Path(args.out)
    cases = [{"robot": robot, "lumped_inertia": inertia} for robot in args.robots for inertia in args.inertias]
    client, cluster = open_client(args.scheduler, args.workers)
    try:
        print("analysis: the boundary of each robot's standing")
        predictions = SweepRunner({}, cases, out / "standing_predictions.csv", task=predict).run(client=client)
        predictions = predictions.astype(object).where(predictions.notna(), None)
        wanted = [(row["robot"], row["lumped_inertia"]) for row in cases]
        predictions = predictions[
            [(r, i) in wanted for r, i in zip(predictions["robot"], predictions["lumped_inertia"])]
        ]
        simulations, points = _bracket(predictions, out / "standing_simulations.csv", client)
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
    table = write_table(out)
    print(table)
    print(
        "A mode outside the unit circle grows by |eigenvalue| every MPC step: the robot sways in that coordinate\n"
        "at half the MPC's rate (a flip) until the feet slip or it falls; inside, a push dies out."
    )
    print(f"wrote {out}/standing_boundaries.md")


if __name__ == "__main__":
    main()
