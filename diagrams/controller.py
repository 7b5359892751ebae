"""The controller sub-diagram of the paper's Fig. 2, the same for simulation
and hardware, split by rate: the leg controller runs every control period
(the gait's schedule, contact detection, swing and stance control, in the
compiled core); the MPC checks each period whether a plan is due (its step,
or a contact surprise) and only then has the gait clock's horizon schedule,
the reference and the footholds computed.

Input ports:
  robot_state (RobotStateVector): from the plant (ground truth) or a state
    estimator.
  measured_torques (12): the joint torques the motors deliver (N m, from
    their currents on the robot, from the actuator model in simulation),
    for the contact detector's foot-force estimate: at a joint's speed limit
    the command overstates them, and a foot in the air reads as loaded.
  operator_mode (abstract OperatorMode, optional): a robot's operator mode
    (the MPC plans only in locomotion); unconnected, walking.
Output ports:
  joint_torques (12): canonical joint order (N m).
  leg_state (LegStateVector): the leg controller's (detected contacts,
    phases, the ground plane; for a state estimator).
  mode_request (abstract OperatorMode): the operator's request.
  command (OperatorCommandVector), gait_timing (GaitTimingVector),
  active_gait (abstract ActiveGait), plan (MpcPlanVector), solve_record
  (MpcSolveRecordVector), foot_forces (12), swing_targets (12): for logging
  and analysis; the fields of a named vector are read by name, no selector
  system stands in for them.
  With the MPC planning in a process of its own (asynchronous_planner):
  planner_link (PlannerLinkVector) and planner_fault (abstract str) of
  AsynchronousMpc, for a robot's safety supervisor.
"""

from __future__ import annotations

import dataclasses

from pydrake.systems.framework import Diagram, DiagramBuilder

from cheetah3.config_fields import is_multiple, validate
from cheetah3.controller.asynchronous_mpc import AsynchronousMpc, SnapshotPlanner
from cheetah3.controller.convex_mpc import ConvexMpc
from cheetah3.controller.footstep_planner import FootstepPlanner
from cheetah3.controller.gait_clock import GaitClock
from cheetah3.controller.leg_controller import LegController
from cheetah3.controller.mpc_cadence import MpcCadence
from cheetah3.controller.operator_input import OperatorInput
from cheetah3.controller.plan_handover import PlanHandover
from cheetah3.controller.reference import ReferenceTrajectory
from cheetah3.controller_config import ControllerConfig
from cheetah3.mpc.lumped_body import LumpedBody
from cheetah3.mpc.planner_process import PlannerProcess
from cheetah3.robot.actuator_model import ActuatorConfig
from cheetah3.robot.robot_description import RobotDescription


@dataclasses.dataclass
class LocomotionController:
    """The built controller diagram and handles to its systems; `close()`
    ends its planner process, if it has one."""

    diagram: Diagram
    operator: OperatorInput
    gait_clock: GaitClock
    mpc: MpcCadence
    leg_controller: LegController
    body: LumpedBody
    horizon: int  # the plan's steps: the longest of the MPC's and the gaits' horizons

    def close(self) -> None:
        if isinstance(self.mpc, AsynchronousMpc):
            self.mpc.planner.close()


def make_locomotion_controller(
    description: RobotDescription,
    config: ControllerConfig,
    operator: OperatorInput,
    actuators: ActuatorConfig | None = None,
    asynchronous_planner: bool = False,
    planner_priority: int = 0,
) -> LocomotionController:
    """Wires operator -> reference -> gait clock -> footsteps -> MPC -> legs;
    `actuators` are the motors the MPC keeps its forces within (default: the
    Cheetah 3's). `asynchronous_planner`: the MPC plans in a process of its
    own beside the loop (AsynchronousMpc, for a robot; started here, ended
    by the controller's close(); on SCHED_FIFO at `planner_priority` if
    not 0), else inside the tick (ConvexMpc)."""
    validate(config, "controller")
    period = config.leg_control_period
    if config.mpc.dt is None:
        for gait in operator.gaits:
            if not is_multiple(gait.mpc_dt, period):
                raise ValueError(f"gait {gait.name}: its MPC step {gait.mpc_dt} s is not a multiple of {period} s")
    body = LumpedBody.from_model(description, config.mpc)
    # the plans hold the longest horizon of the MPC's and the gaits' own; a
    # gait without one plans over the MPC's (and every gait does where the
    # MPC's step is fixed, mpc.dt)
    default_steps = config.mpc.horizon
    own = [gait.horizon for gait in operator.gaits if gait.horizon is not None and config.mpc.dt is None]
    horizon = max([default_steps, *own])
    if horizon != default_steps:
        config = dataclasses.replace(config, mpc=dataclasses.replace(config.mpc, horizon=horizon))
    builder = DiagramBuilder()
    builder.AddNamedSystem("operator", operator)
    reference = builder.AddNamedSystem(
        "reference", ReferenceTrajectory(body, config.mpc.horizon, config.mpc.max_heading_error)
    )
    clock = builder.AddNamedSystem(
        "gait_clock",
        GaitClock(
            operator.gaits,
            config.mpc.horizon,
            config.mpc.dt,
            config.swing.swing_height,
            config.leg_control_period,
            default_horizontal_fraction=config.swing.horizontal_fraction,
            default_mpc_steps=default_steps,
        ),
    )
    footsteps = builder.AddNamedSystem("footstep_planner", FootstepPlanner(description, config.swing))
    if asynchronous_planner:
        arguments = (description, body, config, actuators)
        planner = PlannerProcess(SnapshotPlanner, arguments, config.mpc.horizon, realtime_priority=planner_priority)
        mpc = builder.AddNamedSystem("mpc", AsynchronousMpc(planner, config.mpc, period))
    else:
        mpc = builder.AddNamedSystem("mpc", ConvexMpc(description, body, config.mpc, period, actuators))
    legs = builder.AddNamedSystem("leg_controller", LegController(description, config))

    connect = builder.Connect
    connect(operator.GetOutputPort("command"), reference.GetInputPort("command"))
    connect(operator.GetOutputPort("gait_index"), clock.GetInputPort("gait_index"))
    connect(operator.GetOutputPort("command"), footsteps.GetInputPort("command"))
    connect(clock.GetOutputPort("gait_timing"), footsteps.GetInputPort("gait_timing"))
    connect(reference.GetOutputPort("reference"), mpc.GetInputPort("reference"))
    connect(reference.GetOutputPort("heading"), mpc.GetInputPort("heading"))
    connect(mpc.GetOutputPort("plan"), reference.GetInputPort("plan"))
    connect(clock.GetOutputPort("contact_schedule"), mpc.GetInputPort("contact_schedule"))
    for system in (reference, footsteps, mpc):
        connect(legs.GetOutputPort("leg_state"), system.GetInputPort("leg_state"))
    connect(footsteps.GetOutputPort("footholds"), mpc.GetInputPort("footholds"))
    connect(clock.GetOutputPort("gait_timing"), legs.GetInputPort("gait_timing"))
    connect(clock.GetOutputPort("mpc_dt"), reference.GetInputPort("mpc_dt"))
    connect(clock.GetOutputPort("gait_timing"), mpc.GetInputPort("gait_timing"))
    if config.mpc.latency > 0:
        handover = builder.AddNamedSystem("plan_handover", PlanHandover(config.mpc.horizon, config.mpc.latency, period))
        connect(mpc.GetOutputPort("plan"), handover.get_input_port())
        connect(handover.get_output_port(), legs.GetInputPort("plan"))
    else:
        connect(mpc.GetOutputPort("plan"), legs.GetInputPort("plan"))
    builder.ExportInput(reference.GetInputPort("robot_state"), "robot_state")
    builder.ExportInput(legs.GetInputPort("measured_torques"), "measured_torques")
    builder.ExportInput(mpc.GetInputPort("operator_mode"), "operator_mode")
    for system in (footsteps, mpc, legs):
        builder.ConnectInput("robot_state", system.GetInputPort("robot_state"))

    for system, names in (
        (legs, ("joint_torques", "leg_state", "foot_forces", "swing_targets")),
        (operator, ("command", "mode_request")),
        (clock, ("gait_timing", "active_gait")),
        (mpc, ("plan", "solve_record")),
    ):
        for name in names:
            builder.ExportOutput(system.GetOutputPort(name), name)
    if asynchronous_planner:
        connect(operator.GetOutputPort("command"), mpc.GetInputPort("command"))
        for name in ("planner_link", "planner_fault"):
            builder.ExportOutput(mpc.GetOutputPort(name), name)
    diagram = builder.Build()
    diagram.set_name("locomotion_controller")
    return LocomotionController(diagram, operator, clock, mpc, legs, body, horizon)
