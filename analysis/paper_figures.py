"""The paper's figures, reproduced in simulation, with a Markdown report that
puts our numbers beside the paper's.

  Fig. 4  MPC solve-time distribution while galloping
  Fig. 5  turning in place while trotting, and -1 -> 1 m/s in 2 s
  Fig. 6  orientation while bounding at the paper's 2.25 m/s
  Fig. 7  velocity and orientation after a sideways kick
  Fig. 8  leg data (joint speeds and torques against the actuator limits)
          while galloping at 2.5 m/s
  Fig. 9  commanded forces and estimated orientation, same run
  Fig. 10 gallop velocity tracking (the paper: up to 3 m/s)

Figures 8-9 show the last second of the gallop run (before the fall, if the
robot falls before holding 2.5 m/s; the report says so).

  .venv/bin/python analysis/paper_figures.py [--out out/paper_figures] [--short]
"""

import argparse
import dataclasses
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from cheetah3.diagrams.api import CommandRateLimits, CommandSegment, Disturbance, Scenario  # noqa: E402
from cheetah3.diagrams.metrics import body_motion  # noqa: E402
from cheetah3.diagrams.runner import build_diagram, run_diagram  # noqa: E402


@dataclasses.dataclass
class Figure:
    name: str
    scenario: Scenario
    paper: str


BOUND_SPEED = 2.25  # m/s, the paper's Fig. 6


def _trot_to_gallop(top_speed: float | None = None) -> list[CommandSegment]:
    """Trot, 1 m/s from 0.5 s, gallop from 2 s (to `top_speed` from 3 s)."""
    commands = [CommandSegment(0.0, "trot"), CommandSegment(0.5, "trot", vx=1.0), CommandSegment(2.0, "gallop", vx=1.0)]
    return commands + ([CommandSegment(3.0, "gallop", vx=top_speed)] if top_speed is not None else [])


def _scenarios(short: bool) -> list[Figure]:
    scale = 0.5 if short else 1.0
    return [
        Figure(
            "fig4_gallop_solve_times",
            Scenario.for_robot(
                duration=4.0 + 4.0 * scale,
                command_limits=CommandRateLimits(acceleration=1.0),
                commands=_trot_to_gallop(),
            ),
            "solve times mostly 0.2-1 ms (qpOASES, C++, 2011 laptop)",
        ),
        Figure(
            "fig5_trot_turn_and_acceleration",
            Scenario.for_robot(
                duration=6.0 + 4.0 * scale,
                command_limits=CommandRateLimits(acceleration=1.0, yaw_acceleration=6.0),
                commands=[
                    CommandSegment(0.0, "trot"),
                    CommandSegment(0.5, "trot", vx=-1.0),
                    CommandSegment(3.0, "trot", vx=1.0),
                    CommandSegment(5.5, "trot", yaw_rate=2.8),
                ],
            ),
            "turn in place over 150 deg/s; -1 to 1 m/s in 2 s",
        ),
        Figure(
            "fig6_bound_orientation",
            Scenario.for_robot(
                duration=4.0 + 4.0 * scale,
                command_limits=CommandRateLimits(acceleration=1.0),
                commands=[
                    CommandSegment(0.0, "stand"),
                    CommandSegment(0.5, "bound"),
                    CommandSegment(1.0, "bound", vx=BOUND_SPEED),
                ],
            ),
            "2.25 m/s bound, roll and pitch within a few degrees",
        ),
        Figure(
            "fig7_kick",
            Scenario.for_robot(
                duration=4.0 + 2.0 * scale,
                state_source="estimator",
                commands=[CommandSegment(0.0, "trot")],
                disturbances=[Disturbance(time=3.0, duration=0.1, force=[0.0, 600.0, 0.0])],
            ),
            "kicked to over 1 m/s sideways, roll and pitch within 10 deg",
        ),
        Figure(
            "fig8_9_gallop_leg_data",
            Scenario.for_robot(
                duration=5.0 + 4.0 * scale,
                state_source="estimator",
                command_limits=CommandRateLimits(acceleration=0.5),
                commands=_trot_to_gallop(2.5),
            ),
            "2.5 m/s gallop; hips near their 15 rad/s limit; roll and pitch within about 10 deg",
        ),
        Figure(
            "fig10_gallop_tracking",
            Scenario.for_robot(
                duration=4.0 + 4.0 * scale,
                command_limits=CommandRateLimits(acceleration=0.5),
                commands=_trot_to_gallop(3.0),
            ),
            "gallop tracks the command up to 3 m/s",
        ),
    ]


def _plot_motion(run, motion, keys, path: Path, title: str) -> None:
    count = min(len(motion["time"]), len(run.signals["command"]))
    t = motion["time"][:count]
    command = run.signals["command"][:count]
    figure, axes = plt.subplots(len(keys), 1, figsize=(8, 2.2 * len(keys)), sharex=True)
    for axis, (key, label, column, scale) in zip(np.atleast_1d(axes), keys):
        axis.plot(t, motion[key][:count] * scale, label="simulation")
        if column is not None:
            axis.plot(t, command[:, column] * scale, "--", label="command")
        axis.set_ylabel(label)
        axis.grid(True)
    np.atleast_1d(axes)[0].legend(loc="upper right")
    np.atleast_1d(axes)[-1].set_xlabel("time (s)")
    figure.suptitle(title)
    figure.tight_layout()
    figure.savefig(path, dpi=100)
    plt.close(figure)


LEG_NAMES = ("FR", "FL", "HR", "HL")


def _plot_gallop_leg_data(run, motion, out: Path) -> str:
    """Fig. 8 (hip and knee speeds and torques of each leg against the
    actuator limits) and Fig. 9 (commanded vertical forces, estimated roll
    and pitch) over the last second of the run; returns the report cell."""
    from cheetah3.robot.actuator_model import ActuatorConfig
    from cheetah3.robot.robot_state import JOINT_VELOCITIES

    count = min(len(run.times), len(run.signals["joint_torques"]))
    t = run.times[:count]
    end = t[-1] if run.time_of_fall is None else run.time_of_fall - 0.3
    window = (t >= end - 1.0) & (t <= end)
    speeds = run.robot_states[:count, JOINT_VELOCITIES].reshape(-1, 4, 3)
    torques = run.signals["joint_torques"][:count].reshape(-1, 4, 3)
    limits = ActuatorConfig().no_load_speeds()
    figure, axes = plt.subplots(2, 2, figsize=(11, 6), sharex=True)
    for column, (joint, name) in enumerate(((1, "hip"), (2, "knee"))):
        for leg, leg_name in enumerate(LEG_NAMES):
            axes[0, column].plot(t[window], speeds[window, leg, joint], label=leg_name)
            axes[1, column].plot(t[window], torques[window, leg, joint], label=leg_name)
        for sign in (-1, 1):
            axes[0, column].axhline(sign * limits[joint], color="red", linestyle="--", linewidth=1)
        axes[0, column].set_ylabel(f"{name} speed (rad/s)")
        axes[1, column].set_ylabel(f"{name} torque command (N m)")
        axes[1, column].set_xlabel("time (s)")
        for axis in axes[:, column]:
            axis.grid(True)
    axes[0, 0].legend(loc="upper right", ncol=4)
    figure.suptitle(
        f"Fig. 8: leg data while galloping at {motion['vx'][:count][window].mean():.2f} m/s (red: no-load speed)"
    )
    figure.tight_layout()
    figure.savefig(out / "fig8_gallop_leg_data.png", dpi=100)
    plt.close(figure)

    forces = run.signals["foot_forces"][:count].reshape(-1, 4, 3)
    estimated = body_motion(dataclasses.replace(run, robot_states=run.signals["estimated_state"][:count], times=t))
    figure, axes = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    for leg, leg_name in enumerate(LEG_NAMES):
        axes[0].plot(t[window], forces[window, leg, 2], label=leg_name)
    axes[0].set_ylabel("commanded f_z (N)")
    axes[0].legend(loc="upper right", ncol=4)
    degrees = 180.0 / np.pi
    axes[1].plot(t[window], estimated["roll"][window] * degrees, label="roll")
    axes[1].plot(t[window], estimated["pitch"][window] * degrees, label="pitch")
    axes[1].set_ylabel("estimated angle (deg)")
    axes[1].set_xlabel("time (s)")
    axes[1].legend(loc="upper right")
    for axis in axes:
        axis.grid(True)
    figure.suptitle("Fig. 9: commanded forces and estimated orientation while galloping")
    figure.tight_layout()
    figure.savefig(out / "fig9_gallop_forces_orientation.png", dpi=100)
    plt.close(figure)
    hip_peak = np.abs(speeds[window, :, 1]).max()
    return (
        f"last second: vx {motion['vx'][:count][window].mean():.2f} m/s, hip speed peak {hip_peak:.1f} rad/s "
        f"(no-load {limits[1]:.1f}), peak f_z {forces[window, :, 2].max():.0f} N, roll within "
        f"{np.abs(estimated['roll'][window]).max() * degrees:.1f} deg, pitch within "
        f"{np.abs(estimated['pitch'][window]).max() * degrees:.1f} deg"
    )


def make_figures(out: Path, short: bool = False) -> list[str]:
    """Runs every figure's scenario, writes the PNGs and report.md, returns
    the report's lines."""
    out.mkdir(parents=True, exist_ok=True)
    lines = ["# The paper's figures in simulation", "", "| figure | paper | this simulation |", "|---|---|---|"]
    degrees = 180.0 / np.pi
    for figure in _scenarios(short):
        scenario = figure.scenario
        run = run_diagram(build_diagram(scenario))
        motion = body_motion(run)
        t = motion["time"]
        fell = f" (FELL at {run.time_of_fall:.1f} s)" if run.fell else ""
        if figure.name.startswith("fig4"):
            solve = np.array([r.solve_time for r in run.mpc_records if r.time > 2.0]) * 1e3
            plt.figure(figsize=(7, 4))
            plt.hist(solve, bins=40)
            plt.xlabel("MPC update (ms)")
            plt.ylabel("count")
            plt.title("Fig. 4: MPC update time while galloping")
            plt.tight_layout()
            plt.savefig(out / f"{figure.name}.png", dpi=100)
            plt.close()
            ours = f"median {np.median(solve):.2f} ms, p99 {np.percentile(solve, 99):.2f} ms (OSQP via Drake, Python)"
        elif figure.name.startswith("fig5"):
            keys = [("vx", "vx (m/s)", 0, 1.0), ("yaw_rate", "yaw rate (deg/s)", 2, degrees)]
            _plot_motion(run, motion, keys, out / f"{figure.name}.png", "Fig. 5: trot acceleration and turn")
            reached = t[(t > 3.0) & (motion["vx"] > 0.9)]
            turn = motion["yaw_rate"][t > t[-1] - 1.0].mean() * degrees
            accel = f"{reached[0] - 3.0:.2f} s" if len(reached) else "not reached"
            ours = f"-1 to 0.9 m/s in {accel}; turning at {turn:.0f} deg/s{fell}"
        elif figure.name.startswith("fig6"):
            keys = [("roll", "roll (deg)", None, degrees), ("pitch", "pitch (deg)", None, degrees), ("vx", "vx", 0, 1)]
            _plot_motion(run, motion, keys, out / f"{figure.name}.png", "Fig. 6: orientation while bounding")
            late = t > t[-1] - 2.0
            ours = (
                f"{BOUND_SPEED} m/s commanded: vx {motion['vx'][late].mean():.2f} m/s, roll within "
                f"{np.abs(motion['roll'][late]).max() * degrees:.1f} deg, pitch within "
                f"{np.abs(motion['pitch'][late]).max() * degrees:.1f} deg{fell}"
            )
        elif figure.name.startswith("fig7"):
            keys = [
                ("vy", "vy (m/s)", 1, 1.0),
                ("roll", "roll (deg)", None, degrees),
                ("pitch", "pitch (deg)", None, degrees),
            ]
            _plot_motion(run, motion, keys, out / f"{figure.name}.png", "Fig. 7: recovery from a kick")
            after = t > 2.9
            ours = (
                f"peak vy {motion['vy'][after].max():.2f} m/s; roll within "
                f"{np.abs(motion['roll'][after]).max() * degrees:.1f} deg, pitch within "
                f"{np.abs(motion['pitch'][after]).max() * degrees:.1f} deg{fell}"
            )
        elif figure.name.startswith("fig8"):
            ours = _plot_gallop_leg_data(run, motion, out) + fell
        else:
            keys = [("vx", "vx (m/s)", 0, 1.0)]
            _plot_motion(run, motion, keys, out / f"{figure.name}.png", "Fig. 10: gallop velocity tracking")
            ours = f"highest speed reached {motion['vx'].max():.2f} m/s{fell}"
        lines.append(f"| {figure.name} | {figure.paper} | {ours} |")
        print(lines[-1], flush=True)
    (out / "report.md").write_text("\n".join(lines) + "\n")
    return lines


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--out", default="out/paper_figures")
    parser.add_argument("--short", action="store_true", help="shorter runs (as in the test suite)")
    args = parser.parse_args(argv)
    make_figures(Path(args.out), short=args.short)
    print(f"wrote {args.out}/report.md and the figures")


if __name__ == "__main__":
    main()
