"""run.rrd: a rerun recording of a run (body pose, joint angles, foot
positions, ground-reaction-force arrows, MPC solve times)."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
import rerun as rr

from cheetah3.robot.leg_kinematics import LegKinematics
from cheetah3.robot.robot_description import JOINT_NAMES, LEG_NAMES, RobotDescription
from cheetah3.robot.robot_state import JOINT_POSITIONS, RobotState

if TYPE_CHECKING:
    from diagrams.runner import ScenarioRun

FORCE_ARROW_SCALE = 1.0 / 500.0  # m of arrow per N


def log_static_scene(recording: rr.RecordingStream, description: RobotDescription) -> None:
    """The ground and the body's box, once."""
    length, width, height = description.body_size
    recording.log("world/ground", rr.Boxes3D(centers=[[0, 0, -0.005]], half_sizes=[[20, 20, 0.005]]), static=True)
    recording.log(
        "world/body/box",
        rr.Boxes3D(half_sizes=[[length / 2, width / 2, height / 2]], colors=[[90, 120, 200]]),
        static=True,
    )


def log_frame(
    recording: rr.RecordingStream,
    kinematics: LegKinematics,
    description: RobotDescription,
    robot_state: np.ndarray,
    planned_forces: np.ndarray | None = None,
    contact: tuple[np.ndarray, np.ndarray] | None = None,
) -> None:
    """One instant (at the recording's time): the body's pose, the feet, the
    MPC's forces (4, 3) on them, and the contact forces (points, forces)
    where there are any."""
    robot = RobotState.from_vector(robot_state)
    w, x, y, z = robot_state[0:4]
    recording.log("world/body", rr.Transform3D(translation=robot.position, quaternion=rr.Quaternion(xyzw=[x, y, z, w])))
    feet = robot.position + kinematics.foot_positions(robot.joint_positions) @ robot.rotation.T
    recording.log("world/feet", rr.Points3D(feet, radii=description.foot_radius, labels=list(LEG_NAMES)))
    if planned_forces is not None:
        recording.log(
            "world/mpc_forces",
            rr.Arrows3D(origins=feet, vectors=planned_forces * FORCE_ARROW_SCALE, colors=[[230, 120, 30]]),
        )
    if contact is not None:
        points, forces = contact
        points = np.where(np.isnan(points), feet, points)
        recording.log(
            "world/contact_forces",
            rr.Arrows3D(origins=points, vectors=forces * FORCE_ARROW_SCALE, colors=[[40, 180, 80]]),
        )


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
