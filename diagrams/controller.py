"""The controller sub-diagram of the paper's Fig. 2, the same for simulation
and hardware, split by rate: the leg controller runs every control period
(the gait's schedule, contact detection, swing and stance control, in the
compiled core); the MPC checks each period whether a plan is due (its step,
or a contact surprise) and only then has the gait clock's horizon schedule,
the reference and the footholds computed.

Input ports:
  robot_state (37): from the plant (ground truth) or a state estimator.
  measured_torques (12): the joint torques the motors deliver (N m, from
    their currents on the robot, from the actuator model in simulation),
    for the contact detector's foot-force estimate: at a joint's speed limit
    the command overstates them, and a foot in the air reads as loaded.
Output ports:
  joint_torques (12): canonical joint order (N m).
  leg_state (23): the leg controller's (detected contacts, phases; for a
    state estimator).
  command (4), foot_forces (12), force_plan (12 k), footholds (12),
  swing_targets (12), mpc_solve_time (1), mpc_status (1), contact (4),
  scheduled_contact (4), contact_probability (4), ground_plane (3):
  signals for logging and analysis.
"""

from __future__ import annotations

import dataclasses

import numpy as np
from pydrake.systems.framework import Diagram, DiagramBuilder
from pydrake.systems.primitives import MatrixGain

from cheetah3 import _core
from cheetah3.controller_config import ControllerConfig
from cheetah3.mpc.lumped_body import LumpedBody
from cheetah3.robot.actuator_model import ActuatorConfig
from cheetah3.robot.robot_description import RobotDescription
from cheetah3.systems import leg_controller
from cheetah3.systems.convex_mpc import ConvexMpc
from cheetah3.systems.footstep_planner import FootstepPlanner
from cheetah3.systems.gait_clock import GaitClock
from cheetah3.systems.leg_controller import LegController
from cheetah3.systems.operator_input import OperatorInput
from cheetah3.systems.reference import ReferenceTrajectory


@dataclasses.dataclass
class LocomotionController:
    """The built controller diagram and handles to its systems."""

    diagram: Diagram
    operator: OperatorInput
    gait_clock: GaitClock
    mpc: ConvexMpc
    leg_controller: LegController
    body: LumpedBody


def make_locomotion_controller(
    description: RobotDescription,
    config: ControllerConfig,
    operator: OperatorInput,
    actuators: ActuatorConfig | None = None,
) -> LocomotionController:
    """Wires operator -> reference -> gait clock -> footsteps -> MPC -> legs;
    `actuators` are the motors the MPC keeps its forces within (default: the
    Cheetah 3's)."""
    period = config.leg_control_period
    steps = [gait.mpc_dt for gait in operator.gaits] if config.mpc.dt is None else [config.mpc.dt]
    for dt in steps:
        if abs(dt / period - round(dt / period)) > 1e-6:
            raise ValueError(f"mpc.dt: {dt} s is not a multiple of the leg control period {period} s")
    body = LumpedBody.from_model(description, config.mpc)
    builder = DiagramBuilder()
    builder.AddNamedSystem("operator", operator)
    reference = builder.AddNamedSystem("reference", ReferenceTrajectory(body, config.mpc.horizon))
    clock = builder.AddNamedSystem(
        "gait_clock",
        GaitClock(
            operator.gaits,
            config.mpc.horizon,
            config.mpc.dt,
            config.swing.swing_height,
            config.leg_control_period,
            default_horizontal_fraction=config.swing.horizontal_fraction,
        ),
    )
    footsteps = builder.AddNamedSystem("footstep_planner", FootstepPlanner(description, config.swing))
    mpc = builder.AddNamedSystem("mpc", ConvexMpc(description, body, config.mpc, period, actuators))
    legs = builder.AddNamedSystem("leg_controller", LegController(description, config))

    def leg_state_part(name: str, part: slice):
        selector = builder.AddNamedSystem(name, MatrixGain(np.eye(leg_controller.LEG_STATE_SIZE)[part]))
        builder.Connect(legs.GetOutputPort("leg_state"), selector.get_input_port())
        return selector.get_output_port()

    ground_plane = leg_state_part("ground_plane", leg_controller.GROUND_PLANE)
    connect = builder.Connect
    connect(operator.GetOutputPort("command"), reference.GetInputPort("command"))
    connect(operator.GetOutputPort("gait_index"), clock.GetInputPort("gait_index"))
    connect(operator.GetOutputPort("command"), footsteps.GetInputPort("command"))
    connect(clock.GetOutputPort("leg_schedule"), footsteps.GetInputPort("leg_schedule"))
    connect(reference.GetOutputPort("reference"), mpc.GetInputPort("reference"))
    connect(clock.GetOutputPort("contact_schedule"), mpc.GetInputPort("contact_schedule"))
    connect(legs.GetOutputPort("leg_state"), mpc.GetInputPort("leg_state"))
    connect(ground_plane, reference.GetInputPort("ground_plane"))
    connect(ground_plane, footsteps.GetInputPort("ground_plane"))
    connect(footsteps.GetOutputPort("footholds"), mpc.GetInputPort("footholds"))
    connect(clock.GetOutputPort("gait_timing"), legs.GetInputPort("gait_timing"))
    connect(clock.GetOutputPort("mpc_dt"), reference.GetInputPort("mpc_dt"))
    connect(clock.GetOutputPort("mpc_dt"), mpc.GetInputPort("mpc_dt"))
    connect(mpc.GetOutputPort("plan"), legs.GetInputPort("plan"))
    builder.ExportInput(reference.GetInputPort("robot_state"), "robot_state")
    builder.ExportInput(legs.GetInputPort("measured_torques"), "measured_torques")
    builder.ExportInput(mpc.GetInputPort("operator_mode"), "operator_mode")
    for system in (footsteps, mpc, legs):
        builder.ConnectInput("robot_state", system.GetInputPort("robot_state"))

    builder.ExportOutput(legs.GetOutputPort("joint_torques"), "joint_torques")
    builder.ExportOutput(legs.GetOutputPort("leg_state"), "leg_state")
    builder.ExportOutput(operator.GetOutputPort("command"), "command")
    builder.ExportOutput(operator.GetOutputPort("mode_request"), "mode_request")
    builder.ExportOutput(leg_state_part("contact", leg_controller.CONTACT), "contact")
    builder.ExportOutput(leg_state_part("scheduled_contact", leg_controller.SCHEDULED_CONTACT), "scheduled_contact")
    builder.ExportOutput(
        leg_state_part("contact_probability", leg_controller.CONTACT_PROBABILITY), "contact_probability"
    )
    builder.ExportOutput(ground_plane, "ground_plane")
    builder.ExportOutput(clock.GetOutputPort("active_gait"), "active_gait")
    builder.ExportOutput(legs.GetOutputPort("foot_forces"), "foot_forces")
    builder.ExportOutput(mpc.GetOutputPort("force_plan"), "force_plan")
    plan_layout = _core.mpc_plan_layout(config.mpc.horizon)
    footholds = builder.AddNamedSystem(
        "planned_footholds", MatrixGain(np.eye(plan_layout["size"])[slice(*plan_layout["footholds"])])
    )
    connect(mpc.GetOutputPort("plan"), footholds.get_input_port())
    builder.ExportOutput(footholds.get_output_port(), "footholds")
    builder.ExportOutput(legs.GetOutputPort("swing_targets"), "swing_targets")
    builder.ExportOutput(mpc.GetOutputPort("solve_time"), "mpc_solve_time")
    builder.ExportOutput(mpc.GetOutputPort("status"), "mpc_status")
    diagram = builder.Build()
    diagram.set_name("locomotion_controller")
    return LocomotionController(diagram, operator, clock, mpc, legs, body)
