"""What a run shows in rerun at one instant (the body's pose, the feet, the
MPC's forces and the contact forces), for the recording written after a run
(diagrams.recording) and the live stream (diagrams.rerun_stream)."""

from __future__ import annotations

import numpy as np
import rerun as rr

from cheetah3.robot.leg_kinematics import LegKinematics
from cheetah3.robot.robot_description import LEG_NAMES, RobotDescription
from cheetah3.robot.robot_state import RobotState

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
