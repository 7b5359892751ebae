"""metrics.json: the numbers a run is judged by (the design's contract).

Two rates about the vertical, named for what they are: the yaw rate is the
heading's rate, d(yaw)/dt of the Z-Y-X yaw (what the operator commands as
`yaw_rate` and the MPC's reference integrates), and omega_z is the body's
angular velocity about the world's z axis. They differ while the body
rolls and pitches (omega_z = d(yaw)/dt - d(roll)/dt sin(pitch)): over the
last 2 s of the shipped gallop (3 m/s) mean_yaw_rate is -0.002 rad/s and
mean_omega_z +0.069 rad/s, of gallop_fast_legs (6 m/s) +0.020 and +0.085.
Tracking is judged on the yaw rate."""

from __future__ import annotations

import numpy as np

from cheetah3.diagrams.runner import ScenarioRun
from cheetah3.diagrams.scenario import Scenario
from cheetah3.robot.robot_state import POSITION, RobotState

SETTLE_TIME = 1.0  # s after each command change excluded from steady-state means
FINAL_WINDOW = 2.0  # s at the end for mean_vx, mean_vy, mean_yaw_rate, mean_omega_z


def body_motion(run: ScenarioRun) -> dict[str, np.ndarray]:
    """Per sample: time (s), roll, pitch, yaw (rad; yaw unwrapped), vx, vy in
    the body's heading frame (m/s), `yaw_rate`: the heading's rate d(yaw)/dt
    (rad/s, the unwrapped yaw differenced between samples), `omega_z`: the
    body's angular velocity about the world's z axis (rad/s; the yaw rate
    only while the body is level: omega_z = d(yaw)/dt - d(roll)/dt
    sin(pitch)), body height (m)."""
    states = [RobotState.from_vector(x) for x in run.robot_states]
    rpy = np.array([s.rpy for s in states]).reshape(-1, 3)
    yaw = np.unwrap(rpy[:, 2])
    velocity = np.array([s.linear_velocity for s in states]).reshape(-1, 3)
    cos_yaw, sin_yaw = np.cos(yaw), np.sin(yaw)
    return {
        "time": run.times,
        "roll": rpy[:, 0],
        "pitch": rpy[:, 1],
        "yaw": yaw,
        "vx": cos_yaw * velocity[:, 0] + sin_yaw * velocity[:, 1],
        "vy": -sin_yaw * velocity[:, 0] + cos_yaw * velocity[:, 1],
        "yaw_rate": np.gradient(yaw, run.times) if len(yaw) > 1 else np.zeros_like(yaw),
        "omega_z": np.array([s.angular_velocity[2] for s in states]),
        "height": run.robot_states[:, POSITION][:, 2],
    }


def _mean(values: np.ndarray, mask: np.ndarray) -> float | None:
    return float(np.mean(values[mask])) if np.any(mask) else None


def _rms(values: np.ndarray, mask: np.ndarray) -> float | None:
    return float(np.sqrt(np.mean(values[mask] ** 2))) if np.any(mask) else None


def segment_metrics(scenario: Scenario, run: ScenarioRun, motion: dict) -> list[dict]:
    """Steady-state tracking per command segment: the means over each segment
    from SETTLE_TIME after its start to its end (or the end of the run)."""
    segments = []
    times = motion["time"]
    for index, segment in enumerate(scenario.commands):
        end = scenario.commands[index + 1].time if index + 1 < len(scenario.commands) else run.duration
        mask = (times >= segment.time + SETTLE_TIME) & (times <= end)
        segments.append(
            {
                "start": segment.time,
                "end": end,
                "gait": segment.gait,
                "command": {"vx": segment.vx, "vy": segment.vy, "yaw_rate": segment.yaw_rate},
                "mean_vx": _mean(motion["vx"], mask),
                "mean_vy": _mean(motion["vy"], mask),
                "mean_yaw_rate": _mean(motion["yaw_rate"], mask),
                "mean_omega_z": _mean(motion["omega_z"], mask),
                "mean_height": _mean(motion["height"], mask),
                "max_abs_roll": float(np.max(np.abs(motion["roll"][mask]))) if np.any(mask) else None,
                "max_abs_pitch": float(np.max(np.abs(motion["pitch"][mask]))) if np.any(mask) else None,
            }
        )
    return segments


def compute_metrics(scenario: Scenario, run: ScenarioRun, name: str = "") -> dict:
    """The metrics.json dictionary (SI units, angles in rad)."""
    motion = body_motion(run)
    times = motion["time"]
    count = min(len(times), len(run.signals["command"]))
    command = run.signals["command"][:count]
    times = times[:count]
    final = times >= (run.duration - FINAL_WINDOW)
    after_first_second = times >= 1.0
    solve_ms = np.array([record.solve_time for record in run.mpc_records]) * 1e3
    totals = run.mpc_totals
    metrics = {
        "scenario": name,
        "fell": bool(run.fell),
        "interrupted": bool(run.interrupted),
        "time_of_fall": run.time_of_fall,
        "duration": float(run.duration),
        "mean_vx": _mean(motion["vx"][:count], final),
        "mean_vy": _mean(motion["vy"][:count], final),
        # the heading's rate (the unwrapped yaw's), and the mean angular
        # velocity about the world's z axis, which differs from it while the
        # body rolls and pitches out of phase (a gallop)
        "mean_yaw_rate": _mean(motion["yaw_rate"][:count], final),
        "mean_omega_z": _mean(motion["omega_z"][:count], final),
        "rms_vx_error": _rms(motion["vx"][:count] - command[:, 0], after_first_second),
        "rms_vy_error": _rms(motion["vy"][:count] - command[:, 1], after_first_second),
        "rms_yaw_rate_error": _rms(motion["yaw_rate"][:count] - command[:, 2], after_first_second),
        "rms_height_error": _rms(motion["height"][:count] - command[:, 3], after_first_second),
        "max_abs_roll": float(np.max(np.abs(motion["roll"]))),
        "max_abs_pitch": float(np.max(np.abs(motion["pitch"]))),
        "final_position": [float(v) for v in run.robot_states[-1, 4:7]],
        "mpc_solve_ms": {
            "median": float(np.median(solve_ms)),
            "p99": float(np.percentile(solve_ms, 99)),
            "max": float(max(np.max(solve_ms), 1e3 * totals["max_solve_time"])),
        },
        "mpc_solves": totals["updates"],
        "mpc_failures": totals["failures"],
        # non-finite values that reached the controller and were kept from the plant or the motors
        "non_finite": {
            "estimator_samples": int(run.non_finite.get("estimator_samples", 0)),
            "mpc_updates": totals["non_finite"],
            "leg_controller_ticks": int(run.non_finite.get("leg_controller_ticks", 0)),
        },
        "real_time_factor": float(run.duration / run.wall_time) if run.wall_time > 0 else None,
        "wall_time": float(run.wall_time),
        "segments": segment_metrics(scenario, run, motion),
    }
    if "planner" in totals:
        # a planner process beside the loop: its plans asked for, delivered, late and dropped
        metrics["mpc_planner"] = totals["planner"]
    return metrics
