"""run.rrd: a rerun recording of a run (body pose, joint angles, foot
positions, ground-reaction-force arrows, MPC solve times)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import rerun as rr

from cheetah3.robot.leg_kinematics import LegKinematics
from cheetah3.robot.robot_description import JOINT_NAMES, LEG_NAMES, RobotDescription
from cheetah3.robot.robot_state import JOINT_POSITIONS, RobotState
from diagrams.runner import ScenarioRun

FORCE_ARROW_SCALE = 1.0 / 500.0  # m of arrow per N


def write_recording(run: ScenarioRun, description: RobotDescription, path: Path) -> Path:
    """Writes the rerun recording of `run` to `path`."""
    recording = rr.RecordingStream("cheetah3")
    recording.save(str(path))
    length, width, height = description.body_size
    recording.log("world/ground", rr.Boxes3D(centers=[[0, 0, -0.005]], half_sizes=[[20, 20, 0.005]]), static=True)
    recording.log(
        "world/body/box",
        rr.Boxes3D(half_sizes=[[length / 2, width / 2, height / 2]], colors=[[90, 120, 200]]),
        static=True,
    )
    kinematics = LegKinematics(description)
    planned = run.signals["foot_forces"].reshape(-1, 4, 3)
    for i, t in enumerate(run.times):
        robot = RobotState.from_vector(run.robot_states[i])
        recording.set_time("sim_time", duration=float(t))
        w, x, y, z = run.robot_states[i, 0:4]
        recording.log(
            "world/body", rr.Transform3D(translation=robot.position, quaternion=rr.Quaternion(xyzw=[x, y, z, w]))
        )
        feet = robot.position + kinematics.foot_positions(robot.joint_positions) @ robot.rotation.T
        recording.log("world/feet", rr.Points3D(feet, radii=description.foot_radius, labels=list(LEG_NAMES)))
        if i < len(planned):
            recording.log(
                "world/mpc_forces",
                rr.Arrows3D(origins=feet, vectors=planned[i] * FORCE_ARROW_SCALE, colors=[[230, 120, 30]]),
            )
        if i < len(run.contact_forces):
            points = np.where(np.isnan(run.contact_points[i]), feet, run.contact_points[i])
            recording.log(
                "world/contact_forces",
                rr.Arrows3D(origins=points, vectors=run.contact_forces[i] * FORCE_ARROW_SCALE, colors=[[40, 180, 80]]),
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
