"""The live view: the robot in Drake's Meshcat as it runs, with the MPC's
planned footholds and ground-reaction forces drawn.

In simulation (and in the emulator) Drake's MeshcatVisualizer draws the
plant's own geometry. On hardware there is no plant to draw: the robot is
drawn from its estimated state, through a MultibodyPlant of the same model
kept for its geometry alone (MultibodyPositionToGeometryPose). PlanDrawer
draws the footholds of the plan in force (spheres) and the forces of the
current MPC step (a line from each foot, FORCE_SCALE metres per newton),
FRAME_RATE times a second of simulated time.
"""

from __future__ import annotations

import numpy as np
from cheetah3.diagrams.simulated_robot import permutation_matrix, state_permutation
from pydrake.geometry import Meshcat, MeshcatParams, MeshcatVisualizer, Rgba, SceneGraph, Sphere
from pydrake.math import RigidTransform
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import MultibodyPlant
from pydrake.systems.framework import LeafSystem
from pydrake.systems.primitives import MatrixGain
from pydrake.systems.rendering import MultibodyPositionToGeometryPose

from cheetah3.robot.leg_kinematics import LegKinematics
from cheetah3.robot.robot_description import LEG_NAMES, NUM_LEGS, RobotDescription
from cheetah3.robot.robot_state import ROBOT_STATE_SIZE, RobotState
from cheetah3.signals import MpcPlanVector

FORCE_SCALE = 1.0 / 500.0  # m of line per N
FRAME_RATE = 30.0  # drawings per simulated second
PLAN_PATH = "/plan"
FOOTHOLD_COLOUR = Rgba(0.2, 0.4, 1.0, 0.8)
FORCE_COLOUR = Rgba(0.9, 0.45, 0.1, 1.0)


def start_meshcat(host: str = "localhost", port: int | None = None) -> Meshcat:
    """A Meshcat server on `host` (localhost: this machine only; "*" for a
    laptop to watch a robot's computer)."""
    params = MeshcatParams()
    params.host = host
    params.port = port
    return Meshcat(params)


class PlanDrawer(LeafSystem):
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
                self._meshcat.SetTransform(f"{PLAN_PATH}/footholds/{name}", RigidTransform(footholds[leg]))
            line = np.column_stack([feet[leg], feet[leg] + FORCE_SCALE * forces[leg]])
            if np.all(np.isfinite(line)):
                self._meshcat.SetLine(f"{PLAN_PATH}/forces/{name}", line, 4.0, FORCE_COLOUR)


class EstimatedRobotView:
    """The robot drawn from a robot-state port (the estimate, on hardware):
    a geometry-only plant of the model, its positions taken from the state,
    into its own SceneGraph, drawn by a MeshcatVisualizer."""

    def __init__(self, builder, description: RobotDescription, robot_state_port, meshcat: Meshcat):
        self.scene_graph = builder.AddNamedSystem("view_scene_graph", SceneGraph())
        # not in the diagram: it only lends its geometry and kinematics (no
        # state of its own to advance)
        self.plant = MultibodyPlant(0.0)
        self.plant.RegisterAsSourceForSceneGraph(self.scene_graph)
        (model,) = Parser(self.plant).AddModels(str(description.urdf_path))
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


__all__ = ["start_meshcat", "PlanDrawer", "EstimatedRobotView", "add_plan_drawer", "FORCE_SCALE", "PLAN_PATH"]
