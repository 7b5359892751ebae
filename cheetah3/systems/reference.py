"""ReferenceTrajectory: the MPC's reference states from the operator command
(Sec. IV-B)."""

from __future__ import annotations

from pydrake.systems.framework import LeafSystem

from cheetah3.estimation.contact_detection import plane_height
from cheetah3.mpc.lumped_body import LumpedBody
from cheetah3.mpc.reference_trajectory import OperatorCommand, reference_trajectory
from cheetah3.mpc.single_rigid_body import STATE_SIZE
from cheetah3.robot.robot_state import ROBOT_STATE_SIZE, RobotState


class ReferenceTrajectory(LeafSystem):
    """Input ports:
      robot_state (37): see cheetah3.robot.robot_state.
      command (4): vx, vy (body heading frame, m/s), yaw_rate, body_height.
      mpc_dt (1): the MPC step (s), from GaitClock.
      ground_plane (3): z = a + b x + c y of the ground (LegController's contact detection);
        the commanded body height is above it, under the body, and the
        body pitches with half its slope along the heading.
    Output ports:
      reference (13 k): the reference 13-states of MPC steps 1..k, step-major.
    """

    def __init__(self, body: LumpedBody, horizon: int):
        super().__init__()
        self._body = body
        self._horizon = horizon
        self._robot_state = self.DeclareVectorInputPort("robot_state", ROBOT_STATE_SIZE)
        self._command = self.DeclareVectorInputPort("command", 4)
        self._mpc_dt = self.DeclareVectorInputPort("mpc_dt", 1)
        self._ground_plane = self.DeclareVectorInputPort("ground_plane", 3)
        inputs = (self._robot_state, self._command, self._mpc_dt, self._ground_plane)
        self.DeclareVectorOutputPort(
            "reference",
            STATE_SIZE * horizon,
            self._calc_reference,
            prerequisites_of_calc={port.ticket() for port in inputs},
        )

    def _calc_reference(self, context, output):
        robot = RobotState.from_vector(self._robot_state.Eval(context))
        command = OperatorCommand.from_vector(self._command.Eval(context))
        plane = self._ground_plane.Eval(context)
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
