"""ReferenceTrajectory: the MPC's reference states from the operator command
(Sec. IV-B)."""

from __future__ import annotations

from pydrake.systems.framework import LeafSystem

from cheetah3.estimation.contact_detection import plane_height
from cheetah3.mpc.lumped_body import LumpedBody
from cheetah3.mpc.reference_trajectory import reference_trajectory
from cheetah3.mpc.single_rigid_body import STATE_SIZE
from cheetah3.robot.robot_state import ROBOT_STATE_SIZE, RobotState
from cheetah3.signals import LegStateVector, OperatorCommandVector


class ReferenceTrajectory(LeafSystem):
    """Input ports:
      robot_state (RobotStateVector).
      command (OperatorCommandVector).
      mpc_dt (1): the MPC step (s), from GaitClock.
      leg_state (LegStateVector, from LegController): its ground plane z =
        a + b x + c y (contact detection's); the commanded body height is
        above it, under the body, and the body pitches with half its slope
        along the heading.
    Output ports:
      reference (13 k): the reference 13-states of MPC steps 1..k, step-major.
    """

    def __init__(self, body: LumpedBody, horizon: int):
        super().__init__()
        self._body = body
        self._horizon = horizon
        self._robot_state = self.DeclareVectorInputPort("robot_state", ROBOT_STATE_SIZE)
        self._command = self.DeclareVectorInputPort("command", OperatorCommandVector.size())
        self._mpc_dt = self.DeclareVectorInputPort("mpc_dt", 1)
        self._leg_state = self.DeclareVectorInputPort("leg_state", LegStateVector.size())
        inputs = (self._robot_state, self._command, self._mpc_dt, self._leg_state)
        self.DeclareVectorOutputPort(
            "reference",
            STATE_SIZE * horizon,
            self._calc_reference,
            prerequisites_of_calc={port.ticket() for port in inputs},
        )

    def _calc_reference(self, context, output):
        robot = RobotState.from_vector(self._robot_state.Eval(context))
        command = OperatorCommandVector(self._command.Eval(context))
        plane = LegStateVector(self._leg_state.Eval(context)).ground_plane()
        reference = reference_trajectory(
            self._body.state(robot),
            command,
            float(self._mpc_dt.Eval(context)[0]),
            self._horizon,
            ground_height=float(plane_height(plane, *robot.position[:2])),
            com_height_offset=float((robot.rotation @ self._body.center_of_mass)[2]),
            ground_slope=(float(plane[1]), float(plane[2])),
        )
        output.SetFromVector(reference.ravel())
