"""ReferenceTrajectory: the MPC's reference states from the operator command
(Sec. IV-B)."""

from __future__ import annotations

from pydrake.common.value import AbstractValue
from pydrake.systems.framework import BasicVector, LeafSystem, ValueProducer

from cheetah3.controller_config import MpcConfig
from cheetah3.estimation.contact_detection import plane_height
from cheetah3.mpc.lumped_body import LumpedBody
from cheetah3.mpc.reference_trajectory import filtered_heading_error, held_heading, reference_trajectory
from cheetah3.mpc.single_rigid_body import STATE_SIZE
from cheetah3.robot.robot_state import ROBOT_STATE_SIZE, RobotState
from cheetah3.signals import GaitTimingVector, LegStateVector, MpcPlanVector, OperatorCommandVector
from cheetah3.witness_functions import WithoutWitnessFunctions


class ReferenceTrajectory(WithoutWitnessFunctions, LeafSystem):
    """Input ports:
      robot_state (RobotStateVector).
      command (OperatorCommandVector).
      gait_timing (GaitTimingVector, from GaitClock): its mpc_step, the
        MPC's step (s), and its period, the gait's cycle (s), which sets the
        heading error's filter.
      leg_state (LegStateVector, from LegController): its ground plane z =
        a + b x + c y (contact detection's); the commanded body height is
        above it, under the body, and the body pitches with half its slope
        along the yaw.
      plan (MpcPlanVector of the horizon k, from the MPC): the plan in use,
        whose held heading, filtered heading error and time this plan's
        continue from (unconnected: no heading is held).
    Output ports:
      heading (1): the held heading now (rad; held_heading: the plan in
        use's, turned at the commanded yaw rate since, within
        max_heading_error of the measured yaw), which the MPC keeps in its
        next plan.
      heading_error (1): the held heading less the measured yaw, low-passed
        from the plan in use's over heading_filter_cycles of the gait
        (filtered_heading_error; rad), which the MPC keeps in its next plan.
      reference (13 k): the reference 13-states of MPC steps 1..k,
        step-major: its yaw from the measured one, turned at the commanded
        yaw rate plus heading_error / heading_correction_time.
    Stateless: the heading and its error live in the MPC's plan. The
    outputs come from one computation of the instant (a cache entry: the
    reference's steps, then the heading and its error), which the MPC
    evaluates at each plan.
    """

    def __init__(
        self,
        body: LumpedBody,
        horizon: int,
        max_heading_error: float = 0.0,
        heading_filter_cycles: float = 0.0,
        heading_correction_time: float = 1.0,
    ):
        """max_heading_error (rad), heading_filter_cycles (gait cycles),
        heading_correction_time (s): see MpcConfig."""
        super().__init__()
        self._body = body
        self._horizon = horizon
        self._max_heading_error = float(max_heading_error)
        self._heading_filter_cycles = float(heading_filter_cycles)
        self._heading_correction_time = float(heading_correction_time)
        self._robot_state = self.DeclareVectorInputPort("robot_state", ROBOT_STATE_SIZE)
        self._command = self.DeclareVectorInputPort("command", OperatorCommandVector.size())
        self._gait_timing = self.DeclareVectorInputPort("gait_timing", GaitTimingVector.size())
        self._leg_state = self.DeclareVectorInputPort("leg_state", LegStateVector.size())
        self._plan = self.DeclareVectorInputPort("plan", MpcPlanVector.size(horizon))
        self._plan_time = MpcPlanVector.slice("time", horizon).start
        self._plan_heading = MpcPlanVector.slice("heading", horizon).start
        self._plan_heading_error = MpcPlanVector.slice("heading_error", horizon).start
        inputs = (self._robot_state, self._command, self._gait_timing, self._leg_state, self._plan)
        size = STATE_SIZE * horizon
        self._trajectory = self.DeclareCacheEntry(
            "reference, heading and heading error",
            ValueProducer(allocate=AbstractValue.Make(BasicVector(size + 2)).Clone, calc=self._calc_trajectory),
            prerequisites_of_calc={self.time_ticket(), *(port.ticket() for port in inputs)},
        )
        self._reference_size = size
        trajectory = {self._trajectory.ticket()}
        self.DeclareVectorOutputPort("heading", 1, self._calc_heading, prerequisites_of_calc=trajectory)
        self.DeclareVectorOutputPort("heading_error", 1, self._calc_heading_error, prerequisites_of_calc=trajectory)
        self.DeclareVectorOutputPort("reference", size, self._calc_reference, prerequisites_of_calc=trajectory)

    @classmethod
    def of(cls, body: LumpedBody, config: MpcConfig) -> ReferenceTrajectory:
        """The reference of the MPC configured by `config` (its horizon and
        heading law)."""
        return cls(
            body,
            config.horizon,
            config.max_heading_error,
            config.heading_filter_cycles,
            config.heading_correction_time,
        )

    def _heading(self, context, robot: RobotState, command: OperatorCommandVector, period: float):
        """The held heading and the filtered heading error (rad)."""
        yaw = float(robot.rpy[2])
        if not self._plan.HasValue(context):  # no MPC to keep a heading: the measured yaw
            return yaw, 0.0
        plan = self._plan.Eval(context)
        plan_time, t = float(plan[self._plan_time]), context.get_time()
        heading = held_heading(
            yaw, float(plan[self._plan_heading]), plan_time, t, command.yaw_rate(), self._max_heading_error
        )
        error = filtered_heading_error(
            heading - yaw, float(plan[self._plan_heading_error]), plan_time, t, self._heading_filter_cycles * period
        )
        return heading, error

    def _calc_heading(self, context, output):
        output.SetAtIndex(0, self._trajectory.Eval(context).get_value()[self._reference_size])

    def _calc_heading_error(self, context, output):
        output.SetAtIndex(0, self._trajectory.Eval(context).get_value()[self._reference_size + 1])

    def _calc_reference(self, context, output):
        output.SetFromVector(self._trajectory.Eval(context).get_value()[: self._reference_size])

    def _calc_trajectory(self, context, value):
        """The reference's steps (13 k), then the held heading and the
        filtered heading error it corrects."""
        robot = RobotState.from_vector(self._robot_state.Eval(context))
        command = OperatorCommandVector(self._command.Eval(context))
        plane = LegStateVector(self._leg_state.Eval(context)).ground_plane()
        timing = GaitTimingVector(self._gait_timing.Eval(context))
        heading, error = self._heading(context, robot, command, float(timing.period()))
        reference = reference_trajectory(
            self._body.state(robot),
            command,
            float(timing.mpc_step()),
            self._horizon,
            ground_height=float(plane_height(plane, *robot.position[:2])),
            com_height_offset=float((robot.rotation @ self._body.center_of_mass)[2]),
            ground_slope=(float(plane[1]), float(plane[2])),
            yaw_rate_correction=error / self._heading_correction_time,
        )
        trajectory = value.get_mutable_value().get_mutable_value()
        trajectory[: self._reference_size] = reference.ravel()
        trajectory[self._reference_size] = heading
        trajectory[self._reference_size + 1] = error
