"""The live view: the robot in Drake's Meshcat as it runs, with the MPC's
planned footholds and ground-reaction forces drawn, the camera following
the body, and the run recorded for a replay.

In simulation on Drake's plant (and in the emulator) Drake's
MeshcatVisualizer draws the plant's own geometry, the terrain's blocks
included; draw_ground draws the ground under them (collision geometry
only in the simulation, which no visualiser draws). Where
there is no MultibodyPlant to draw (MuJoCo's world; a robot, drawn from its
estimated state) the robot is drawn through a MultibodyPlant of the same
model kept for its geometry alone (MultibodyPositionToGeometryPose), with
the terrain's blocks beside it (EstimatedRobotView). PlanDrawer draws the
footholds of the plan in force (spheres) and the forces of the current MPC
step (a line from each foot, FORCE_SCALE metres per newton), FRAME_RATE
times a second of simulated time. CameraFollower points the camera at the
body, low-pass filtered.

Replay: build_diagram starts Meshcat's recording (start_replay); every
SetTransform carries the simulated time, so the published recording
(publish_replay) can be scrubbed in the page after the run, and
replay_html is a self-contained page of it (Meshcat's StaticHtml, with the
camera following the body as it plays).
"""

from __future__ import annotations

import dataclasses
import math
import time
from pathlib import Path

import numpy as np
from pydrake.geometry import Box, Meshcat, MeshcatParams, MeshcatVisualizer, Rgba, SceneGraph, Sphere
from pydrake.math import RigidTransform
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import MultibodyPlant
from pydrake.systems.framework import LeafSystem
from pydrake.systems.primitives import MatrixGain
from pydrake.systems.rendering import MultibodyPositionToGeometryPose

from cheetah3.diagrams.simulated_robot import permutation_matrix, state_permutation
from cheetah3.diagrams.terrain import Debris, Terrain, add_terrain, ground_base_height
from cheetah3.robot.leg_kinematics import LegKinematics
from cheetah3.robot.robot_description import LEG_NAMES, NUM_LEGS, RobotDescription
from cheetah3.robot.robot_state import ROBOT_STATE_SIZE, RobotState
from cheetah3.signals import MpcPlanVector
from cheetah3.witness_functions import WithoutWitnessFunctions

FORCE_SCALE = 1.0 / 500.0  # m of line per N
FRAME_RATE = 30.0  # drawings per simulated second
PLAN_PATH = "/plan"
FOOTHOLD_COLOUR = Rgba(0.2, 0.4, 1.0, 0.8)
FORCE_COLOUR = Rgba(0.9, 0.45, 0.1, 1.0)
CAMERA_TIME_CONSTANT = 0.3  # s: the low-pass filter between the body's position and the camera's target
# where the camera stands from its target, in body lengths (world frame: behind, to the right, above)
CAMERA_OFFSET = np.array([-1.0, -2.2, 1.0])
CAMERA_TARGET_PATH = "/camera_target"  # a frame at the camera's target, recorded for the replay
GROUND_PATH = "/terrain/ground"
GROUND_SIZE = 60.0  # m: the side of the ground drawn
GROUND_COLOUR = Rgba(0.93, 0.93, 0.9, 1.0)


def start_meshcat(host: str = "localhost", port: int | None = None) -> Meshcat:
    """A Meshcat server on `host` (localhost: this machine only; "*" for a
    laptop to watch a robot's computer)."""
    params = MeshcatParams()
    params.host = host
    params.port = port
    return Meshcat(params)


class PlanDrawer(WithoutWitnessFunctions, LeafSystem):
    """Input ports:
      robot_state (RobotStateVector): where the robot is (ground truth, or
        the estimate).
      plan (MpcPlanVector of the horizon k): its footholds, world frame (m).
      foot_forces (12): the current MPC step's forces on the feet (N, world).
    Draws them into `meshcat` under PLAN_PATH every 1 / FRAME_RATE s."""

    def __init__(self, description: RobotDescription, meshcat: Meshcat, horizon: int):
        super().__init__()
        self._meshcat = meshcat
        self._kinematics = LegKinematics(description)
        self._robot_state = self.DeclareVectorInputPort("robot_state", ROBOT_STATE_SIZE)
        self._plan = self.DeclareVectorInputPort("plan", MpcPlanVector.size(horizon))
        self._foot_forces = self.DeclareVectorInputPort("foot_forces", 3 * NUM_LEGS)
        for leg in LEG_NAMES:
            meshcat.SetObject(f"{PLAN_PATH}/footholds/{leg}", Sphere(1.5 * description.foot_radius), FOOTHOLD_COLOUR)
        self.DeclarePeriodicPublishEvent(1.0 / FRAME_RATE, 0.0, self._draw)
        self.DeclareForcedPublishEvent(self._draw)  # a redraw on demand

    def _draw(self, context):
        robot = RobotState.from_vector(self._robot_state.Eval(context))
        footholds = MpcPlanVector(self._plan.Eval(context)).footholds().reshape(NUM_LEGS, 3)
        forces = self._foot_forces.Eval(context).reshape(NUM_LEGS, 3)
        feet = robot.position + self._kinematics.foot_positions(robot.joint_positions) @ robot.rotation.T
        for leg, name in enumerate(LEG_NAMES):
            if np.all(np.isfinite(footholds[leg])):
                self._meshcat.SetTransform(
                    f"{PLAN_PATH}/footholds/{name}", RigidTransform(footholds[leg]), context.get_time()
                )
            line = np.column_stack([feet[leg], feet[leg] + FORCE_SCALE * forces[leg]])
            if np.all(np.isfinite(line)):
                self._meshcat.SetLine(f"{PLAN_PATH}/forces/{name}", line, 4.0, FORCE_COLOUR)


class CameraFollower(WithoutWitnessFunctions, LeafSystem):
    """Input port:
      robot_state (RobotStateVector): the body to follow (its position, m).
    State: the camera's target (3, m, world), the body's position low-pass
    filtered (time constant CAMERA_TIME_CONSTANT), so that the view does not
    jitter with the trot's bob and sway; it starts at the body. Every
    1 / FRAME_RATE s it places Meshcat's camera CAMERA_OFFSET body lengths
    from the target, looking at it, and the frame CAMERA_TARGET_PATH at the
    target (recorded, for the replay's camera)."""

    def __init__(self, description: RobotDescription, meshcat: Meshcat):
        super().__init__()
        self._meshcat = meshcat
        self._offset = CAMERA_OFFSET * description.body_size[0]
        self._robot_state = self.DeclareVectorInputPort("robot_state", ROBOT_STATE_SIZE)
        self._target = self.DeclareDiscreteState(3)
        period = 1.0 / FRAME_RATE
        self._gain = 1.0 - math.exp(-period / CAMERA_TIME_CONSTANT)
        self.DeclareInitializationDiscreteUpdateEvent(self._start)
        self.DeclarePeriodicDiscreteUpdateEvent(period, 0.0, self._filter)
        self.DeclarePeriodicPublishEvent(period, 0.0, self._place_camera)
        self.DeclareForcedPublishEvent(self._place_camera)

    def _body_position(self, context) -> np.ndarray:
        return RobotState.from_vector(self._robot_state.Eval(context)).position

    def _start(self, context, discrete_state):
        discrete_state.set_value(self._target, self._body_position(context))

    def _filter(self, context, discrete_state):
        target = context.get_discrete_state(self._target).get_value()
        body = self._body_position(context)
        if np.all(np.isfinite(body)):
            discrete_state.set_value(self._target, target + self._gain * (body - target))

    def _place_camera(self, context):
        target = context.get_discrete_state(self._target).get_value().copy()
        if not np.all(np.isfinite(target)):
            return
        self._meshcat.SetCameraPose(target + self._offset, target)
        self._meshcat.SetTransform(CAMERA_TARGET_PATH, RigidTransform(target), context.get_time())


def draw_ground(meshcat: Meshcat, terrain: Terrain) -> None:
    """The ground under the terrain's blocks, at its height, as a slab
    GROUND_SIZE across (its top a millimetre below, under Meshcat's grid):
    the simulation's ground (a half-space, or under blocks a slab) is
    collision geometry only, which no visualiser draws."""
    top = ground_base_height(terrain) - 1e-3
    meshcat.SetObject(GROUND_PATH, Box(GROUND_SIZE, GROUND_SIZE, 0.1), GROUND_COLOUR)
    meshcat.SetTransform(GROUND_PATH, RigidTransform([0.0, 0.0, top - 0.05]))


def add_camera_follower(builder, description: RobotDescription, meshcat: Meshcat, robot_state_port) -> CameraFollower:
    """A CameraFollower of the body on `robot_state_port`."""
    follower = builder.AddNamedSystem("camera_follower", CameraFollower(description, meshcat))
    builder.Connect(robot_state_port, follower.get_input_port())
    return follower


class EstimatedRobotView:
    """The robot drawn from a robot-state port (the estimate, on hardware;
    MuJoCo's ground truth): a geometry-only plant of the model, its
    positions taken from the state, into its own SceneGraph, drawn by a
    MeshcatVisualizer; with `terrain`, its static blocks too (under the same
    names as on Drake's plant; the loose debris is not drawn)."""

    def __init__(
        self, builder, description: RobotDescription, robot_state_port, meshcat: Meshcat, terrain: Terrain | None = None
    ):
        self.scene_graph = builder.AddNamedSystem("view_scene_graph", SceneGraph())
        # not in the diagram: it only lends its geometry and kinematics (no
        # state of its own to advance)
        self.plant = MultibodyPlant(0.0)
        self.plant.RegisterAsSourceForSceneGraph(self.scene_graph)
        (model,) = Parser(self.plant).AddModels(str(description.urdf_path))
        if terrain is not None:
            add_terrain(self.plant, dataclasses.replace(terrain, debris=Debris(count=0)))
        self.plant.Finalize()
        rows, _, _ = state_permutation(self.plant, model)
        nq = self.plant.num_positions()
        # canonical position entry i is the plant's position rows[i]: q = P^T x[:nq]
        to_q = np.zeros((nq, ROBOT_STATE_SIZE))
        to_q[:, :nq] = permutation_matrix(rows[:nq], nq).T
        to_positions = builder.AddNamedSystem("view_positions", MatrixGain(to_q))
        to_pose = builder.AddNamedSystem("view_poses", MultibodyPositionToGeometryPose(self.plant))
        builder.Connect(robot_state_port, to_positions.get_input_port())
        builder.Connect(to_positions.get_output_port(), to_pose.get_input_port())
        builder.Connect(to_pose.get_output_port(), self.scene_graph.get_source_pose_port(self.plant.get_source_id()))
        MeshcatVisualizer.AddToBuilder(builder, self.scene_graph, meshcat)


def add_plan_drawer(
    builder, description: RobotDescription, meshcat: Meshcat, robot_state_port, control, horizon: int
) -> None:
    """A PlanDrawer fed by the controller sub-diagram `control` (its MPC's
    horizon `horizon`)."""
    drawer = builder.AddNamedSystem("plan_drawer", PlanDrawer(description, meshcat, horizon))
    builder.Connect(robot_state_port, drawer.GetInputPort("robot_state"))
    builder.Connect(control.GetOutputPort("plan"), drawer.GetInputPort("plan"))
    builder.Connect(control.GetOutputPort("foot_forces"), drawer.GetInputPort("foot_forces"))


def start_replay(meshcat: Meshcat) -> None:
    """Starts recording what is drawn in `meshcat` (FRAME_RATE frames a
    second of simulated time), drawing it live as well."""
    meshcat.StartRecording(FRAME_RATE, True)


# Played in the replay page: the camera's target (and the camera with it,
# keeping the viewer's own orbit and zoom) follows the recorded frame
# CAMERA_TARGET_PATH, which Meshcat's recording cannot do for the camera. It
# starts CameraFollower's offset from the target; the page's own camera
# position (the live camera's at the end, whose target the page does not
# keep) is set aside. three.js's world is y-up: Drake's (x, y, z) is its
# (x, z, -y).
_FOLLOW_SCRIPT = """<script>
(() => {
  const set_property = viewer.set_property.bind(viewer);
  viewer.set_property = (path, property, value) => {
    if (!(path.join("/") === "Cameras/default/rotated/<object>" && property === "position")) {
      set_property(path, property, value);
    }
  };
  let offset = null;
  function follow() {
    const target = viewer.controls.target.clone();
    viewer.scene_tree.find(%(path)s).object.getWorldPosition(target);
    const first = offset === null;
    if (first) {
      offset = target.clone().set(%(x)r, %(y)r, %(z)r);
    } else {
      offset = viewer.camera.position.clone().sub(viewer.controls.target);
    }
    if (first || !target.equals(viewer.controls.target)) {
      viewer.controls.target.copy(target);
      viewer.camera.position.copy(target).add(offset);
      viewer.set_dirty();
    }
    requestAnimationFrame(follow);
  }
  follow();
})();
</script>
"""


def replay_html(meshcat: Meshcat, description: RobotDescription) -> str:
    """A self-contained page of what `meshcat` holds and its published
    recording (Meshcat's StaticHtml), the camera following the body of
    `description`'s robot as the replay plays."""
    html = meshcat.StaticHtml()
    x, y, z = CAMERA_OFFSET * description.body_size[0]
    path = str([part for part in CAMERA_TARGET_PATH.split("/") if part]).replace("'", '"')
    script = _FOLLOW_SCRIPT % {"path": path, "x": float(x), "y": float(z), "z": float(-y)}
    return html.replace("</body>", script + "</body>", 1)


def publish_replay(meshcat: Meshcat, description: RobotDescription, path: Path | None = None) -> str:
    """Publishes the run recorded in `meshcat` (start_replay) to its page,
    where it can be played and scrubbed; writes the self-contained replay
    page (replay_html) to `path` if given. Returns the page's HTML."""
    meshcat.StopRecording()
    meshcat.PublishRecording()
    html = replay_html(meshcat, description)
    if path is not None:
        Path(path).write_text(html)
    return html


def serve_until_interrupted(meshcat: Meshcat, message: str = "", poll: float = 0.5) -> None:
    """Keeps `meshcat` serving its page until Ctrl-C (KeyboardInterrupt,
    taken here), saying `message` on stdout once it is ready for it."""
    try:
        if message:
            print(message, flush=True)
        while True:
            time.sleep(poll)
    except KeyboardInterrupt:
        pass


__all__ = [
    "start_meshcat",
    "start_replay",
    "publish_replay",
    "replay_html",
    "serve_until_interrupted",
    "PlanDrawer",
    "CameraFollower",
    "EstimatedRobotView",
    "add_plan_drawer",
    "add_camera_follower",
    "draw_ground",
    "FORCE_SCALE",
    "PLAN_PATH",
    "CAMERA_TARGET_PATH",
]
