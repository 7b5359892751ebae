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
  With the MPC planning in a process of its own (mpc.planner "process"):
  planner_link (PlannerLinkVector) and planner_fault (abstract str) of
  AsynchronousMpc, for a robot's safety supervisor.
"""

from __future__ import annotations

import dataclasses

from pydrake.systems.framework import Diagram, DiagramBuilder

from cheetah3.config_fields import is_multiple, validate
from cheetah3.controller.asynchronous_mpc import AsynchronousMpc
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
from cheetah3.mpc.snapshot_planner import SnapshotPlanner
from cheetah3.robot.actuator_model import ActuatorConfig
from cheetah3.robot.leg_kinematics import LegKinematics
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
    kinematics: LegKinematics  # the legs' one evaluator, shared by its systems (and a state estimator's)

    def close(self) -> None:
        if isinstance(self.mpc, AsynchronousMpc):
            self.mpc.planner.close()


def make_locomotion_controller(
    description: RobotDescription,
    config: ControllerConfig,
    operator: OperatorInput,
    actuators: ActuatorConfig | None = None,
    planner_priority: int = 0,
    kinematics: LegKinematics | None = None,
) -> LocomotionController:
    """Wires operator -> reference -> gait clock -> footsteps -> MPC -> legs;
    `actuators` are the motors the MPC keeps its forces within (default: the
    Cheetah 3's). Where the MPC plans is config.mpc.planner: "in_loop"
    (ConvexMpc, inside the tick, its plans handed over config.mpc.latency
    late if that is not 0) or "process" (AsynchronousMpc: a planner process
    beside the loop, started here and ended by the controller's close(), on
    SCHED_FIFO at `planner_priority` if not 0; it makes the reference and
    footholds itself, so the diagram has no ReferenceTrajectory or
    FootstepPlanner then). The leg controller and the MPC share one
    LegKinematics (`kinematics`, made from the description if None), which
    the returned controller hands on (a state estimator's)."""
    validate(config, "controller")
    period = config.leg_control_period
    if config.mpc.step is None:
        for gait in operator.gaits:
            if not is_multiple(gait.mpc_step, period):
                raise ValueError(f"gait {gait.name}: its MPC step {gait.mpc_step} s is not a multiple of {period} s")
    body = LumpedBody.from_model(description, config.mpc)
    kinematics = LegKinematics(description) if kinematics is None else kinematics
    # the plans hold the longest horizon of the MPC's and the gaits' own; a
    # gait without one plans over the MPC's (and every gait does where the
    # MPC's step is fixed, mpc.step)
    default_steps = config.mpc.horizon
    own = [gait.horizon for gait in operator.gaits if gait.horizon is not None and config.mpc.step is None]
    horizon = max([default_steps, *own])
    if horizon != default_steps:
        config = dataclasses.replace(config, mpc=dataclasses.replace(config.mpc, horizon=horizon))
    builder = DiagramBuilder()
    builder.AddNamedSystem("operator", operator)
    in_loop = config.mpc.planner == "in_loop"
    if in_loop:
        reference = builder.AddNamedSystem("reference", ReferenceTrajectory.of(body, config.mpc))
    clock = builder.AddNamedSystem(
        "gait_clock",
        GaitClock(
            operator.gaits,
            config.mpc.horizon,
            config.mpc.step,
            config.swing.swing_height,
            config.leg_control_period,
            default_horizontal_fraction=config.swing.horizontal_fraction,
            default_mpc_steps=default_steps,
        ),
    )
    if in_loop:
        footsteps = builder.AddNamedSystem("footstep_planner", FootstepPlanner(description, config.swing))
        mpc = builder.AddNamedSystem("mpc", ConvexMpc(description, body, config.mpc, period, actuators, kinematics))
    else:  # the planner process makes the reference and footholds of each snapshot itself
        arguments = (description, body, config, actuators)
        planner = PlannerProcess(SnapshotPlanner, arguments, config.mpc.horizon, realtime_priority=planner_priority)
        mpc = builder.AddNamedSystem("mpc", AsynchronousMpc(planner, config.mpc, period))
    legs = builder.AddNamedSystem("leg_controller", LegController(description, config, kinematics))
    connect = builder.Connect
    if in_loop:
        connect(operator.GetOutputPort("command"), reference.GetInputPort("command"))
        connect(operator.GetOutputPort("command"), footsteps.GetInputPort("command"))
        connect(clock.GetOutputPort("gait_timing"), footsteps.GetInputPort("gait_timing"))
        connect(clock.GetOutputPort("gait_timing"), reference.GetInputPort("gait_timing"))
        connect(reference.GetOutputPort("reference"), mpc.GetInputPort("reference"))
        for name in ("heading", "heading_error"):
            connect(reference.GetOutputPort(name), mpc.GetInputPort(name))
        connect(mpc.GetOutputPort("plan"), reference.GetInputPort("plan"))
        connect(footsteps.GetOutputPort("footholds"), mpc.GetInputPort("footholds"))
        for system in (reference, footsteps):
            connect(legs.GetOutputPort("leg_state"), system.GetInputPort("leg_state"))
        state_readers = (mpc, legs, reference, footsteps)
    else:
        connect(operator.GetOutputPort("command"), mpc.GetInputPort("command"))
        state_readers = (mpc, legs)
    connect(operator.GetOutputPort("gait_index"), clock.GetInputPort("gait_index"))
    connect(clock.GetOutputPort("contact_schedule"), mpc.GetInputPort("contact_schedule"))
    connect(legs.GetOutputPort("leg_state"), mpc.GetInputPort("leg_state"))
    connect(clock.GetOutputPort("gait_timing"), legs.GetInputPort("gait_timing"))
    connect(clock.GetOutputPort("gait_timing"), mpc.GetInputPort("gait_timing"))
    if config.mpc.latency > 0:
        handover = builder.AddNamedSystem("plan_handover", PlanHandover(config.mpc.horizon, config.mpc.latency, period))
        connect(mpc.GetOutputPort("plan"), handover.get_input_port())
        connect(handover.get_output_port(), legs.GetInputPort("plan"))
    else:
        connect(mpc.GetOutputPort("plan"), legs.GetInputPort("plan"))
    builder.ExportInput(mpc.GetInputPort("robot_state"), "robot_state")
    builder.ExportInput(legs.GetInputPort("measured_torques"), "measured_torques")
    builder.ExportInput(mpc.GetInputPort("operator_mode"), "operator_mode")
    for system in state_readers[1:]:
        builder.ConnectInput("robot_state", system.GetInputPort("robot_state"))

    for system, names in (
        (legs, ("joint_torques", "leg_state", "foot_forces", "swing_targets")),
        (operator, ("command", "mode_request")),
        (clock, ("gait_timing", "active_gait")),
        (mpc, ("plan", "solve_record")),
    ):
        for name in names:
            builder.ExportOutput(system.GetOutputPort(name), name)
    if not in_loop:
        for name in ("planner_link", "planner_fault"):
            builder.ExportOutput(mpc.GetOutputPort(name), name)
    diagram = builder.Build()
    diagram.set_name("locomotion_controller")
    return LocomotionController(diagram, operator, clock, mpc, legs, body, horizon, kinematics)
