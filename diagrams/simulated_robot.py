"""The simulated robot on Drake: a discrete MultibodyPlant of the robot on
its terrain, the ground-truth robot-state output in the canonical layout,
and the index maps between Drake's ordering and the canonical one; placing
the robot standing and the debris; Drake's EnginePlant (DrakePlant, for the
simulated world of diagrams.simulated_world); the fall criterion.
"""

from __future__ import annotations

import dataclasses

import numpy as np
from pydrake.geometry import MeshcatVisualizer, ProximityProperties, RoleAssign, SceneGraphConfig
from pydrake.math import RigidTransform
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import AddMultibodyPlant, CoulombFriction, MultibodyPlantConfig
from pydrake.multibody.tree import SpatialInertia, UnitInertia
from pydrake.systems.primitives import MatrixGain

from cheetah3.diagrams.contact_logger import FootContacts
from cheetah3.diagrams.physics_engines import EnginePlant, RobotStart
from cheetah3.diagrams.scenario import DEFAULT_CONTACT_APPROXIMATION
from cheetah3.diagrams.terrain import Terrain, add_terrain, debris_poses
from cheetah3.robot.canonical_urdf import add_robot_model
from cheetah3.robot.robot_description import FOOT_FRAME_NAMES, JOINT_NAMES, NUM_JOINTS, RobotDescription
from cheetah3.robot.robot_state import RobotState
from cheetah3.world.simulated_sensors import SimulatedImu

# the body origin below this part of the robot's standing height means it
# has fallen (0.25 m on the Cheetah 3)
FALL_HEIGHT_FRACTION = 0.55
FALL_TILT = 1.0  # rad: roll or pitch beyond this means the robot has fallen


def state_permutation(plant, model) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Index in the robot model instance's state of each canonical
    robot-state entry; Drake (whole-plant) position and actuation index of
    each canonical joint."""
    body = plant.GetBodyByName("body", model)
    joints = [plant.GetJointByName(name, model) for name in JOINT_NAMES]
    q_index = np.array([joint.position_start() for joint in joints])
    v_index = np.array([joint.velocity_start() for joint in joints])
    base_q = body.floating_positions_start()
    base_v = body.floating_velocities_start_in_v()
    # whole-plant index -> index within the model instance's own vectors
    plant_q = plant.GetPositionsFromArray(model, np.arange(plant.num_positions(), dtype=float))
    plant_v = plant.GetVelocitiesFromArray(model, np.arange(plant.num_velocities(), dtype=float))
    model_q = {int(g): i for i, g in enumerate(plant_q)}
    model_v = {int(g): i for i, g in enumerate(plant_v)}
    nq = plant.num_positions(model)
    position_rows = [model_q[g] for g in [*range(base_q, base_q + 7), *q_index]]
    velocity_rows = [nq + model_v[g] for g in [*range(base_v, base_v + 6), *v_index]]
    rows = np.array(position_rows + velocity_rows)
    actuation = np.array([plant.GetJointActuatorByName(f"{name}_motor", model).input_start() for name in JOINT_NAMES])
    return rows, q_index, actuation


def permutation_matrix(rows: np.ndarray, columns: int) -> np.ndarray:
    """The (len(rows), columns) matrix that picks entry rows[i] into row i."""
    matrix = np.zeros((len(rows), columns))
    matrix[np.arange(len(rows)), rows] = 1.0
    return matrix


def _set_robot_friction(plant, scene_graph, model, friction: float) -> None:
    """Gives every robot collision geometry the terrain's friction, so that
    the combined coefficient at a foot is exactly terrain.friction."""
    inspector = scene_graph.model_inspector()
    for body_index in plant.GetBodyIndices(model):
        for geometry in plant.GetCollisionGeometriesForBody(plant.get_body(body_index)):
            properties = ProximityProperties(inspector.GetProximityProperties(geometry))
            properties.UpdateProperty("material", "coulomb_friction", CoulombFriction(friction, friction))
            scene_graph.AssignRole(plant.get_source_id(), geometry, properties, RoleAssign.kReplace)


@dataclasses.dataclass
class RobotOnTerrain:
    """The plant with the robot on its terrain, and the index maps between
    Drake's ordering and the canonical one."""

    plant: object
    scene_graph: object
    model: object
    body: object
    drake_positions: np.ndarray
    actuation_rows: np.ndarray
    ground_truth: object  # MatrixGain: plant state -> canonical robot state (37)
    terrain: Terrain = dataclasses.field(default_factory=Terrain)
    debris: list = dataclasses.field(default_factory=list)  # the debris bodies


def add_robot_on_terrain(
    builder,
    description: RobotDescription,
    time_step: float,
    terrain: Terrain | None = None,
    payload=None,
    contact_approximation: str = DEFAULT_CONTACT_APPROXIMATION,
):
    """Adds a discrete MultibodyPlant (point contact, the given discrete
    contact approximation, see CONTACT_APPROXIMATIONS) with the terrain
    (default: flat ground) and the robot (plus an optional welded payload),
    and the ground-truth robot-state output; returns a RobotOnTerrain."""
    terrain = Terrain() if terrain is None else terrain
    plant_config = MultibodyPlantConfig(
        time_step=time_step, discrete_contact_approximation=contact_approximation, contact_model="point"
    )
    # point contact only: no hydroelastic or deformable representation (a
    # default resolution hint would ask for one, and Drake warns that a
    # half-space ground has none for deformable contact)
    scene_graph_config = SceneGraphConfig()
    scene_graph_config.default_proximity_properties.resolution_hint = None
    plant, scene_graph = AddMultibodyPlant(plant_config, scene_graph_config, builder)
    (model,) = add_robot_model(Parser(plant), description.urdf_path)
    debris = add_terrain(plant, terrain)
    body = plant.GetBodyByName("body", model)
    if payload is not None:
        extra = plant.AddRigidBody(
            "payload", model, SpatialInertia(payload.mass, np.zeros(3), UnitInertia.SolidSphere(0.05))
        )
        plant.WeldFrames(body.body_frame(), extra.body_frame(), RigidTransform(payload.position))
    plant.Finalize()
    _set_robot_friction(plant, scene_graph, model, terrain.friction)
    state_rows, drake_positions, actuation_rows = state_permutation(plant, model)
    ground_truth = builder.AddNamedSystem(
        "ground_truth_state", MatrixGain(permutation_matrix(state_rows, plant.num_multibody_states(model)))
    )
    builder.Connect(plant.get_state_output_port(model), ground_truth.get_input_port())
    return RobotOnTerrain(
        plant, scene_graph, model, body, drake_positions, actuation_rows, ground_truth, terrain, debris
    )


def place_debris(plant, debris: list, terrain: Terrain, context) -> None:
    """Puts each debris body at its seeded random pose on the terrain."""
    plant_context = plant.GetMyMutableContextFromRoot(context)
    for body, pose in zip(debris, debris_poses(terrain)):
        plant.SetFreeBodyPose(plant_context, body, pose)


def place_standing(plant, body, drake_positions, description: RobotDescription, context, height: float) -> None:
    """Puts the robot at rest, standing at `height` on flat ground, in the
    plant's part of the root `context`."""
    place_robot(plant, body, drake_positions, context, height, description.standing_joint_positions(height))


def place_robot(plant, body, drake_positions, context, height: float, joint_positions: np.ndarray) -> None:
    """Puts the robot at rest, level, its body origin `height` above the
    origin and its joints (canonical order) at `joint_positions`, in the
    plant's part of the root `context`."""
    plant_context = plant.GetMyMutableContextFromRoot(context)
    plant.SetFreeBodyPose(plant_context, body, RigidTransform([0.0, 0.0, height]))
    positions = plant.GetPositions(plant_context)
    positions[drake_positions] = joint_positions
    plant.SetPositions(plant_context, positions)


class DrakePlant(EnginePlant):
    """The robot on its terrain on Drake (add_robot_on_terrain, with the
    scenario's discrete contact approximation), for the simulated world
    (see EnginePlant): the joint torques into the plant's actuation
    (joint_torques_to_actuation), the feet's contacts from its contact
    results (FootContacts), SceneGraph's query_object exported for the live
    view. `robot`: the plant and its handles."""

    def __init__(self, robot: RobotOnTerrain, to_actuation, pushes: bool, foot_contacts):
        plant = robot.plant
        super().__init__(
            plant,
            robot.ground_truth.get_output_port(),
            to_actuation.get_input_port(),
            plant.get_applied_spatial_force_input_port() if pushes else None,
            robot.body.index(),
            foot_contacts,
        )
        self.robot = robot
        self._rows = state_permutation(plant, robot.model)[0]  # of each robot-state entry in the model's state

    @classmethod
    def add_to(cls, builder, scenario, description, start, payload, pushes) -> DrakePlant:
        robot = add_robot_on_terrain(
            builder, description, scenario.plant_time_step, scenario.terrain, payload, scenario.contact_approximation
        )
        plant = robot.plant
        to_actuation = builder.AddNamedSystem(
            "joint_torques_to_actuation", MatrixGain(permutation_matrix(robot.actuation_rows, NUM_JOINTS).T)
        )
        builder.Connect(to_actuation.get_output_port(), plant.get_actuation_input_port(robot.model))
        feet = [plant.GetBodyByName(name, robot.model).index() for name in FOOT_FRAME_NAMES]
        contacts = builder.AddNamedSystem("foot_contacts", FootContacts(feet))
        builder.Connect(plant.get_contact_results_output_port(), contacts.get_input_port())
        builder.ExportOutput(robot.scene_graph.get_query_output_port(), "query_object")
        start_by_default(robot, start)
        return cls(robot, to_actuation, pushes, contacts.get_output_port())

    def add_imu(self, builder, config) -> SimulatedImu:
        plant = self.robot.plant
        imu = builder.AddNamedSystem("imu", SimulatedImu(config, self.robot.body))
        builder.Connect(plant.get_body_poses_output_port(), imu.GetInputPort("body_poses"))
        builder.Connect(plant.get_body_spatial_velocities_output_port(), imu.GetInputPort("body_spatial_velocities"))
        builder.Connect(
            plant.get_body_spatial_accelerations_output_port(), imu.GetInputPort("body_spatial_accelerations")
        )
        return imu

    def add_live_view(self, builder, world_system, description, meshcat, terrain) -> None:
        """The plant's geometry: the robot, the terrain's blocks and the debris."""
        MeshcatVisualizer.AddToBuilder(builder, world_system.GetOutputPort("query_object"), meshcat)

    def robot_state(self, root_context) -> np.ndarray:
        plant, model = self.robot.plant, self.robot.model
        return plant.GetPositionsAndVelocities(plant.GetMyContextFromRoot(root_context), model)[self._rows]

    def set_robot_state(self, root_context, robot_state: np.ndarray) -> None:
        plant, model = self.robot.plant, self.robot.model
        model_state = np.zeros(len(self._rows))
        model_state[self._rows] = robot_state
        plant.SetPositionsAndVelocities(plant.GetMyMutableContextFromRoot(root_context), model, model_state)


def start_by_default(robot: RobotOnTerrain, start: RobotStart) -> None:
    """Makes the plant's default state the start: the robot at rest at
    `start`, and the debris at its seeded places. Every context of a
    diagram holding it then starts there, whatever made it
    (CreateDefaultContext, SetRandomContext, Drake's RandomSimulation and
    MonteCarloSimulation)."""
    plant = robot.plant
    context = plant.CreateDefaultContext()
    place_robot(plant, robot.body, robot.drake_positions, context, start.height, start.joint_positions)
    place_debris(plant, robot.debris, robot.terrain, context)
    plant.SetDefaultPositions(plant.GetPositions(context))


def has_fallen(robot_state: np.ndarray, standing_height: float) -> bool:
    """Fall criterion: body origin below FALL_HEIGHT_FRACTION of the
    robot's `standing_height` (m) or tilted past FALL_TILT."""
    if not np.all(np.isfinite(robot_state)):
        return True
    robot = RobotState.from_vector(robot_state)
    low = robot.position[2] < FALL_HEIGHT_FRACTION * standing_height
    return bool(low or np.any(np.abs(robot.rpy[:2]) > FALL_TILT))


__all__ = [
    "DrakePlant",
    "RobotOnTerrain",
    "add_robot_on_terrain",
    "permutation_matrix",
    "place_standing",
    "place_robot",
    "place_debris",
    "start_by_default",
    "has_fallen",
    "FALL_HEIGHT_FRACTION",
    "FALL_TILT",
]
