"""The speed envelope of every gait, with the one set of gains and weights.

For each gait, a staircase of forward-speed commands (and one of yaw rates)
is run until the robot falls or the staircase ends; a level counts as held
when the robot did not fall during it and its mean over the level, after a
settling second, is within 10 % of the command (the yaw rate's: the
heading's rate, d(yaw)/dt, as commanded; not omega_z). Prints a table beside the
paper's numbers and writes gait_envelope.png.

  .venv/bin/python analysis/gait_envelope.py [--out out/gait_envelope] [--workers 2] [--gaits trot bound]
      [--robot go1] [--levels N] [--level-seconds S]

--robot runs it for another robot of models/robots/ on its scaled
controller: the staircases' speeds and yaw rates are the Cheetah 3's at the
same Froude number (speeds times sqrt(h / h_cheetah3), yaw rates divided by
it, h the standing heights), with more levels above the top (BEYOND_THE_TOP)
to find where the robot's own envelope ends.

--levels N and --level-seconds S run only the first N levels of each
staircase, S seconds each: a smoke run.

With --long it runs instead each gait for 30 s at half and at full its top
speed, on the estimator, over 4 sensor seeds (--seeds), and reports falls
and the largest roll and pitch beside the paper's 10 degrees.
"""

import argparse
import dataclasses
import json
import multiprocessing
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from analysis import results_file  # noqa: E402
from cheetah3.controller_scaling import REFERENCE_ROBOT  # noqa: E402
from cheetah3.diagrams.api import CommandRateLimits, CommandSegment, Scenario  # noqa: E402
from cheetah3.diagrams.metrics import body_motion  # noqa: E402
from cheetah3.diagrams.progress import note, progress_bar  # noqa: E402
from cheetah3.diagrams.runner import build_diagram, run_diagram  # noqa: E402
from cheetah3.diagrams.scenario import MAX_SPEED, MAX_YAW_RATE, Sensors  # noqa: E402
from cheetah3.robot.robot_description import RobotDescription  # noqa: E402
from cheetah3.robot.robot_file import RobotFileError, load_robot_file  # noqa: E402

SETTLE = 1.0  # s at the start of a level left out of its mean
BEYOND_THE_TOP = (1.25, 1.5, 1.75, 2.0)  # --robot: more levels, as multiples of the scaled staircase's top
TOLERANCE = 0.1  # a level is held within 10 % of its command
LONG_SECONDS = 30.0  # --long: each gait this long at half and full its top speed
LONG_SEEDS = [1, 2, 3, 4]
TILT_LIMIT_DEG = 10.0  # the paper's bound on roll and pitch


@dataclasses.dataclass
class Study:
    """One gait's staircases and the paper's targets for it."""

    gait: str
    speeds: list[float]
    yaw_rates: list[float]
    target_speed: float | None
    target_yaw_rate_deg: float | None
    level_duration: float = 5.0
    voltage: float | None = None  # the motors' supply voltage (V; None: the robot's)
    label: str = ""
    top_speed: float | None = None  # the long runs' full speed (default: the staircase's top)
    robot: str = "cheetah3"

    @property
    def name(self) -> str:
        return self.label or self.gait

    @property
    def long_speeds(self) -> list[float]:
        """The long runs' speeds: half and full the top speed."""
        top = self.speeds[-1] if self.top_speed is None else self.top_speed
        return [top / 2.0, top]


STUDIES = [
    Study("trot", [0.5, 1.0, 1.2, 1.5], [1.5, 2.8, 3.5], 1.2, 150),
    Study("flying_trot", [1.0, 1.5, 1.7, 2.0], [2.0, 3.1416], 1.7, 180),
    Study("pace", [0.5, 1.0, 1.25], [], 1.0, None),
    Study("bound", [1.0, 1.5, 2.0, 2.5], [3.1416], 2.5, 180),
    Study("pronk", [0.0], [], None, None, level_duration=30.0, top_speed=0.5),
    Study("gallop", [1.0, 2.0, 2.5, 3.0], [], 3.0, None),
    Study(
        "gallop",
        [2.0, 3.0, 4.0, 5.0, 6.0],
        [],
        6.0,
        None,
        voltage=130.0,
        label="gallop_30rad_s",
        # for 30 s, 6 m/s fell with 2 of 4 sensor seeds (1 and 3); 5 m/s held
        # with 4 of 4 (5.22 m/s, roll up to 9.7 deg, pitch 10.3)
        top_speed=5.0,
    ),
    Study("three_legged", [0.25, 0.5], [], 0.5, None, level_duration=10.0),
]


def froude_factor(robot: str) -> float:
    """sqrt(h / h_cheetah3): the ratio of speeds at the same Froude number."""
    height, reference = (RobotDescription.from_robot(name).nominal_body_height for name in (robot, REFERENCE_ROBOT))
    return float(np.sqrt(height / reference))


def for_robot(study: Study, robot: str) -> Study:
    """The study on `robot`: its staircases at the Cheetah 3's Froude
    numbers, each with the levels BEYOND_THE_TOP above its top."""
    factor = froude_factor(robot)

    def levels(values: list[float], scale: float, limit: float) -> list[float]:
        scaled = [round(v * scale, 2) for v in values]
        if scaled and scaled[-1] > 0:
            scaled += [round(step * scaled[-1], 2) for step in BEYOND_THE_TOP]
        return [v for v in scaled if v <= limit]  # within what a scenario accepts

    top = None if study.top_speed is None else round(study.top_speed * factor, 2)
    return dataclasses.replace(
        study,
        speeds=levels(study.speeds, factor, MAX_SPEED),
        yaw_rates=levels(study.yaw_rates, 1.0 / factor, MAX_YAW_RATE),
        target_speed=None,
        target_yaw_rate_deg=None,
        top_speed=top,
        robot=robot,
    )


def study_scenario(study: Study, duration: float, commands: list[CommandSegment], **fields) -> Scenario:
    """The study's robot (its motors at the study's voltage) standing, then
    the gait from 0.5 s, then `commands`; `fields`: the scenario's others."""
    start = [CommandSegment(0.0, "stand"), CommandSegment(0.5, study.gait)]
    if study.voltage is not None:
        robots_own = Scenario.for_robot(study.robot).actuators
        fields["actuators"] = dataclasses.replace(robots_own, voltage=study.voltage)
    return Scenario.for_robot(study.robot, duration=duration, commands=start + commands, **fields)


def staircase_scenario(study: Study, key: str, levels: list[float]) -> Scenario:
    """Stand, start the gait, then hold each level of `key` (vx or yaw_rate) in turn."""
    steps = [
        CommandSegment(1.5 + i * study.level_duration, study.gait, **{key: level}) for i, level in enumerate(levels)
    ]
    limits = CommandRateLimits(acceleration=1.0, yaw_acceleration=4.0)
    return study_scenario(study, 1.5 + study.level_duration * len(levels), steps, command_limits=limits)


def run_staircase(study: Study, key: str, levels: list[float]) -> dict:
    """Runs one staircase; returns the levels held and the orientation RMS."""
    scenario = staircase_scenario(study, key, levels)
    run = run_diagram(build_diagram(scenario))
    motion = body_motion(run)
    # the yaw rate is the heading's (what the command asks for), not omega_z
    measured = {"vx": motion["vx"], "yaw_rate": motion["yaw_rate"]}[key]
    t = motion["time"]
    held, means = [], []
    for i, level in enumerate(levels):
        start = 1.5 + i * study.level_duration
        end = start + study.level_duration
        if run.fell and run.time_of_fall < end:
            break
        mask = (t >= start + SETTLE) & (t <= end)
        mean = float(np.mean(measured[mask]))
        means.append(mean)
        if abs(mean - level) <= TOLERANCE * max(abs(level), 0.5):
            held.append(level)
    moving = t >= 1.5
    return {
        "levels": levels,
        "means": means,
        "held": held,
        "fell": run.fell,
        "time_of_fall": run.time_of_fall,
        "roll_rms_deg": float(np.degrees(np.sqrt(np.mean(motion["roll"][moving] ** 2)))),
        "pitch_rms_deg": float(np.degrees(np.sqrt(np.mean(motion["pitch"][moving] ** 2)))),
        "duration": run.duration,
    }


def shortened(study: Study, levels: int | None = None, level_seconds: float | None = None) -> Study:
    """The study with only the first `levels` levels of each staircase, each
    `level_seconds` long (None: as they are)."""
    fields = {} if level_seconds is None else {"level_duration": level_seconds}
    if levels is not None:
        fields |= {"speeds": study.speeds[:levels], "yaw_rates": study.yaw_rates[:levels]}
    return dataclasses.replace(study, **fields)


def _job(args):
    study, key, levels = args
    return study.name, key, run_staircase(study, key, levels)


def long_run(study: Study, speed: float, seed: int, seconds: float = LONG_SECONDS) -> dict:
    """`seconds` of the study's gait at `speed` on the estimator with sensor
    seed `seed`: whether it fell, the mean speed and the largest roll and
    pitch after the first ramp (deg)."""
    moving = [CommandSegment(1.5, study.gait, vx=speed)]
    scenario = study_scenario(study, seconds, moving, sensors=Sensors(seed=seed))
    run = run_diagram(build_diagram(scenario))
    motion = body_motion(run)
    steady = motion["time"] >= 1.5 + SETTLE + speed  # the ramp to `speed` at 1 m/s^2, then a second
    return {
        "gait": study.name,
        "speed": speed,
        "seed": seed,
        "fell": run.fell,
        "time_of_fall": run.time_of_fall,
        "mean_vx": float(np.mean(motion["vx"][steady])) if steady.any() else float("nan"),
        "max_roll_deg": float(np.degrees(np.max(np.abs(motion["roll"][steady])))),
        "max_pitch_deg": float(np.degrees(np.max(np.abs(motion["pitch"][steady])))),
    }


def _long_job(args):
    return long_run(*args)


def run_long(studies: list[Study], seeds: list[int], workers: int, out: Path) -> list[dict]:
    """--long: every study for LONG_SECONDS at half and full its top speed,
    over `seeds`; prints a line a run and the cases past TILT_LIMIT_DEG."""
    jobs = [(study, speed, seed) for study in studies for speed in study.long_speeds for seed in seeds]
    with multiprocessing.get_context("spawn").Pool(workers) as pool:
        results = []
        for result in pool.imap_unordered(_long_job, jobs):
            results.append(result)
            print(
                f"  {result['gait']:>16} {result['speed']:4.2f} m/s seed {result['seed']}: "
                f"{_outcome(result)}, "
                f"mean vx {result['mean_vx']:.2f}, max |roll| {result['max_roll_deg']:.1f} deg, "
                f"max |pitch| {result['max_pitch_deg']:.1f} deg",
                flush=True,
            )
    out.mkdir(parents=True, exist_ok=True)
    (out / "long_runs.json").write_text(json.dumps(results, indent=2) + "\n")
    falls = [r for r in results if r["fell"]]
    tilted = [r for r in results if max(r["max_roll_deg"], r["max_pitch_deg"]) > TILT_LIMIT_DEG]
    summary = f"{len(results)} of {LONG_SECONDS:g} s, {len(falls)} falls, {len(tilted)} past {TILT_LIMIT_DEG:g} deg"
    print(f"long runs: {summary}")
    return results


def _outcome(result: dict) -> str:
    return f"FELL at {result['time_of_fall']:.1f} s" if result["fell"] else "up"


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--out", default="out/gait_envelope", help="output directory")
    parser.add_argument("--workers", type=int, default=2, help="parallel simulations")
    parser.add_argument("--gaits", nargs="*", help="only these studies (by name)")
    parser.add_argument(
        "--long", action="store_true", help=f"{LONG_SECONDS:g} s of each gait at half and full its top speed"
    )
    parser.add_argument("--seeds", type=int, nargs="*", default=LONG_SEEDS, help="sensor seeds of the long runs")
    parser.add_argument(
        "--robot", help="a robot of models/robots/, its staircases scaled and extended (default: the Cheetah 3's own)"
    )
    parser.add_argument("--levels", type=int, help="only the first N levels of each staircase")
    parser.add_argument("--level-seconds", type=float, help="each level this long (default: the study's)")
    args = parser.parse_args(argv)
    studies = [s for s in STUDIES if not args.gaits or s.name in args.gaits]
    if args.robot is not None:
        try:
            load_robot_file(args.robot)
        except RobotFileError as error:
            parser.error(str(error))
        # the 30 rad/s legs are the Cheetah 3's motors at 130 V: a study of that robot only
        studies = [for_robot(s, args.robot) for s in studies if s.voltage is None]
    studies = [shortened(s, args.levels, args.level_seconds) for s in studies]
    if args.long:
        run_long(studies, args.seeds, args.workers, Path(args.out))
        return
    jobs = [(s, "vx", s.speeds) for s in studies] + [(s, "yaw_rate", s.yaw_rates) for s in studies if s.yaw_rates]
    with multiprocessing.get_context("spawn").Pool(args.workers) as pool:
        results = {}
        for name, key, result in progress_bar(pool.imap_unordered(_job, jobs), "staircases", total=len(jobs)):
            results.setdefault(name, {})[key] = result
            note(f"  done: {name} {key}: held {result['held']}, fell {result['fell']}")

    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    results_file.write_json(out / "gait_envelope.json", results)
    columns = ("gait", 16), ("max vx held", 12), ("paper", 6), ("max yaw held", 13), ("paper", 6)
    columns += ("roll rms", 9), ("pitch rms", 10), ("fell", 6)
    print(" ".join(f"{name:>{width}}" for name, width in columns))
    rows = []
    for study in studies:
        result = results[study.name]
        speed = max(result["vx"]["held"], default=None)
        yaw = max(result.get("yaw_rate", {}).get("held", []), default=None)
        rows.append((study, speed, yaw, result["vx"]))
        fell = result["vx"]["fell"] or result.get("yaw_rate", {}).get("fell", False)
        print(
            f"{study.name:>16} {_fmt(speed, 'm/s'):>12} {_fmt(study.target_speed, ''):>6} "
            f"{_fmt(None if yaw is None else np.degrees(yaw), 'deg/s'):>13} {_fmt(study.target_yaw_rate_deg, ''):>6} "
            f"{result['vx']['roll_rms_deg']:8.1f}° {result['vx']['pitch_rms_deg']:9.1f}° {str(fell):>6}"
        )
    _plot(rows, out / "gait_envelope.png")
    print(f"wrote {out}/gait_envelope.png and gait_envelope.json")


def _fmt(value, unit: str) -> str:
    return "-" if value is None else f"{value:.2f}{(' ' + unit) if unit else ''}"


def _plot(rows, path: Path) -> None:
    figure, axis = plt.subplots(figsize=(10, 4.5))
    names = [study.name for study, *_ in rows]
    held = [speed or 0.0 for _, speed, _, _ in rows]
    targets = [study.target_speed or 0.0 for study, *_ in rows]
    x = np.arange(len(rows))
    axis.bar(x - 0.2, held, 0.4, label="highest speed held 5 s (simulation)")
    axis.bar(x + 0.2, targets, 0.4, label="paper's target", alpha=0.5)
    axis.set_xticks(x, names, rotation=20)
    axis.set_ylabel("forward speed (m/s)")
    axis.legend()
    axis.grid(True, axis="y")
    robot = rows[0][0].robot if rows else REFERENCE_ROBOT
    figure.suptitle(f"Gait speed envelope of the {robot}, one set of gains and weights")
    figure.tight_layout()
    figure.savefig(path, dpi=100)
    plt.close(figure)


if __name__ == "__main__":
    main()
