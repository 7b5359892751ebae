"""The simulation Diagram: a discrete MultibodyPlant of the Cheetah 3 on its
terrain, the controller sub-diagram fed with ground-truth state, and loggers.
"""

from __future__ import annotations

import dataclasses
import time
from collections.abc import Callable

import numpy as np
from pydrake.common import RandomGenerator
from pydrake.geometry import ProximityProperties, RoleAssign, SceneGraphConfig
from pydrake.math import RigidTransform
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import AddMultibodyPlant, CoulombFriction, MultibodyPlantConfig
from pydrake.multibody.tree import SpatialInertia, UnitInertia
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import LogVectorOutput, MatrixGain

from cheetah3.robot.robot_description import FOOT_FRAME_NAMES, JOINT_NAMES, NUM_JOINTS, RobotDescription
from cheetah3.robot.robot_state import ROBOT_STATE_SIZE, RobotState
from cheetah3.systems.actuators import Actuators
from cheetah3.systems.body_wrench_schedule import BodyWrench, BodyWrenchSchedule
from cheetah3.systems.operator_command import OperatorCommandSource
from cheetah3.systems.simulated_sensors import JointEncoders, SimulatedImu
from cheetah3.systems.state_estimator import StateEstimator
from diagrams.contact_logger import FootContactLogger
from diagrams.controller import LocomotionController, make_locomotion_controller
from diagrams.scenario import DEFAULT_CONTACT_APPROXIMATION, Scenario
from diagrams.terrain import Terrain, add_terrain, debris_poses

LOGGED_SIGNALS = (
    "command",
    "scheduled_contact",
    "foot_forces",
    "footholds",
    "swing_targets",
    "joint_torques",
    "contact",
    "ground_plane",
)
FALL_HEIGHT = 0.25  # m: body origin below this means the robot has fallen
FALL_TILT = 1.0  # rad: roll or pitch beyond this means the robot has fallen


@dataclasses.dataclass
class SimulationDiagram:
    """The built diagram and the handles a run needs."""

    scenario: Scenario
    description: RobotDescription
    diagram: object
    plant: object
    controller: LocomotionController
    state_logger: object
    signal_loggers: dict
    contact_logger: FootContactLogger
    drake_positions: np.ndarray
    body: object
    estimate_logger: object = None
    debris: list = dataclasses.field(default_factory=list)


def _state_permutation(plant, model) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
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
    plant, scene_graph = AddMultibodyPlant(plant_config, SceneGraphConfig(), builder)
    (model,) = Parser(plant).AddModels(str(description.urdf_path))
    debris = add_terrain(plant, terrain)
    body = plant.GetBodyByName("body", model)
    if payload is not None:
        extra = plant.AddRigidBody(
            "payload", model, SpatialInertia(payload.mass, np.zeros(3), UnitInertia.SolidSphere(0.05))
        )
        plant.WeldFrames(body.body_frame(), extra.body_frame(), RigidTransform(payload.position))
    plant.Finalize()
    _set_robot_friction(plant, scene_graph, model, terrain.friction)
    state_rows, drake_positions, actuation_rows = _state_permutation(plant, model)
    ground_truth = builder.AddNamedSystem(
        "ground_truth_state", MatrixGain(permutation_matrix(state_rows, plant.num_multibody_states(model)))
    )
    builder.Connect(plant.get_state_output_port(model), ground_truth.get_input_port())
    return RobotOnTerrain(
        plant, scene_graph, model, body, drake_positions, actuation_rows, ground_truth, terrain, debris
    )


def build_simulation(scenario: Scenario) -> SimulationDiagram:
    """Assembles plant, terrain, controller and loggers for `scenario`."""
    description = RobotDescription.from_urdf(scenario.robot_model_path)
    builder = DiagramBuilder()
    payload = scenario.payload if scenario.payload is not None and scenario.payload.mass > 0 else None
    robot = add_robot_on_terrain(
        builder, description, scenario.plant_time_step, scenario.terrain, payload, scenario.contact_approximation
    )
    plant, body, drake_positions, ground_truth = robot.plant, robot.body, robot.drake_positions, robot.ground_truth
    actuation_rows, model = robot.actuation_rows, robot.model

    operator = OperatorCommandSource(
        scenario.commands, scenario.command_limits, initial_body_height=scenario.initial_body_height
    )
    controller = make_locomotion_controller(description, scenario.controller, operator, scenario.actuators)
    control = builder.AddNamedSystem("controller", controller.diagram)
    estimator = None
    if scenario.state_source == "estimator":
        imu = builder.AddNamedSystem("imu", SimulatedImu(scenario.sensors.imu, body))
        encoders = builder.AddNamedSystem("joint_encoders", JointEncoders(scenario.sensors.encoders))
        builder.Connect(plant.get_body_poses_output_port(), imu.GetInputPort("body_poses"))
        builder.Connect(plant.get_body_spatial_velocities_output_port(), imu.GetInputPort("body_spatial_velocities"))
        builder.Connect(
            plant.get_body_spatial_accelerations_output_port(), imu.GetInputPort("body_spatial_accelerations")
        )
        estimator = builder.AddNamedSystem(
            "state_estimator",
            StateEstimator(description, scenario.controller.leg_control_period, scenario.controller.estimator),
        )
        builder.Connect(ground_truth.get_output_port(), imu.GetInputPort("robot_state"))
        builder.Connect(ground_truth.get_output_port(), encoders.get_input_port())
        builder.Connect(imu.get_output_port(), estimator.GetInputPort("imu"))
        builder.Connect(encoders.get_output_port(), estimator.GetInputPort("joint_encoders"))
        builder.Connect(control.GetOutputPort("leg_state"), estimator.GetInputPort("leg_state"))
        builder.Connect(estimator.get_output_port(), control.GetInputPort("robot_state"))
    else:
        builder.Connect(ground_truth.get_output_port(), control.GetInputPort("robot_state"))
    actuators = builder.AddNamedSystem("actuators", Actuators(scenario.actuators))
    builder.Connect(control.GetOutputPort("joint_torques"), actuators.GetInputPort("commanded_torques"))
    builder.Connect(ground_truth.get_output_port(), actuators.GetInputPort("robot_state"))
    to_actuation = builder.AddNamedSystem(
        "joint_torques_to_actuation", MatrixGain(permutation_matrix(actuation_rows, NUM_JOINTS).T)
    )
    builder.Connect(actuators.GetOutputPort("joint_torques"), to_actuation.get_input_port())
    builder.Connect(actuators.GetOutputPort("joint_torques"), control.GetInputPort("measured_torques"))
    builder.Connect(to_actuation.get_output_port(), plant.get_actuation_input_port(model))

    if scenario.disturbances:
        wrenches = [
            BodyWrench(d.time, d.duration, np.array(d.force), np.array(d.torque)) for d in scenario.disturbances
        ]
        kicker = builder.AddNamedSystem("disturbances", BodyWrenchSchedule(body.index(), wrenches))
        builder.Connect(kicker.get_output_port(), plant.get_applied_spatial_force_input_port())

    period = scenario.log_period
    state_logger = LogVectorOutput(ground_truth.get_output_port(), builder, period)
    estimate_logger = None if estimator is None else LogVectorOutput(estimator.get_output_port(), builder, period)
    signal_loggers = {name: LogVectorOutput(control.GetOutputPort(name), builder, period) for name in LOGGED_SIGNALS}
    feet = [plant.GetBodyByName(name, model).index() for name in FOOT_FRAME_NAMES]
    contact_logger = builder.AddNamedSystem(
        "foot_contact_logger", FootContactLogger(feet, period, int(np.ceil(scenario.duration / period)) + 2)
    )
    builder.Connect(plant.get_contact_results_output_port(), contact_logger.get_input_port())

    diagram = builder.Build()
    diagram.set_name("cheetah3_simulation")
    return SimulationDiagram(
        scenario,
        description,
        diagram,
        plant,
        controller,
        state_logger,
        signal_loggers,
        contact_logger,
        drake_positions,
        body,
        estimate_logger,
        robot.debris,
    )


def set_initial_state(simulation: SimulationDiagram, context) -> None:
    """The run's random state from its seed (the sensors' noise), the robot
    at rest, standing at the initial height on the ground at the origin, the
    debris at its seeded random places, and the IMU holding its first
    measurement."""
    scenario = simulation.scenario
    simulation.diagram.SetRandomContext(context, RandomGenerator(scenario.sensors.seed))
    height = scenario.initial_body_height or scenario.commands[0].commanded_body_height()
    place_standing(
        simulation.plant, simulation.body, simulation.drake_positions, simulation.description, context, height
    )
    place_debris(simulation.plant, simulation.debris, scenario.terrain, context)
    if scenario.state_source == "estimator":
        simulation.diagram.GetSubsystemByName("imu").latch(context)


def place_debris(plant, debris: list, terrain: Terrain, context) -> None:
    """Puts each debris body at its seeded random pose on the terrain."""
    plant_context = plant.GetMyMutableContextFromRoot(context)
    for body, pose in zip(debris, debris_poses(terrain)):
        plant.SetFreeBodyPose(plant_context, body, pose)


def place_standing(plant, body, drake_positions, description: RobotDescription, context, height: float) -> None:
    """Puts the robot at rest, standing at `height` on flat ground, in the
    plant's part of the root `context`."""
    plant_context = plant.GetMyMutableContextFromRoot(context)
    plant.SetFreeBodyPose(plant_context, body, RigidTransform([0.0, 0.0, height]))
    positions = plant.GetPositions(plant_context)
    positions[drake_positions] = description.standing_joint_positions(height)
    plant.SetPositions(plant_context, positions)


def has_fallen(robot_state: np.ndarray) -> bool:
    """Fall criterion: body origin below FALL_HEIGHT or tilted past FALL_TILT."""
    if not np.all(np.isfinite(robot_state)):
        return True
    robot = RobotState.from_vector(robot_state)
    return bool(robot.position[2] < FALL_HEIGHT or np.any(np.abs(robot.rpy[:2]) > FALL_TILT))


@dataclasses.dataclass
class SimulationRun:
    """What a run recorded: sample times, robot states (n, 37, canonical
    layout), controller signals by name (n, size), foot contact forces and
    points (n, 4, 3), MPC solve records, fall, wall-clock time, and whether
    the run was interrupted (Ctrl-C) before its end."""

    times: np.ndarray
    robot_states: np.ndarray
    signals: dict
    contact_times: np.ndarray
    contact_forces: np.ndarray
    contact_points: np.ndarray
    mpc_records: list
    fell: bool
    time_of_fall: float | None
    duration: float
    wall_time: float
    interrupted: bool = False


def start_simulation(simulation: SimulationDiagram) -> Simulator:
    """A simulator of the diagram at the scenario's initial state (its seed,
    the robot standing), initialised: the estimator's first estimate and the
    MPC's first plan made."""
    simulator = Simulator(simulation.diagram)
    set_initial_state(simulation, simulator.get_mutable_context())
    simulator.Initialize()
    return simulator


def run_simulation(
    simulation: SimulationDiagram,
    progress: Callable[[float, float], None] | None = None,
    stop_on_fall: bool = True,
) -> SimulationRun:
    """Simulates the scenario's duration (stopping early after a fall) and
    returns the recorded data. `progress(t, duration)` is called as it goes."""
    scenario = simulation.scenario
    simulator = start_simulation(simulation)
    context = simulator.get_mutable_context()
    chunk = min(0.25, scenario.duration)
    ground_truth = simulation.diagram.GetSubsystemByName("ground_truth_state")
    start = time.perf_counter()
    t = 0.0
    fell_at = None
    interrupted = False
    try:
        while t < scenario.duration - 1e-9:
            t = min(t + chunk, scenario.duration)
            simulator.AdvanceTo(t)
            if progress is not None:
                progress(t, scenario.duration)
            state = ground_truth.get_output_port().Eval(ground_truth.GetMyContextFromRoot(context))
            if has_fallen(state):
                fell_at = t
                if stop_on_fall:
                    break
    except KeyboardInterrupt:
        # Ctrl-C: stop here and hand back everything recorded so far.
        interrupted = True
    wall_time = time.perf_counter() - start
    state_log = simulation.state_logger.FindLog(context)
    times = state_log.sample_times()
    states = state_log.data().T.reshape(-1, ROBOT_STATE_SIZE)
    signals = {name: logger.FindLog(context).data().T for name, logger in simulation.signal_loggers.items()}
    if simulation.estimate_logger is not None:
        signals["estimated_state"] = simulation.estimate_logger.FindLog(context).data().T
    time_of_fall = None
    if fell_at is not None:
        fallen = [i for i, x in enumerate(states) if has_fallen(x)]
        time_of_fall = float(times[fallen[0]]) if fallen else fell_at
    contact = simulation.contact_logger
    return SimulationRun(
        times=times,
        robot_states=states,
        signals=signals,
        contact_times=np.array(contact.times),
        contact_forces=contact.forces,
        contact_points=contact.points,
        mpc_records=list(simulation.controller.mpc.records),
        fell=fell_at is not None,
        time_of_fall=time_of_fall,
        duration=float(context.get_time()),
        wall_time=wall_time,
        interrupted=interrupted,
    )
