"""One MPC update as a function: from what it plans on, sampled at one
instant (an MpcRequestVector: the robot's state, the reference, the contact
schedule, the footholds and the plan in use), to the published plan (an
MpcPlanVector stamped with the request's time).

The same function serves the MPC inside the control loop (ConvexMpc) and
the planner beside it, in its own process (cheetah3.mpc.planner_process),
so that both plan alike from the same request: nothing but the request goes
in, and the planner keeps nothing between updates (the warm start is the
request's plan in use).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from cheetah3.controller_config import MpcConfig
from cheetah3.mpc.force_planner import NUM_FEET, CondensedForcePlanner, ForcePlan, TorqueBounds
from cheetah3.mpc.lumped_body import LumpedBody
from cheetah3.mpc.single_rigid_body import COM_POSITION, STATE_SIZE
from cheetah3.robot.actuator_model import ActuatorConfig, torque_limits
from cheetah3.robot.leg_kinematics import LegKinematics, LegState
from cheetah3.robot.robot_description import RobotDescription
from cheetah3.robot.robot_state import RobotState
from cheetah3.signals import MpcPlanVector, MpcRequestVector


def horizon_foot_positions(
    foot_positions_world: np.ndarray,
    footholds: np.ndarray,
    contact_schedule: np.ndarray,
    com_positions: np.ndarray,
) -> np.ndarray:
    """(k, 4, 3) r_i per MPC step: from the CoM of that step to foot i.

    A foot in stance from now until step j pushes where it stands now; a foot
    that lands later in the horizon pushes at its planned foothold.

    Args:
      foot_positions_world: (4, 3) feet now. footholds: (4, 3) next touchdowns.
      contact_schedule: (k, 4). com_positions: (k, 3) CoM at the start of each step.
    """
    in_stance_since_now = np.logical_and.accumulate(contact_schedule > 0.5, axis=0)
    feet = np.where(in_stance_since_now[:, :, None], foot_positions_world[None], footholds[None])
    return feet - com_positions[:, None, :]


class _Problem(NamedTuple):
    """What one update plans from: the robot, its legs' state (with
    mpc.torque_limits), the SRB state, the reference, schedule and lever
    arms over the gait's horizon, and the step."""

    robot: RobotState
    legs: LegState | None
    x0: np.ndarray
    reference: np.ndarray
    schedule: np.ndarray
    relative: np.ndarray
    dt: float


class ForcePlanUpdate:
    """The MPC's update of Sec. IV: the single-rigid-body state of the
    request's robot state, the feet's lever arms over the horizon, the
    joint-torque bounds (eq. 4, with mpc.torque_limits), and the condensed
    QP's forces (CondensedForcePlanner), warm-started from the plan in use.

    `actuators`: the motors the forces are kept within (default: the
    Cheetah 3's)."""

    def __init__(
        self,
        description: RobotDescription,
        body: LumpedBody,
        config: MpcConfig,
        actuators: ActuatorConfig | None = None,
        kinematics: LegKinematics | None = None,
    ):
        self._config = config
        self._body = body
        self._effort_limits = description.effort_limits
        self._actuators = ActuatorConfig() if actuators is None else actuators
        self._kinematics = LegKinematics(description) if kinematics is None else kinematics
        self.planner = CondensedForcePlanner(
            config, body.mass, body.inertia, body.gravity, stance_inertias=body.stance_inertias
        )

    @property
    def horizon(self) -> int:
        return self._config.horizon

    def _problem(self, request: MpcRequestVector) -> _Problem:
        k = self._config.horizon
        steps = request.steps()
        h = k if not 1 <= steps <= k else int(steps)
        robot = RobotState.from_vector(request.robot_state())
        x0 = self._body.state(robot)
        reference = request.reference().reshape(k, STATE_SIZE)[:h]
        schedule = request.contact_schedule().reshape(k, NUM_FEET)[:h]
        legs = None
        if self._config.torque_limits:
            legs = self._kinematics.evaluate(robot.joint_positions, robot.joint_velocities, robot.gravity_in_body)
            feet_body = legs.foot_positions
        else:
            feet_body = self._kinematics.foot_positions(robot.joint_positions)
        feet_now = robot.position + feet_body @ robot.rotation.T
        com_positions = np.empty((h, 3))
        com_positions[0] = x0[COM_POSITION]
        com_positions[1:] = reference[:-1, COM_POSITION]
        relative = horizon_foot_positions(feet_now, request.footholds().reshape(NUM_FEET, 3), schedule, com_positions)
        return _Problem(robot, legs, x0, reference, schedule, relative, float(request.step()))

    def predicted_states(self, request: MpcRequestVector, plan: np.ndarray) -> np.ndarray:
        """(h, 13): the single-rigid-body states the MPC's model predicts
        for steps 1..h of `request` under `plan`'s forces (MpcPlanVector
        values): the motion the MPC plans (its eq. 27), for analyses."""
        k = self._config.horizon
        request = request if isinstance(request, MpcRequestVector) else MpcRequestVector(request, horizon=k)
        problem = self._problem(request)
        h = len(problem.reference)
        A_qp, B_qp = self.planner.prediction_matrices(
            problem.reference, problem.relative, problem.dt, contact_schedule=problem.schedule
        )
        forces = MpcPlanVector(plan, horizon=k).forces().reshape(k, NUM_FEET * 3)[:h].ravel()
        return (A_qp @ problem.x0 + B_qp @ forces).reshape(h, STATE_SIZE)

    def plan(self, request: MpcRequestVector) -> tuple[np.ndarray, ForcePlan]:
        """(the MpcPlanVector's values, the planner's ForcePlan) of `request`:
        the forces of its k steps, its footholds, stamped with its time and
        step. The QP spans the request's `steps` (its gait's horizon, at
        most k); the plan's later steps hold no forces."""
        k = self._config.horizon
        if not isinstance(request, MpcRequestVector):  # its values (a planner process's message)
            request = MpcRequestVector(request, horizon=k)
        problem = self._problem(request)
        robot, legs, x0, reference, schedule, relative, dt = problem
        h = len(reference)
        footholds = request.footholds()
        previous_time = float(request.previous_time())
        first_plan = not np.isfinite(previous_time)
        t = float(request.time())
        shift = 0 if first_plan else int(round((t - previous_time) / float(request.previous_step())))
        solution = self.planner.solve(
            x0,
            reference,
            schedule,
            relative,
            dt,
            previous_forces=None if first_plan else request.previous_forces().reshape(k, NUM_FEET, 3)[:h],
            steps_since_last_solve=shift,
            torque_bounds=None if legs is None else self._torque_bounds(robot, legs, schedule),
        )
        # the plan's values (MpcPlanVector), its steps past h without forces
        plan = np.zeros(MpcPlanVector.size(k))
        fields = MpcPlanVector.slices(k)
        plan[fields["forces"].start : fields["forces"].start + 3 * NUM_FEET * h] = solution.forces.ravel()
        plan[fields["footholds"]] = footholds
        plan[fields["time"].start] = t
        plan[fields["step"].start] = dt
        plan[fields["heading"].start] = request.heading()
        plan[fields["heading_error"].start] = request.heading_error()
        return plan, solution

    def _torque_bounds(self, robot: RobotState, legs: LegState, schedule: np.ndarray) -> TorqueBounds:
        """Eq. 4, tau_i = C_i qdot_i + G_i - J_i^T R^T f_i, kept within what
        the actuators deliver at the present joint speeds, for the feet in
        stance from now on (their Jacobians hold while they stay down)."""
        lower, upper = torque_limits(self._actuators, robot.joint_velocities, self._effort_limits)
        margin = self._config.torque_margin
        lower, upper = margin * lower.reshape(NUM_FEET, 3), margin * upper.reshape(NUM_FEET, 3)
        maps = np.transpose(legs.jacobians, (0, 2, 1)) @ robot.rotation.T  # J_i^T R^T (four 3 x 3 J_i)
        bias = legs.coriolis_gravity
        applies = np.logical_and.accumulate(schedule > 0.5, axis=0)
        return TorqueBounds(maps, bias - upper, bias - lower, applies)


__all__ = ["ForcePlanUpdate", "horizon_foot_positions"]
