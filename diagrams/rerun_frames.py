"""What a run shows in rerun, for the recording written after a run
(diagrams.recording) and the live stream (diagrams.rerun_stream): the
static scene (the robot from its URDF, through rerun's URDF support; the
terrain's boxes as diagrams.terrain builds them), the robot's pose at one
instant (the body's transform and every joint's), the feet and the forces
on them, and the blueprint that lays the panels out.

Entity paths (ENTITY_PATHS names each):
  world/<robot>/...: the URDF's geometry (rerun.urdf.UrdfTree), its links
    in transform frames named after them; world/body_pose places the root
    link ("body") in the world, world/joints/<joint> each joint's frame.
  world/terrain/ground, world/terrain/blocks: Boxes3D.
  world/feet (Points3D), world/mpc_forces, world/contact_forces (Arrows3D,
    FORCE_ARROW_SCALE m per N), world/mpc/predicted_path (LineStrips3D) and
    world/mpc/planned_forces (Arrows3D along it).
Time series are on the `sim_time` timeline.
"""

from __future__ import annotations

import numpy as np
import rerun as rr
import rerun.blueprint as rrb
from rerun.urdf import UrdfTree

from cheetah3.diagrams.terrain import Terrain, ground_base_height, terrain_blocks
from cheetah3.robot.leg_kinematics import LegKinematics
from cheetah3.robot.robot_description import JOINT_NAMES, LEG_NAMES, RobotDescription
from cheetah3.robot.robot_state import JOINT_POSITIONS, RobotState

FORCE_ARROW_SCALE = 1.0 / 500.0  # m of arrow per N
TIMELINE = "sim_time"
WORLD = "world"
WORLD_FRAME = "tf#/world"  # the frame of the entity `world`, the 3D view's origin
ROOT_LINK = "body"  # the URDF's root link: its frame is the body's
BODY_POSE = "world/body_pose"
JOINTS = "world/joints"
TERRAIN = "world/terrain"
GROUND_HALF_SIZE = 20.0  # m: half the side of the ground drawn under the run
GROUND_COLOUR = [150, 150, 150]
BLOCK_COLOUR = [140, 128, 115]
MPC_FORCE_COLOUR = [230, 120, 30]
CONTACT_FORCE_COLOUR = [40, 180, 80]
PREDICTED_PATH_COLOUR = [200, 60, 200]

# the time series (diagrams.recording) by panel: path prefix, the panel's title
PANELS = {
    "velocity": "velocity: command against measured (heading frame)",
    "attitude": "roll, pitch (rad) and height (m)",
    "feet": "foot forces (N) and contacts",
    "joint_torques": "joint torques (N m)",
    "joint_angles": "joint angles (rad)",
    "estimate": "estimate against truth",
    "mpc/solve_time_ms": "MPC solve time (ms)",
}


def urdf_tree(description: RobotDescription) -> UrdfTree:
    """The robot's URDF as rerun reads it, its entities under `world`."""
    return UrdfTree.from_file_path(description.urdf_path, entity_path_prefix=WORLD)


def log_static_scene(
    recording: rr.RecordingStream,
    description: RobotDescription,
    terrain: Terrain | None = None,
    center: tuple[float, float] = (0.0, 0.0),
) -> UrdfTree:
    """The robot's URDF (its geometry and fixed transforms) and the terrain
    (the ground GROUND_HALF_SIZE each way of `center`, x and y in m, and
    the terrain's static blocks), once. Returns the URDF's tree (for the
    joints' transforms)."""
    tree = urdf_tree(description)
    tree.log_urdf_to_recording(recording)
    terrain = Terrain() if terrain is None else terrain
    top = ground_base_height(terrain)
    recording.log(
        f"{TERRAIN}/ground",
        rr.Boxes3D(
            centers=[[center[0], center[1], top - 0.005]],
            half_sizes=[[GROUND_HALF_SIZE, GROUND_HALF_SIZE, 0.005]],
            colors=[GROUND_COLOUR],
        ),
        static=True,
    )
    blocks = terrain_blocks(terrain)
    if blocks:
        recording.log(
            f"{TERRAIN}/blocks",
            rr.Boxes3D(
                centers=[block.center for block in blocks],
                half_sizes=[block.size / 2 for block in blocks],
                rotation_axis_angles=[rr.RotationAxisAngle(axis=[0, 1, 0], radians=block.pitch) for block in blocks],
                colors=[BLOCK_COLOUR],
            ),
            static=True,
        )
    return tree


def body_pose(robot_state: np.ndarray) -> rr.Transform3D:
    """The root link's frame in the world's at one instant."""
    w, x, y, z = robot_state[0:4]
    return rr.Transform3D(
        translation=robot_state[4:7],
        quaternion=rr.Quaternion(xyzw=[x, y, z, w]),
        parent_frame=WORLD_FRAME,
        child_frame=ROOT_LINK,
    )


def log_pose(recording: rr.RecordingStream, tree: UrdfTree, robot_state: np.ndarray) -> None:
    """The robot's pose at one instant (at the recording's time): the body's
    transform and every joint's (URDF joints of the canonical names)."""
    robot = RobotState.from_vector(robot_state)
    recording.log(BODY_POSE, body_pose(robot_state))
    for name, angle in zip(JOINT_NAMES, robot.joint_positions):
        recording.log(f"{JOINTS}/{name}", tree.get_joint_by_name(name).compute_transform(float(angle), clamp=False))


def send_poses(recording: rr.RecordingStream, tree: UrdfTree, times: np.ndarray, robot_states: np.ndarray) -> None:
    """The robot's pose at each of `times` (s), as columns: the body's
    transform and every joint's."""
    index = [rr.TimeColumn(TIMELINE, duration=times)]
    w, x, y, z = (robot_states[:, i] for i in range(4))
    recording.send_columns(
        BODY_POSE,
        indexes=index,
        columns=rr.Transform3D.columns(
            translation=robot_states[:, 4:7],
            quaternion=np.column_stack([x, y, z, w]),
            parent_frame=[WORLD_FRAME] * len(times),
            child_frame=[ROOT_LINK] * len(times),
        ),
    )
    for name, angles in zip(JOINT_NAMES, robot_states[:, JOINT_POSITIONS].T):
        columns = tree.get_joint_by_name(name).compute_transform_columns(angles, clamp=False)
        recording.send_columns(f"{JOINTS}/{name}", indexes=index, columns=columns)


def foot_positions(kinematics: LegKinematics, robot_state: np.ndarray) -> np.ndarray:
    """(4, 3) the feet in the world (m)."""
    robot = RobotState.from_vector(robot_state)
    return robot.position + kinematics.foot_positions(robot.joint_positions) @ robot.rotation.T


def log_static_frame_styles(recording: rr.RecordingStream, description: RobotDescription) -> None:
    """The looks of what log_frame draws (sizes, labels, colours), once."""
    feet = rr.Points3D.from_fields(radii=description.foot_radius, labels=list(LEG_NAMES))
    recording.log("world/feet", feet, static=True)
    recording.log("world/mpc_forces", rr.Arrows3D.from_fields(colors=[MPC_FORCE_COLOUR]), static=True)
    recording.log("world/contact_forces", rr.Arrows3D.from_fields(colors=[CONTACT_FORCE_COLOUR]), static=True)
    recording.log("world/mpc/predicted_path", rr.LineStrips3D.from_fields(colors=[PREDICTED_PATH_COLOUR]), static=True)
    recording.log("world/mpc/planned_forces", rr.Arrows3D.from_fields(colors=[PREDICTED_PATH_COLOUR]), static=True)


def log_frame(
    recording: rr.RecordingStream,
    kinematics: LegKinematics,
    description: RobotDescription,
    robot_state: np.ndarray,
    planned_forces: np.ndarray | None = None,
    contact: tuple[np.ndarray, np.ndarray] | None = None,
) -> None:
    """One instant (at the recording's time): the feet, the MPC's forces
    (4, 3) on them, and the contact forces (points, forces) where there are
    any (their looks: log_static_frame_styles)."""
    feet = foot_positions(kinematics, robot_state)
    recording.log("world/feet", rr.Points3D(feet))
    if planned_forces is not None:
        recording.log("world/mpc_forces", rr.Arrows3D(origins=feet, vectors=planned_forces * FORCE_ARROW_SCALE))
    if contact is not None:
        points, forces = contact
        points = np.where(np.isnan(points), feet, points)
        recording.log("world/contact_forces", rr.Arrows3D(origins=points, vectors=forces * FORCE_ARROW_SCALE))


def blueprint() -> rrb.Blueprint:
    """The panels: the 3D view of the world beside the time series of
    PANELS, in tabs."""
    series = [rrb.TimeSeriesView(origin=f"/{path}", name=title) for path, title in PANELS.items()]
    return rrb.Blueprint(
        rrb.Horizontal(
            rrb.Spatial3DView(origin=f"/{WORLD}", name="robot, terrain, feet, forces and the MPC's predicted path"),
            rrb.Vertical(
                rrb.Tabs(*series[:3]),
                rrb.Tabs(*series[3:]),
            ),
            column_shares=[3, 2],
        ),
        rrb.TimePanel(state="collapsed"),
        collapse_panels=False,
    )
