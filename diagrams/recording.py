"""run.rrd: a rerun recording of a run (body pose, joint angles, foot
positions, ground-reaction-force arrows, MPC solve times)."""

from __future__ import annotations

from pathlib import Path

import rerun as rr
from cheetah3.diagrams.rerun_frames import log_frame, log_static_scene
from cheetah3.diagrams.runner import ScenarioRun

from cheetah3.robot.leg_kinematics import LegKinematics
from cheetah3.robot.robot_description import JOINT_NAMES, RobotDescription
from cheetah3.robot.robot_state import JOINT_POSITIONS


def write_recording(run: ScenarioRun, description: RobotDescription, path: Path) -> Path:
    """Writes the rerun recording of `run` to `path`."""
    recording = rr.RecordingStream("cheetah3")
    recording.save(str(path))
    log_static_scene(recording, description)
    kinematics = LegKinematics(description)
    planned = run.signals["foot_forces"].reshape(-1, 4, 3)
    for i, t in enumerate(run.times):
        recording.set_time("sim_time", duration=float(t))
        contact = (run.contact_points[i], run.contact_forces[i]) if i < len(run.contact_forces) else None
        log_frame(
            recording, kinematics, description, run.robot_states[i], planned[i] if i < len(planned) else None, contact
        )
    time_column = rr.TimeColumn("sim_time", duration=run.times)
    for j, name in enumerate(JOINT_NAMES):
        recording.send_columns(
            f"joints/{name}",
            indexes=[time_column],
            columns=rr.Scalars.columns(scalars=run.robot_states[:, JOINT_POSITIONS][:, j]),
        )
    if run.mpc_records:
        recording.send_columns(
            "mpc/solve_time_ms",
            indexes=[rr.TimeColumn("sim_time", duration=[r.time for r in run.mpc_records])],
            columns=rr.Scalars.columns(scalars=[r.solve_time * 1e3 for r in run.mpc_records]),
        )
    recording.flush()
    return path
