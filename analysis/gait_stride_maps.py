"""The gaits' stride maps and Floquet multipliers, on the full closed loop.

For each gait case (analysis.gait_orbit.GaitCase: robot, gait, speed, MPC
step and horizon, ground truth or estimator, physics engine), on its plant
with the whole controller: the return map from one cycle to the next at a fixed
phase (analysis.gait_orbit.GaitReturnMap), its fixed point (the chord
method from the settled orbit), its Jacobian by central differences
(analysis.stride_map; x, y and yaw, which the robot's motion on flat ground
does not depend on, taken out) and its eigenvalues, the Floquet
multipliers. Each is validated: a perturbation along the dominant mode,
left to run for VALIDATION_CYCLES cycles in one simulation, grows or decays
a cycle by the measured factor, to hold against the dominant multiplier
(agreement within 20 %).

A multiplier is what a small perturbation along its mode is multiplied by
each gait cycle: inside the unit circle (|lambda| < 1) it dies out, the
smaller the faster (0.1: a tenth is left after a cycle); outside, it grows
until the robot falls or settles into another motion; a negative or
complex multiplier alternates or rotates from cycle to cycle. The mode is
named by the body coordinate that moves most in it.

The cases run in parallel on Dask (analysis.sweep.SweepRunner; local by
default, --scheduler ADDRESS for a cluster), resume from their results file
(OUT/stride_maps.csv; each case's Jacobian and modes in OUT/stride_maps/),
and the table is OUT/stride_maps.md.

  .venv/bin/python analysis/gait_stride_maps.py [--out analysis/results] [--workers 2] [--cases trot_0.5 ...]
      [--physics mujoco]  (tables OUT/stride_maps_mujoco.*)
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import time
from pathlib import Path

import numpy as np
import pandas as pd

from analysis import results_file
from analysis.gait_orbit import (
    GaitCase,
    GaitReturnMap,
    finite_difference_steps,
    mode_decay,
    mode_name,
    robot_state_from_coordinates,
)
from analysis.stride_map import stride_map
from analysis.sweep import SweepRunner, heat_map, open_client, point_key
from cheetah3.diagrams.scenario import PHYSICS_ENGINES
from cheetah3.diagrams.simulated_robot import has_fallen

# the paper's speed of each gait (the pronk's in place, the pace's the
# scenario's) and another within its envelope
GAIT_CASES: dict[str, GaitCase] = {
    f"{robot}_{gait}_{speed:g}": GaitCase(robot, gait, speed)
    for robot, gait, speed in (
        ("cheetah3", "trot", 0.5),
        ("cheetah3", "trot", 1.0),
        ("cheetah3", "bound", 1.0),
        ("cheetah3", "bound", 2.5),
        ("cheetah3", "pace", 0.5),
        ("cheetah3", "pace", 1.0),
        ("cheetah3", "pronk", 0.0),
        ("cheetah3", "pronk", 0.5),
        ("cheetah3", "gallop", 2.0),
        ("cheetah3", "gallop", 3.0),
        ("mini_cheetah", "trot", 0.5),
        ("go1", "trot", 0.5),
    )
} | {
    # the trot with the state estimator in the loop (its sensors' noise off)
    f"cheetah3_trot_{speed:g}_estimator": GaitCase("cheetah3", "trot", speed, state_source="estimator")
    for speed in (0.5, 1.0)
}
# of each coordinate's scale: 5 um, 10 urad, 0.05 mm/s ... (0.01 was past
# the linear range of the Mini Cheetah's map, 0.146 for the simulation's
# 0.091; 0.002 past the bound's at 1 m/s, 0.19 for 0.30)
DIFFERENCE_FRACTION = 0.0005
FIXED_POINT_TOLERANCE = 1e-4  # of each coordinate's scale
FIXED_POINT_ITERATIONS = 8
# the chord method's largest step, of each coordinate's scale: an orbit
# further from the settled motion is not near it (the trot's at a 55 ms MPC
# step, without one, proposed 2e4 and the plant's contact solver failed)
MAX_CHORD_STEP = 10.0
# a Jacobian column that moves a coordinate by more than this many of its
# scales a cycle for one scale of another is a jump, not a derivative (the
# bound's at 1 m/s: the contact detector's decision on a front foot's last
# height, 2e5): taken again at other steps (stride_map.return_map_jacobian)
JUMP = 1e3
# an orbit that repeats every cycle, else every second cycle (a period-one
# orbit that has lost its stability to a flip, a multiplier below -1, leaves
# a period-two orbit beside it: the gallop's)
RETURN_CYCLES = (1, 2)
VALIDATION_CYCLES = 4
VALIDATION_SIZE = 0.1  # the perturbation's largest coordinate, of its scale
AGREEMENT = 0.2  # the validation's factor within 20 % of the dominant multiplier's modulus


def analyse(case: GaitCase, results: Path | None = None) -> dict:
    """One case's stride map and its validation, as a row of the table;
    the Jacobian, fixed point and modes saved as results/stride_maps/KEY.npz
    when `results` (a folder) is given."""
    started = time.perf_counter()
    settled = GaitReturnMap(case)
    coordinates = settled.coordinates
    neutral, scales = coordinates.neutral, coordinates.scales
    kept = np.array([i for i in range(len(settled.settled)) if i not in neutral])

    def without_orbit(error: str) -> dict:
        """The row of a case without an orbit to analyse, saying why."""
        return {
            **dataclasses.asdict(case),
            "phase": settled.phase,
            "period": settled.period,
            "error": error,
            "agrees": False,
            "seconds": time.perf_counter() - started,
        }

    if has_fallen(robot_state_from_coordinates(settled.settled), settled.standing_height):
        return without_orbit("fell before the section: no orbit")
    errors = []
    for cycles in RETURN_CYCLES:
        return_map = settled.returning_after(cycles)
        try:
            result = stride_map(
                return_map,
                return_map.settled,
                neutral=neutral,
                step=finite_difference_steps(kept, DIFFERENCE_FRACTION, coordinates),
                tolerance=FIXED_POINT_TOLERANCE * scales[kept],
                iterations=FIXED_POINT_ITERATIONS,
                max_step=MAX_CHORD_STEP * scales[kept],
                plausible=lambda column, j: bool(np.max(np.abs(column) / scales[kept]) * scales[kept][j] < JUMP),
            )
            break
        except ValueError:  # no orbit of this period near the settled motion
            returned = return_map(return_map.settled) - return_map.settled
            errors.append(f"{cycles}: {float(np.max(np.abs(returned[kept]) / scales[kept])):.2g}")
    else:
        periods = " or ".join(str(c) for c in RETURN_CYCLES)
        return without_orbit(
            f"no orbit of period {periods} near the settled motion (it returns after cycles: within "
            + ", ".join(errors)
            + " of the coordinates' scales)"
        )
    residual = (return_map(result.fixed_point) - result.fixed_point)[kept] / scales[kept]
    decay = mode_decay(
        return_map, result.fixed_point, kept, result.modes, cycles=VALIDATION_CYCLES, size=VALIDATION_SIZE
    )
    dominant = result.dominant
    row = {
        **dataclasses.asdict(case),
        "phase": settled.phase,
        "period": settled.period,
        "cycles_per_return": cycles,
        "dominant": abs(dominant),
        "dominant_angle_deg": float(np.degrees(np.angle(dominant))),
        "mode": mode_name(result.modes[:, 0], kept, coordinates),
        "second": abs(result.multipliers[result.second_index]),
        "second_mode": mode_name(result.modes[:, result.second_index], kept, coordinates),
        "multipliers": json.dumps([[round(m.real, 5), round(m.imag, 5)] for m in result.multipliers[:8]]),
        "residual": float(np.max(np.abs(residual))),
        "validation_factor": decay.factor,
        "validation_amplitudes": json.dumps([float(a) for a in decay.amplitudes]),
        "agrees": bool(abs(decay.factor - abs(dominant)) <= AGREEMENT * abs(dominant)),
        "seconds": time.perf_counter() - started,
    }
    if results is not None:
        folder = Path(results) / "stride_maps"
        folder.mkdir(parents=True, exist_ok=True)
        np.savez(
            folder / f"{case_name(case)}.npz",
            jacobian=result.jacobian,
            fixed_point=result.fixed_point,
            kept=result.kept,
            multipliers=result.multipliers,
            modes=result.modes,
        )
    return row


def case_name(case: GaitCase) -> str:
    """A file name for the case: robot, gait and speed, and any MPC step,
    horizon, estimator or physics engine other than Drake's it names."""
    parts = [case.robot, case.gait, f"{case.speed:g}"]
    if case.mpc_step_ms is not None:
        parts.append(f"step{case.mpc_step_ms}ms")
    if case.horizon is not None:
        parts.append(f"k{case.horizon}")
    if case.state_source != "ground_truth":
        parts.append(case.state_source)
    if case.physics != "drake":
        parts.append(case.physics)
    return "_".join(parts)


def analyse_point(base: dict, point: dict) -> dict:
    """A worker's task (analysis.sweep.SweepRunner): the case of `point`."""
    fields = {field.name for field in dataclasses.fields(GaitCase)}
    case = GaitCase(**{name: value for name, value in point.items() if name in fields})
    try:
        row = analyse(case, base.get("results"))
    except RuntimeError as error:  # the simulation itself failed: a row that says how
        row = {**dataclasses.asdict(case), "error": f"the simulation failed: {error}", "agrees": False}
    return {**point, "key": point_key(point), **row}


def case_point(case: GaitCase) -> dict:
    """The sweep point of a case: its fields that differ from the defaults."""
    default = GaitCase()
    return {name: value for name, value in dataclasses.asdict(case).items() if value != getattr(default, name)} | {
        "robot": case.robot,
        "gait": case.gait,
        "speed": case.speed,
    }


def run_cases(cases: list[GaitCase], table: Path, client) -> pd.DataFrame:
    """The rows of `cases` (computed where not yet in `table`)."""
    points = [case_point(case) for case in cases]
    base = {"results": str(table.parent)}
    rows = SweepRunner(base, points, table, task=analyse_point).run(client=client)
    return rows[rows["key"].astype(str).isin({point_key(point) for point in points})]


MAP_SPEED = 0.5  # m/s
MAP_STEPS_MS = (22, 33, 55, 66)  # divisors of the trot's 330 ms cycle, so that its orbit repeats
MAP_HORIZONS = (5, 10, 15)


def map_png(rows: pd.DataFrame, path: Path) -> Path:
    """The dominant multiplier's modulus over MPC step x horizon (a case
    without an orbit, fallen or not repeating, drawn as 2: beyond the
    boundary)."""
    table = rows.copy()
    table["MPC step (ms)"] = table["mpc_step_ms"].astype(int)
    table["horizon (steps)"] = table["horizon"].astype(int)
    table["|dominant multiplier|"] = table["dominant"].where(table["dominant"].notna(), 2.0)
    return heat_map(
        table,
        "MPC step (ms)",
        "horizon (steps)",
        "|dominant multiplier|",
        path,
        "trot 0.5 m/s, ground truth: |dominant multiplier| (2: no orbit)",
    )


def multiplier_table(rows: pd.DataFrame) -> str:
    """The markdown table of the cases' dominant multipliers and their
    validation."""
    lines = [
        "| robot | gait | speed (m/s) | MPC step (ms), horizon | feedback | section phase | dominant multiplier | "
        "its mode | second | simulated factor a cycle | agree (20 %) |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    order = [name for name in ("robot", "gait", "speed", "state_source", "mpc_step_ms", "horizon") if name in rows]
    for _, row in rows.sort_values(order, kind="stable").iterrows():
        step = "the gait's" if pd.isna(row.get("mpc_step_ms")) else f"{int(row['mpc_step_ms'])}"
        horizon = "the gait's" if pd.isna(row.get("horizon")) else f"{int(row['horizon'])}"
        case = f"| {row['robot']} | {row['gait']} | {row['speed']:g} | {step}, {horizon} | {row['state_source']} | "
        if isinstance(row.get("error"), str):
            phase = "" if pd.isna(row.get("phase")) else f"{row['phase']:.2f}"
            lines.append(f"{case}{phase} | {row['error']} | | | | no |")
            continue
        angle = row["dominant_angle_deg"]
        turn = "" if abs(angle) < 0.5 else f" at {angle:+.0f} deg"
        if row["cycles_per_return"] != 1:
            turn += f" (a period-{row['cycles_per_return']} orbit: over {row['cycles_per_return']} cycles)"
        lines.append(
            f"{case}{row['phase']:.2f} | "
            f"{row['dominant']:.3f}{turn} | {row['mode']} | {row['second']:.3f} ({row['second_mode']}) | "
            f"{row['validation_factor']:.3f} | {'yes' if row['agrees'] else 'no'} |"
        )
    return "\n".join(lines) + "\n"


EXPLANATION = (
    "A multiplier is what a small perturbation along its mode is multiplied by each gait cycle: inside the\n"
    "unit circle it dies out (0.1: a tenth of it is left a cycle later), outside it grows until the robot\n"
    "falls or settles into another motion; an angle means it turns from cycle to cycle (180 deg: it changes\n"
    "sign). The mode is the body coordinate that moves most in it."
)


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--out", default="analysis/results")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--scheduler", default=None, help="a Dask scheduler's address (default: a local cluster)")
    parser.add_argument("--cases", nargs="+", default=list(GAIT_CASES), choices=list(GAIT_CASES))
    parser.add_argument(
        "--map", action="store_true", help="the trot's dominant multiplier over MPC step x horizon instead"
    )
    parser.add_argument("--physics", default="drake", choices=PHYSICS_ENGINES, help="the plant's engine")
    args = parser.parse_args(argv)
    out = Path(args.out)
    client, cluster = open_client(args.scheduler, args.workers)
    name = ("stride_map_grid" if args.map else "stride_maps") + ("" if args.physics == "drake" else f"_{args.physics}")
    try:
        if args.map:
            print("stride maps: the trot's dominant multiplier over MPC step and horizon")
            cases = [
                GaitCase("cheetah3", "trot", MAP_SPEED, mpc_step_ms=step, horizon=horizon, physics=args.physics)
                for step in MAP_STEPS_MS
                for horizon in MAP_HORIZONS
            ]
        else:
            print("stride maps: each gait's fixed point, multipliers and a perturbation along its dominant mode")
            cases = [dataclasses.replace(GAIT_CASES[name], physics=args.physics) for name in args.cases]
        rows = run_cases(cases, out / f"{name}.csv", client)
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
    table = multiplier_table(rows)
    if args.map:
        map_png(rows, out / f"{name}.png")
        print(f"wrote {out}/{name}.png")
    results_file.write_text(out / f"{name}.md", table + "\n" + EXPLANATION + "\n")
    print(table)
    print(EXPLANATION)
    print(f"wrote {out}/{name}.md")


if __name__ == "__main__":
    main()
