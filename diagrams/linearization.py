"""The analysis build: the Cheetah 3 standing on flat ground under the
stance controller with the MPC's unconstrained force law, as one discrete
system that Drake's `Linearize` accepts (it needs scalar-convertible
systems, no unsampled ports and a contact model with derivatives):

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
from cheetah3.linearization.interior_feedback import interior_feedback
from cheetah3.linearization.standing_controller import StandingController
from cheetah3.mpc import single_rigid_body as srb
from cheetah3.mpc.lumped_body import LumpedBody
from cheetah3.robot.leg_kinematics import LegKinematics
from cheetah3.robot.robot_description import FOOT_FRAME_NAMES, JOINT_NAMES, RobotDescription


@dataclasses.dataclass
class StandingAnalysis:
    """The diagram and its parts; gain: the law's K (12 x 13) that the
    controller applies every plant step (time_step, s)."""

    diagram: object
    plant: object
    controller: object
    description: RobotDescription
    gain: np.ndarray
    time_step: float


def _fix_inputs(analysis: StandingAnalysis, context) -> None:
    if analysis.diagram.num_input_ports() > 0:
        analysis.diagram.get_input_port(0).FixValue(context, np.zeros(12))


def make_standing_analysis(
    description: RobotDescription,
    config: MpcConfig | None = None,
    mpc_step: float = 0.033,
    body_height: float | None = None,
    time_step: float = 1e-3,
    friction: float = 0.8,
    force_input: bool = False,
) -> StandingAnalysis:
    """Builds the linearisable standing diagram: no inputs and no outputs,
    or with `force_input` the foot-force perturbation (12, added to the
    law's forces) as its input and the law's SRB state (13) as its output.
    body_height: where it stands (m; None: the robot's standing height)."""
    config = config or MpcConfig()
    body_height = description.nominal_body_height if body_height is None else body_height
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
    law = interior_feedback(config, body.mass, body.inertia, foot_offsets, schedule, mpc_step)
    reference_state = srb.srb_state(
        np.zeros(3),
        [body.center_of_mass[0], body.center_of_mass[1], body_height + body.center_of_mass[2]],
        np.zeros(3),
        np.zeros(3),
        body.gravity,
    )
    force_offset = law.K_ref @ np.tile(reference_state, config.horizon)
    controller = builder.AddNamedSystem(
        "standing_controller", StandingController(plant, law.K, force_offset, body.center_of_mass, force_input)
    )
    builder.Connect(plant.get_state_output_port(), controller.GetInputPort("plant_state"))
    builder.Connect(controller.GetOutputPort("actuation"), plant.get_actuation_input_port())
    if force_input:
        builder.ExportInput(controller.GetInputPort("force_perturbation"), "force_perturbation")
        builder.ExportOutput(controller.GetOutputPort("srb_state"), "srb_state")
    diagram = builder.Build()
    return StandingAnalysis(diagram, plant, controller, description, law.K, time_step)


def standing_state(analysis: StandingAnalysis, context, body_height: float | None = None) -> None:
    """Puts the robot at rest at the standing pose in `context` (at
    `body_height`, m; None: the robot's standing height)."""
    plant = analysis.plant
    if body_height is None:
        body_height = analysis.description.nominal_body_height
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
    _fix_inputs(analysis, context)
    standing_state(analysis, context)
    simulator.AdvanceTo(seconds)
    settled = analysis.diagram.CreateDefaultContext()
    _fix_inputs(analysis, settled)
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


@dataclasses.dataclass
class ForceLinearization:
    """The standing plant linearised with the foot forces held as an input:
    x+ = A x + B f per plant step, and the SRB state the law sees,
    x_srb = C x (deviations from the settled point)."""

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    time_step: float


def linearize_with_force_input(analysis: StandingAnalysis, context) -> ForceLinearization:
    """Linearises a `force_input` analysis at `context` and removes the
    law's own per-step feedback, leaving the plant and stance controller
    with the foot forces as the input."""
    linear = linearize_standing(analysis, context)
    A_closed, B, C = linear.A(), linear.B(), linear.C()
    return ForceLinearization(A_closed + B @ analysis.gain @ C, B, C, analysis.time_step)


def sampled_data_closed_loop(linear: ForceLinearization, gain: np.ndarray, mpc_step: float) -> np.ndarray:
    """The state-transition matrix over one MPC step of the full plant when
    the law f = -gain x_srb (gain 12 x 13), or f = -gain x on the plant
    state (gain 12 x n), is evaluated once per step
    and held (zero-order hold) for its mpc_step / time_step plant steps."""
    steps = _plant_steps(linear, mpc_step)
    power = np.eye(len(linear.A))
    accumulated = np.zeros_like(linear.A)
    for _ in range(steps):
        accumulated = accumulated + power
        power = linear.A @ power
    return power - accumulated @ linear.B @ _on_state(linear, gain)


def _plant_steps(linear: ForceLinearization, mpc_step: float) -> int:
    steps = int(round(mpc_step / linear.time_step))
    if steps < 1 or abs(steps * linear.time_step - mpc_step) > 1e-9:
        raise ValueError(f"mpc_step {mpc_step} s is not a multiple of the plant step {linear.time_step} s")
    return steps


def _on_state(linear: ForceLinearization, gain: np.ndarray) -> np.ndarray:
    return gain if gain.shape[1] == len(linear.A) else gain @ linear.C


def handed_over_closed_loop(
    linear: ForceLinearization, gain: np.ndarray, next_gain: np.ndarray, mpc_step: float
) -> np.ndarray:
    """The state-transition matrix over one MPC step when the plans reach
    the plant as the simulation diagram hands them on (ConvexMpc, then
    LegController at the same tick): at the tick t_k of a new plan the leg
    controller still holds the last plan, indexed by time into its second
    step (next_gain), and the plant steps one tick on that force; the new
    plan's first-step forces (gain) act from t_k + 1 tick to t_k+1. State:
    [x; the second-step forces of the plan in use] (n + 12); each gain is
    12 x 13 on the SRB state or 12 x n on the plant state. The simulated
    Go1 (composite body) grows its roll sway by 1.065, 1.24 and 1.36 a step
    at 10, 12 and 14 ms steps; this loop's eigenvalues: 1.068, 1.243, 1.375
    (sampled_data_closed_loop's: 1.36, 1.49, 1.59)."""
    steps = _plant_steps(linear, mpc_step)
    if steps < 2:
        raise ValueError(f"mpc_step {mpc_step} s: a handover needs at least 2 plant steps")
    n = len(linear.A)
    powers = [np.eye(n)]
    for _ in range(steps):
        powers.append(linear.A @ powers[-1])
    loop = np.zeros((n + 12, n + 12))
    loop[:n, :n] = powers[steps] - sum(powers[j] for j in range(steps - 1)) @ linear.B @ _on_state(linear, gain)
    loop[:n, n:] = powers[steps - 1] @ linear.B
    loop[n:, :n] = -_on_state(linear, next_gain)
    return loop
