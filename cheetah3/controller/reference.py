"""ReferenceTrajectory: the MPC's reference states from the operator command
(Sec. IV-B)."""

from __future__ import annotations

from pydrake.common.value import AbstractValue
from pydrake.systems.framework import BasicVector, LeafSystem, ValueProducer

from cheetah3.estimation.contact_detection import plane_height
from cheetah3.mpc.lumped_body import LumpedBody
from cheetah3.mpc.reference_trajectory import held_heading, reference_trajectory
from cheetah3.mpc.single_rigid_body import STATE_SIZE
from cheetah3.robot.robot_state import ROBOT_STATE_SIZE, RobotState
from cheetah3.signals import GaitTimingVector, LegStateVector, MpcPlanVector, OperatorCommandVector
from cheetah3.witness_functions import WithoutWitnessFunctions


class ReferenceTrajectory(WithoutWitnessFunctions, LeafSystem):
    """Input ports:
      robot_state (RobotStateVector).
      command (OperatorCommandVector).
      gait_timing (GaitTimingVector, from GaitClock): its mpc_step, the
        MPC's step (s).
      leg_state (LegStateVector, from LegController): its ground plane z =
        a + b x + c y (contact detection's); the commanded body height is
        above it, under the body, and the body pitches with half its slope
        along the heading.
      plan (MpcPlanVector of the horizon k, from the MPC): the plan in use,
        whose heading and time the heading continues from (unconnected: the
        heading is the measured yaw).
    Output ports:
      heading (1): the yaw the reference starts from now (rad; held_heading:
        the plan in use's, turned at the commanded yaw rate since, within
        max_heading_error of the measured yaw), which the MPC keeps in its
        next plan.
      reference (13 k): the reference 13-states of MPC steps 1..k, step-major.
    Stateless: the heading it continues lives in the MPC's plan. Both
    outputs come from one computation of the instant (a cache entry: the
    reference's steps, then its heading), which the MPC evaluates at each
    plan.
    """

    def __init__(self, body: LumpedBody, horizon: int, max_heading_error: float = 0.0):
        """max_heading_error (rad): see MpcConfig.max_heading_error."""
        super().__init__()
        self._body = body
        self._horizon = horizon
        self._max_heading_error = float(max_heading_error)
        self._robot_state = self.DeclareVectorInputPort("robot_state", ROBOT_STATE_SIZE)
        self._command = self.DeclareVectorInputPort("command", OperatorCommandVector.size())
        self._gait_timing = self.DeclareVectorInputPort("gait_timing", GaitTimingVector.size())
        self._leg_state = self.DeclareVectorInputPort("leg_state", LegStateVector.size())
        self._plan = self.DeclareVectorInputPort("plan", MpcPlanVector.size(horizon))
        self._plan_time = MpcPlanVector.slice("time", horizon).start
        self._plan_heading = MpcPlanVector.slice("heading", horizon).start
        inputs = (self._robot_state, self._command, self._gait_timing, self._leg_state, self._plan)
        size = STATE_SIZE * horizon
        self._trajectory = self.DeclareCacheEntry(
            "reference and heading",
            ValueProducer(allocate=AbstractValue.Make(BasicVector(size + 1)).Clone, calc=self._calc_trajectory),
            prerequisites_of_calc={self.time_ticket(), *(port.ticket() for port in inputs)},
        )
        self._reference_size = size
        trajectory = {self._trajectory.ticket()}
        self.DeclareVectorOutputPort("heading", 1, self._calc_heading, prerequisites_of_calc=trajectory)
        self.DeclareVectorOutputPort("reference", size, self._calc_reference, prerequisites_of_calc=trajectory)

    def _heading(self, context, robot: RobotState, command: OperatorCommandVector) -> float:
        if not self._plan.HasValue(context):  # no MPC to keep a heading: the measured yaw
            return float(robot.rpy[2])
        plan = self._plan.Eval(context)
        return held_heading(
            float(robot.rpy[2]),
            float(plan[self._plan_heading]),
            float(plan[self._plan_time]),
            context.get_time(),
            command.yaw_rate(),
            self._max_heading_error,
        )

    def _calc_heading(self, context, output):
        output.SetAtIndex(0, self._trajectory.Eval(context).get_value()[self._reference_size])

    def _calc_reference(self, context, output):
        output.SetFromVector(self._trajectory.Eval(context).get_value()[: self._reference_size])

    def _calc_trajectory(self, context, value):
        """The reference's steps (13 k), then the heading it starts from."""
        robot = RobotState.from_vector(self._robot_state.Eval(context))
        command = OperatorCommandVector(self._command.Eval(context))
        plane = LegStateVector(self._leg_state.Eval(context)).ground_plane()
        heading = self._heading(context, robot, command)
        reference = reference_trajectory(
            self._body.state(robot),
            command,
            float(GaitTimingVector(self._gait_timing.Eval(context)).mpc_step()),
            self._horizon,
            ground_height=float(plane_height(plane, *robot.position[:2])),
            com_height_offset=float((robot.rotation @ self._body.center_of_mass)[2]),
            ground_slope=(float(plane[1]), float(plane[2])),
            heading=heading,
        )
        trajectory = value.get_mutable_value().get_mutable_value()
        trajectory[: self._reference_size] = reference.ravel()
        trajectory[self._reference_size] = heading
