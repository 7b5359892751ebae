"""PNG plots of a run: velocity tracking, orientation, ground reaction
forces and MPC solve times."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from cheetah3.diagrams.metrics import body_motion  # noqa: E402
from cheetah3.diagrams.runner import ScenarioRun  # noqa: E402
from cheetah3.robot.robot_description import LEG_NAMES  # noqa: E402


def write_plots(run: ScenarioRun, out_dir: Path) -> list[Path]:
    """Writes the four PNGs into out_dir and returns their paths."""
    motion = body_motion(run)
    count = min(len(motion["time"]), len(run.signals["command"]))
    t = motion["time"][:count]
    command = run.signals["command"][:count]
    paths = []

    figure, axes = plt.subplots(3, 1, figsize=(9, 7), sharex=True)
    for axis, key, column, label in (
        (axes[0], "vx", 0, "vx (m/s)"),
        (axes[1], "vy", 1, "vy (m/s)"),
        (axes[2], "yaw_rate", 2, "yaw rate (rad/s)"),
    ):
        axis.plot(t, motion[key][:count], label="measured")
        axis.plot(t, command[:, column], "--", label="commanded")
        axis.set_ylabel(label)
        axis.grid(True)
    axes[0].legend(loc="upper right")
    axes[-1].set_xlabel("time (s)")
    figure.suptitle("Velocity tracking (body heading frame)")
    paths.append(_save(figure, out_dir / "velocity_tracking.png"))

    figure, axes = plt.subplots(2, 1, figsize=(9, 6), sharex=True)
    axes[0].plot(t, np.degrees(motion["roll"][:count]), label="roll")
    axes[0].plot(t, np.degrees(motion["pitch"][:count]), label="pitch")
    axes[0].set_ylabel("angle (deg)")
    axes[0].legend(loc="upper right")
    axes[0].grid(True)
    axes[1].plot(t, motion["height"][:count], label="body height")
    axes[1].plot(t, command[:, 3], "--", label="commanded")
    axes[1].set_ylabel("height (m)")
    axes[1].set_xlabel("time (s)")
    axes[1].legend(loc="upper right")
    axes[1].grid(True)
    figure.suptitle("Orientation and height")
    paths.append(_save(figure, out_dir / "orientation.png"))

    figure, axes = plt.subplots(4, 1, figsize=(9, 8), sharex=True)
    planned = run.signals["foot_forces"].reshape(-1, 4, 3)
    for leg, axis in enumerate(axes):
        axis.plot(run.contact_times, run.contact_forces[:, leg, 2], label="simulated contact")
        axis.plot(run.times[: len(planned)], planned[:, leg, 2], "--", label="MPC")
        axis.set_ylabel(f"{LEG_NAMES[leg]} fz (N)")
        axis.grid(True)
    axes[0].legend(loc="upper right")
    axes[-1].set_xlabel("time (s)")
    figure.suptitle("Vertical ground reaction forces")
    paths.append(_save(figure, out_dir / "ground_reaction_forces.png"))

    figure, axes = plt.subplots(1, 2, figsize=(10, 4))
    solve_ms = np.array([r.solve_time for r in run.mpc_records]) * 1e3
    axes[0].plot([r.time for r in run.mpc_records], solve_ms, ".")
    axes[0].set_xlabel("time (s)")
    axes[0].set_ylabel("MPC update (ms)")
    axes[0].grid(True)
    axes[1].hist(solve_ms, bins=40)
    axes[1].set_xlabel("MPC update (ms)")
    axes[1].set_ylabel("count")
    figure.suptitle(f"MPC update time: median {np.median(solve_ms):.2f} ms, p99 {np.percentile(solve_ms, 99):.2f} ms")
    paths.append(_save(figure, out_dir / "mpc_solve_times.png"))
    return paths


def _save(figure, path: Path) -> Path:
    figure.tight_layout()
    figure.savefig(path, dpi=100)
    plt.close(figure)
    return path
