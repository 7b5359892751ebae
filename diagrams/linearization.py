"""The analysis build: the Cheetah 3 standing on flat ground under the
stance controller with the MPC's unconstrained force law, as one discrete
system that Drake's `Linearize` accepts (drake-notes.md, section 4):

* RpyFloatingJoint base (minimal coordinates: 18 positions, 18 velocities),
* SAP contact (its AutoDiff derivatives match finite differences),
* use_sampled_output_ports = False (no abstract state),
* a stateless TemplateSystem controller (one discrete group: the plant's).
"""

import dataclasses

import numpy as np
from pydrake.geometry import HalfSpace, Role
from pydrake.math import RigidTransform
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import AddMultibodyPlant, CoulombFriction, MultibodyPlantConfig
from pydrake.multibody.tree import RpyFloatingJoint
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import Linearize

from cheetah3.controller_config import MpcConfig
from cheetah3.mpc import single_rigid_body as srb
from cheetah3.mpc.interior_feedback import interior_feedback
from cheetah3.mpc.lumped_body import LumpedBody
from cheetah3.robot.leg_kinematics import LegKinematics
from cheetah3.robot.robot_description import FOOT_FRAME_NAMES, JOINT_NAMES, RobotDescription
from cheetah3.systems.standing_controller import StandingController


@dataclasses.dataclass
class StandingAnalysis:
    diagram: object
    plant: object
    controller: object
    description: RobotDescription


def make_standing_analysis(
    description: RobotDescription,
    config: MpcConfig | None = None,
    mpc_dt: float = 0.033,
    body_height: float = 0.45,
    time_step: float = 1e-3,
    friction: float = 0.8,
) -> StandingAnalysis:
    """Builds the linearisable standing diagram (no inputs, no outputs)."""
    config = config or MpcConfig()
    builder = DiagramBuilder()
    plant_config = MultibodyPlantConfig(
        time_step=time_step,
        discrete_contact_approximation="sap",
        contact_model="point",
        use_sampled_output_ports=False,
    )
    plant, scene_graph = AddMultibodyPlant(plant_config, builder)
    (model,) = Parser(plant).AddModels(str(description.urdf_path))
    plant.AddJoint(RpyFloatingJoint("base", plant.world_frame(), plant.GetFrameByName("body"), 0.0, 0.0))
    plant.RegisterCollisionGeometry(
        plant.world_body(), RigidTransform(), HalfSpace(), "ground", CoulombFriction(friction, friction)
    )
    plant.Finalize()
    # Only the feet touch the ground when standing; AutoDiff point contact
    # does not support the shin cylinders against the ground anyway.
    feet = {plant.GetBodyByName(name, model).index() for name in FOOT_FRAME_NAMES}
    for body_index in plant.GetBodyIndices(model):
        if body_index not in feet:
            for geometry in plant.GetCollisionGeometriesForBody(plant.get_body(body_index)):
                scene_graph.RemoveRole(plant.get_source_id(), geometry, Role.kProximity)

    body = LumpedBody.from_model(description, config)
    joints = description.standing_joint_positions(body_height)
    foot_offsets = LegKinematics(description).foot_positions(joints) - body.center_of_mass
    schedule = np.ones((config.horizon, 4))
    law = interior_feedback(config, body.mass, body.inertia, foot_offsets, schedule, mpc_dt)
    reference_state = srb.srb_state(
        np.zeros(3),
        [body.center_of_mass[0], body.center_of_mass[1], body_height + body.center_of_mass[2]],
        np.zeros(3),
        np.zeros(3),
        body.gravity,
    )
    force_offset = law.K_ref @ np.tile(reference_state, config.horizon)
    controller = builder.AddNamedSystem(
        "standing_controller", StandingController(plant, law.K, force_offset, body.center_of_mass)
    )
    builder.Connect(plant.get_state_output_port(), controller.get_input_port())
    builder.Connect(controller.get_output_port(), plant.get_actuation_input_port())
    diagram = builder.Build()
    return StandingAnalysis(diagram, plant, controller, description)


def standing_state(analysis: StandingAnalysis, context, body_height: float = 0.45) -> None:
    """Puts the robot at rest at the standing pose in `context`."""
    plant = analysis.plant
    plant_context = plant.GetMyMutableContextFromRoot(context)
    q = np.zeros(plant.num_positions())
    q[5] = body_height
    for name, angle in zip(JOINT_NAMES, analysis.description.standing_joint_positions(body_height)):
        q[plant.GetJointByName(name).position_start()] = angle
    plant.SetPositions(plant_context, q)
    plant.SetVelocities(plant_context, np.zeros(plant.num_velocities()))


def settle(analysis: StandingAnalysis, seconds: float = 2.0):
    """Simulates from the standing pose until the robot rests; returns the
    diagram context at the settled state with velocities zeroed."""
    simulator = Simulator(analysis.diagram)
    context = simulator.get_mutable_context()
    standing_state(analysis, context)
    simulator.AdvanceTo(seconds)
    settled = analysis.diagram.CreateDefaultContext()
    settled.SetDiscreteState(context.get_discrete_state().Clone())
    plant_context = analysis.plant.GetMyMutableContextFromRoot(settled)
    analysis.plant.SetVelocities(plant_context, np.zeros(analysis.plant.num_velocities()))
    return settled


def linearize_standing(analysis: StandingAnalysis, context, equilibrium_tolerance: float = 1e-3):
    """Drake's Linearize of the closed loop at `context` (a discrete system
    at the plant step): returns the LinearSystem."""
    return Linearize(analysis.diagram, context, equilibrium_check_tolerance=equilibrium_tolerance)


def finite_difference_column(analysis: StandingAnalysis, context, index: int, step: float = 1e-6) -> np.ndarray:
    """Column `index` of the closed-loop state-transition Jacobian by central
    differences of the discrete update."""
    x = context.get_discrete_state_vector().CopyToVector()
    columns = []
    for sign in (1.0, -1.0):
        perturbed = context.Clone()
        dx = np.zeros_like(x)
        dx[index] = sign * step
        perturbed.SetDiscreteState(x + dx)
        columns.append(analysis.diagram.EvalUniquePeriodicDiscreteUpdate(perturbed).get_vector().CopyToVector())
    return (columns[0] - columns[1]) / (2 * step)
