"""Sim-to-sim: the shipped scenarios on Drake's MultibodyPlant and on MuJoCo,
side by side: each command segment's mean speed against its command, the
largest roll and pitch, falls, and whether the run holds the bounds the
Drake tests hold (each commanded speed or yaw rate within 10 % of its
command, no fall, roll and pitch under 10 deg for the gaits that Drake
keeps so; the kick: its peak sideways speed and back to a standstill).
Besides the shipped scenarios, VARIANTS: the trot up a slope, on slippery
ground and with an unmodelled payload.

One run at a time, in this process; writes analysis/results/sim_to_sim.md
(the table of docs/engines.md, "Sim-to-sim", which
analysis/docs_tables.py renders from it) and sim_to_sim.json.

  .venv/bin/python analysis/sim_to_sim.py [--scenarios trot bound ...] [--robots] [--engines drake mujoco]
      [--seconds S]
"""

from __future__ import annotations

import argparse
import math
import time
from pathlib import Path

import numpy as np

from analysis import results_file
from cheetah3.diagrams import SCENARIOS_DIR
from cheetah3.diagrams.metrics import body_motion, compute_metrics
from cheetah3.diagrams.runner import build_diagram, run_diagram
from cheetah3.diagrams.scenario import PHYSICS_ENGINES, Payload, load_scenario
from cheetah3.diagrams.terrain import Slope, Terrain

RESULTS = Path(__file__).parent / "results"
# scenario -> simulated seconds (None: the file's duration)
SCENARIOS = {
    "trot": None,
    "bound": None,
    "pace": None,
    "pronk": 10.0,
    "gallop": None,
    "kick": None,
    "stairs": None,
    "step_down": None,
}
# runs made of a shipped scenario: name -> (scenario, seconds, what is changed)
VARIANTS = {
    # the trot at 1 m/s up a 10 deg ramp from x = 2 m, 2 m long, then on its top
    "slope": ("trot", 8.0, lambda s: setattr(s, "terrain", Terrain(kind="slope", slope=Slope(2.0, 10.0, 2.0)))),
    # the trot at 1 m/s on ground of friction 0.25 (the robustness study holds 0.2 at 1 m/s on Drake)
    "low_friction": ("trot", 8.0, lambda s: setattr(s.terrain, "friction", 0.25)),
    # the trot at 1 m/s with 15 kg the controller is not told of, 10 cm ahead of the body origin
    "payload": ("trot", 8.0, lambda s: setattr(s, "payload", Payload(15.0, [0.1, 0.0, 0.1]))),
}
ROBOTS = ("cheetah3", "mini_cheetah", "go1", "a1", "go2", "solo12", "anymal_c")
TRACKING = 0.1  # a commanded speed held within this part of it
TILT_BOUND = 10.0  # deg
# the gaits whose Drake tests bound roll and pitch at 10 deg
TILT_BOUNDED = {"trot", "kick", "slope", "payload", "low_friction"} | {f"robots/{robot}" for robot in ROBOTS}


def _segment_results(metrics: dict) -> list[dict]:
    """Each segment with a nonzero command: what was asked and what it did."""
    rows = []
    for segment in metrics["segments"]:
        for name in ("vx", "vy", "yaw_rate"):
            command, mean = segment["command"][name], segment[f"mean_{name}"]
            if abs(command) > 1e-9 and mean is not None:
                held = abs(mean - command) <= TRACKING * abs(command)
                rows.append({"gait": segment["gait"], "name": name, "command": command, "mean": mean, "held": held})
    return rows


def run_one(name: str, duration: float | None, physics: str, seconds: float | None = None) -> dict:
    """One scenario (shipped, or one of VARIANTS) on one engine: its
    metrics, the segments, the verdict; `seconds`, if given, the simulated
    time instead of the run's own (a short check)."""
    change = None
    if name in VARIANTS:
        shipped, duration, change = VARIANTS[name]
    scenario = load_scenario(SCENARIOS_DIR / f"{shipped if change else name}.yaml")
    if duration is not None:
        scenario.duration = duration
    if change is not None:
        change(scenario)
    if seconds is not None:
        scenario.duration = seconds
    scenario.physics = physics
    start = time.perf_counter()
    run = run_diagram(build_diagram(scenario))
    metrics = compute_metrics(scenario, run, name=name)
    result = {
        "scenario": name,
        "physics": physics,
        "duration": metrics["duration"],
        "fell": metrics["fell"],
        "time_of_fall": metrics["time_of_fall"],
        "max_roll_deg": math.degrees(metrics["max_abs_roll"]),
        "max_pitch_deg": math.degrees(metrics["max_abs_pitch"]),
        "final_position": metrics["final_position"],
        "segments": _segment_results(metrics),
        "gaits": list(dict.fromkeys(segment["gait"] for segment in metrics["segments"])),
        "wall_time": time.perf_counter() - start,
    }
    if name == "kick":
        motion = body_motion(run)
        after = motion["time"] > 2.9
        result["peak_vy"] = float(np.max(motion["vy"][after])) if after.any() else None
        last = motion["time"] > metrics["duration"] - 1.0
        result["final_vy"] = float(np.mean(motion["vy"][last]))
    return result


def holds(result: dict) -> bool:
    """Whether a run holds the Drake tests' bounds (the module docstring)."""
    held = not result["fell"] and all(segment["held"] for segment in result["segments"])
    if result["scenario"] in TILT_BOUNDED:
        held = held and max(result["max_roll_deg"], result["max_pitch_deg"]) < TILT_BOUND
    if "peak_vy" in result:
        held = held and result["peak_vy"] is not None and result["peak_vy"] > 1.0 and abs(result["final_vy"]) < 0.1
    return held


def _cell(result: dict) -> str:
    parts = [
        f"{s['gait']} {s['name']} {s['mean']:+.2f}/{s['command']:+.2f}{'' if s['held'] else ' (off)'}"
        for s in result["segments"]
    ]
    if result.get("peak_vy") is not None:
        parts.append(f"pushed to vy {result['peak_vy']:.2f}, back to {result['final_vy']:+.2f} m/s")
    elif "peak_vy" in result:
        parts.append("ended before the kick")
    if result["scenario"] in ("stairs", "step_down", "slope") and "final_position" in result:
        parts.append(f"ended at x {result['final_position'][0]:.2f}, z {result['final_position'][2]:.2f} m")
    return "; ".join(parts) or f"{', '.join(result['gaits'])} in place"


def table(results: list[dict]) -> str:
    """The sim-to-sim table (docs/engines.md): one row a scenario and engine."""
    lines = [
        "| scenario | engine | segments: mean / command (m/s, rad/s) | max roll, pitch (deg) | fell | holds |",
        "|---|---|---|---|---|---|",
    ]
    for result in results:
        fell = f"at {result['time_of_fall']:.2f} s" if result["fell"] else "no"
        lines.append(
            f"| {result['scenario']} ({result['duration']:g} s) | {result['physics']} | {_cell(result)} | "
            f"{result['max_roll_deg']:.1f}, {result['max_pitch_deg']:.1f} | {fell} | "
            f"{'yes' if holds(result) else 'no'} |"
        )
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument(
        "--scenarios", nargs="*", default=[*SCENARIOS, *VARIANTS], help="shipped scenarios (or VARIANTS) by name"
    )
    parser.add_argument("--robots", action="store_true", help="also every robot's diagrams/scenarios/robots/ROBOT.yaml")
    parser.add_argument("--engines", nargs="*", default=list(PHYSICS_ENGINES), choices=PHYSICS_ENGINES)
    parser.add_argument("--out", default=str(RESULTS / "sim_to_sim"), help="writes OUT.md and OUT.json")
    parser.add_argument("--table-only", action="store_true", help="rewrite OUT.md from OUT.json, running nothing")
    parser.add_argument("--seconds", type=float, help="simulated seconds of every run (default: each run's own)")
    args = parser.parse_args(argv)
    out = Path(args.out)
    if args.table_only:
        data, measured = results_file.read_json(out.with_suffix(".json"))
        results_file.write_text(out.with_suffix(".md"), table(data["runs"]), measured)
        return
    names = [(name, SCENARIOS.get(name)) for name in args.scenarios]
    if args.robots:
        names += [(f"robots/{robot}", None) for robot in ROBOTS]
    out.parent.mkdir(parents=True, exist_ok=True)
    results = []
    measured = results_file.measured_on()
    for name, duration in names:
        for physics in args.engines:
            result = run_one(name, duration, physics, args.seconds)
            results.append(result)
            print(table([result]).splitlines()[-1], f"({result['wall_time']:.0f} s)", flush=True)
            # written as it goes: what ran so far survives a later run's failure
            results_file.write_text(out.with_suffix(".md"), table(results), measured)
            results_file.write_json(out.with_suffix(".json"), {"runs": results}, measured)
    print(f"\nwrote {out.with_suffix('.md')} and {out.with_suffix('.json')}")


if __name__ == "__main__":
    main()
