"""ConvexMpc: the predictive ground-reaction-force controller of Sec. IV as a
periodic discrete update that holds its force plan in discrete state."""

from __future__ import annotations

import dataclasses
import time

import numpy as np
from pydrake.systems.framework import BasicVector, EventStatus, LeafSystem

from cheetah3 import _core
from cheetah3.controller_config import MpcConfig
from cheetah3.hardware.operator_modes import MODES, OperatorMode
from cheetah3.mpc.force_planner import NUM_FEET, CondensedForcePlanner, SolveStatus, TorqueBounds
from cheetah3.mpc.lumped_body import LumpedBody
from cheetah3.mpc.single_rigid_body import COM_POSITION, STATE_SIZE
from cheetah3.robot.actuator_model import ActuatorConfig, torque_limits
from cheetah3.robot.leg_kinematics import LegKinematics
from cheetah3.robot.robot_state import ROBOT_STATE_SIZE, RobotState
from cheetah3.systems.leg_controller import CONTACT_SURPRISE, LEG_STATE_SIZE

_LOCOMOTION = float(MODES.index(OperatorMode.LOCOMOTION))  # the operator_mode input while walking


@dataclasses.dataclass
class MpcSolveRecord:
    """One MPC update: time (s), solve_time (s: the planner's model,
    condensing and solve), status, num_variables, update_time (s: the whole
    update, with its inputs' evaluation, the reference included, and the leg
    kinematics)."""

    time: float
    solve_time: float
    status: int
    num_variables: int
    update_time: float = float("nan")


class SolveLog:
    """The MPC's updates in arrays allocated once (a long run must not grow
    a list per update): the last `capacity` of them, oldest first when read.
    Reads as a sequence of MpcSolveRecord (len, index, iteration)."""

    FIELDS = ("time", "solve_time", "status", "num_variables", "update_time")

    def __init__(self, capacity: int = 100_000):
        # written through at once (np.full): the pages are the process's from
        # the start, so its memory does not grow as the log fills
        self._values = np.full((capacity, len(self.FIELDS)), 0.0)
        self._count = 0

    def append(self, record: MpcSolveRecord) -> None:
        row = self._values[self._count % len(self._values)]
        row[:] = (record.time, record.solve_time, record.status, record.num_variables, record.update_time)
        self._count += 1

    def __len__(self) -> int:
        return min(self._count, len(self._values))

    def array(self) -> np.ndarray:
        """(n, 5) the kept updates, oldest first (columns FIELDS)."""
        capacity = len(self._values)
        if self._count <= capacity:
            return self._values[: self._count].copy()
        start = self._count % capacity
        return np.concatenate([self._values[start:], self._values[:start]])

    def __getitem__(self, index: int) -> MpcSolveRecord:
        count = len(self)
        if not -count <= index < count:
            raise IndexError(f"solve log index {index} out of range for {count} updates")
        oldest = self._count - count
        row = self._values[(oldest + index % count) % len(self._values)]
        time_, solve_time, status, num_variables, update_time = row
        return MpcSolveRecord(time_, solve_time, int(status), int(num_variables), update_time)

    def __iter__(self):
        for time_, solve_time, status, num_variables, update_time in self.array():
            yield MpcSolveRecord(time_, solve_time, int(status), int(num_variables), update_time)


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
    in_stance_since_now = np.cumprod(contact_schedule > 0.5, axis=0).astype(bool)
    feet = np.where(in_stance_since_now[:, :, None], foot_positions_world[None], footholds[None])
    return feet - com_positions[:, None, :]


class ConvexMpc(LeafSystem):
    """Plans ground reaction forces once per MPC step.

    The step comes from the mpc_dt input (the gait's step, or the fixed one of
    the configuration); the system checks every `check_period` seconds (the
    leg-control period) whether a step has elapsed since the last plan, so
    that the plans fall on the gait's step boundaries.

    The reference, the contact schedule and the footholds are read only
    when a plan is made (their systems compute them then, from the state of
    that instant); the footholds are published with the plan, for the swing
    legs until the next.

    Input ports:
      robot_state (37): see cheetah3.robot.robot_state.
      reference (13 k): from ReferenceTrajectory.
      contact_schedule (4 k): from GaitClock; its first step is corrected for
        the feet the leg controller found down early or late.
      footholds (12): from FootstepPlanner, world frame (m).
      mpc_dt (1): the MPC step (s), from GaitClock.
      leg_state (23): from LegController; its contact surprises (+1 a foot
        down early, -1 late): a change from the surprises of the last plan (a
        new early or late foot, or a late foot landing) triggers a new plan
        at once (event-based replanning); the regular plans keep their
        gait-aligned times.
      operator_mode (1, optional): on a robot, the operator mode (index in
        cheetah3.hardware.operator_modes.MODES); no plans are made outside
        locomotion, and the first one in it at once. Unconnected: walking.
    Output ports:
      plan (cheetah3._core.mpc_plan_layout): the system's state: the force
        plan, its footholds, when and with which step it was made (for the
        leg controller, which applies the current step's forces).
      force_plan (12 k): world-frame GRFs on the robot per step and foot (N).
      footholds (12): the footholds of the plan, world frame (m).
      solve_time (1): duration of the last update (ms).
      status (1): SolveStatus of the last update.

    Every update is also kept in `records` (a SolveLog, a diagnostics side
    channel for metrics in arrays allocated once; the outputs are the
    system's real interface).
    """

    def __init__(
        self,
        description,
        body: LumpedBody,
        config: MpcConfig,
        check_period: float,
        actuators: ActuatorConfig | None = None,
    ):
        super().__init__()
        self._effort_limits = description.effort_limits
        self._actuators = ActuatorConfig() if actuators is None else actuators
        if config.horizon < 1:
            raise ValueError(f"mpc.horizon: must be at least 1, got {config.horizon}")
        if config.dt is not None and not config.dt > 0:
            raise ValueError(f"mpc.dt: must be positive, got {config.dt}")
        self._config = config
        self._body = body
        self._kinematics = LegKinematics(description)
        self._planner = CondensedForcePlanner(config, body.mass, body.inertia, body.gravity)
        self.records = SolveLog()
        k = config.horizon
        self._plan_size = 12 * k
        self._layout = layout = _core.mpc_plan_layout(k)
        self._regular_time_index = layout["regular_time"]
        self._surprise_slice = slice(*layout["surprise"])
        self._robot_state = self.DeclareVectorInputPort("robot_state", ROBOT_STATE_SIZE)
        self._reference = self.DeclareVectorInputPort("reference", STATE_SIZE * k)
        self._contact_schedule = self.DeclareVectorInputPort("contact_schedule", NUM_FEET * k)
        self._footholds = self.DeclareVectorInputPort("footholds", 12)
        self._mpc_dt = self.DeclareVectorInputPort("mpc_dt", 1)
        self._leg_state = self.DeclareVectorInputPort("leg_state", LEG_STATE_SIZE)
        self._operator_mode = self.DeclareVectorInputPort("operator_mode", 1)
        # the plan (12 k) and its footholds (12), solve time (ms), status,
        # time of the plan, its step, the contact surprises it was planned
        # with (4), and the time of the last regular (not event) plan, which
        # keeps the gait-aligned cadence
        initial = np.zeros(layout["size"])
        initial[layout["time"]] = -np.inf
        initial[layout["step"]] = 1.0
        initial[layout["regular_time"]] = -np.inf
        self._state_index = self.DeclareDiscreteState(BasicVector(initial))
        self.DeclarePeriodicDiscreteUpdateEvent(check_period, 0.0, self._update_plan_when_due)
        self.DeclareInitializationDiscreteUpdateEvent(self._update_plan)
        state_ticket = {self.discrete_state_ticket(self._state_index)}
        self.DeclareStateOutputPort("plan", self._state_index)
        self.DeclareVectorOutputPort(
            "force_plan", self._plan_size, self._calc_force_plan, prerequisites_of_calc=state_ticket
        )
        self.DeclareVectorOutputPort("footholds", 12, self._calc_footholds, prerequisites_of_calc=state_ticket)
        self.DeclareVectorOutputPort("solve_time", 1, self._calc_solve_time, prerequisites_of_calc=state_ticket)
        self.DeclareVectorOutputPort("status", 1, self._calc_status, prerequisites_of_calc=state_ticket)

    @property
    def planner(self) -> CondensedForcePlanner:
        return self._planner

    def _surprises(self, context) -> np.ndarray:
        return self._leg_state.Eval(context)[CONTACT_SURPRISE]

    def _update_plan_when_due(self, context, discrete_state):
        # runs every leg-control tick: a few binding calls and no numpy
        # ufuncs (a 4-vector's `(a != b).any()` costs 13 us inside the
        # loop, comparing the two as lists 4 us)
        state = self._state(context)
        regular_time = state[self._regular_time_index]
        if self._operator_mode.HasValue(context) and self._operator_mode.Eval(context)[0] != _LOCOMOTION:
            # not walking (lying, standing up): no plan; the first one in
            # locomotion is due at once
            if regular_time == -np.inf:
                return EventStatus.DidNothing()
            new_state = state.copy()
            new_state[self._regular_time_index] = -np.inf
            discrete_state.get_mutable_vector(self._state_index).set_value(new_state)
            return None
        # a foot down early, one late, or a late one landing at last
        new_surprise = self._surprises(context).tolist() != state[self._surprise_slice].tolist()
        due = context.get_time() >= regular_time + self._mpc_dt.Eval(context)[0] - 1e-9
        if due or new_surprise:
            self._update_plan(context, discrete_state, regular=due)
            return None
        return EventStatus.DidNothing()

    def _update_plan(self, context, discrete_state, regular: bool = True):
        start = time.perf_counter()
        layout = self._layout
        k = self._config.horizon
        dt = float(self._mpc_dt.Eval(context)[0])
        robot = RobotState.from_vector(self._robot_state.Eval(context))
        x0 = self._body.state(robot)
        reference = self._reference.Eval(context).reshape(k, STATE_SIZE)
        schedule = self._contact_schedule.Eval(context).reshape(k, NUM_FEET).copy()
        # the feet down early or late change the first step; the clock
        # samples its steps at their middles, which the others keep
        surprise = self._surprises(context)
        schedule[0, surprise > 0.5] = 1.0
        schedule[0, surprise < -0.5] = 0.0
        if self._config.torque_limits:
            legs = self._kinematics.evaluate(robot.joint_positions, robot.joint_velocities, robot.gravity_in_body)
            feet_body = legs.foot_positions
        else:
            feet_body = self._kinematics.foot_positions(robot.joint_positions)
        feet_now = robot.position + feet_body @ robot.rotation.T
        footholds = self._footholds.Eval(context)
        com_positions = np.vstack([x0[COM_POSITION], reference[:-1, COM_POSITION]])
        relative = horizon_foot_positions(feet_now, footholds.reshape(NUM_FEET, 3), schedule, com_positions)
        state = context.get_discrete_state(self._state_index).get_value()
        last_time = state[layout["time"]]
        t = context.get_time()
        shift = int(round((t - last_time) / state[layout["step"]])) if np.isfinite(last_time) else 0
        bounds = self._torque_bounds(robot, legs, schedule) if self._config.torque_limits else None
        plan = self._planner.solve(
            x0, reference, schedule, relative, dt, steps_since_last_solve=shift, torque_bounds=bounds
        )
        new_state = state.copy()
        new_state[slice(*layout["forces"])] = plan.forces.ravel()
        new_state[slice(*layout["footholds"])] = footholds
        new_state[layout["solve_time"]] = plan.solve_time * 1e3
        new_state[layout["status"]] = plan.status
        new_state[layout["time"]] = t
        new_state[layout["step"]] = dt
        new_state[slice(*layout["surprise"])] = surprise
        if regular:
            # the regular plans keep to the gait's steps (multiples of dt):
            # a first plan off them (walking begins mid-step) is anchored to
            # the step it falls in
            first = not np.isfinite(state[layout["regular_time"]])
            new_state[layout["regular_time"]] = np.floor(t / dt + 1e-9) * dt if first else t
        discrete_state.get_mutable_vector(self._state_index).set_value(new_state)
        record = MpcSolveRecord(t, plan.solve_time, plan.status, plan.num_variables, time.perf_counter() - start)
        self.records.append(record)

    def _torque_bounds(self, robot: RobotState, legs, schedule: np.ndarray) -> TorqueBounds:
        """Eq. 4, tau_i = C_i qdot_i + G_i - J_i^T R^T f_i, kept within what
        the actuators deliver at the present joint speeds, for the feet in
        stance from now on (their Jacobians hold while they stay down)."""
        lower, upper = torque_limits(self._actuators, robot.joint_velocities, self._effort_limits)
        margin = self._config.torque_margin
        lower, upper = margin * lower.reshape(NUM_FEET, 3), margin * upper.reshape(NUM_FEET, 3)
        maps = legs.jacobians.transpose(0, 2, 1) @ robot.rotation.T  # J_i^T R^T
        bias = legs.coriolis_gravity
        applies = np.cumprod(schedule > 0.5, axis=0).astype(bool)
        return TorqueBounds(maps, bias - upper, bias - lower, applies)

    def _state(self, context) -> np.ndarray:
        return context.get_discrete_state(self._state_index).get_value()

    def _calc_force_plan(self, context, output):
        output.SetFromVector(self._state(context)[slice(*self._layout["forces"])])

    def _calc_footholds(self, context, output):
        output.SetFromVector(self._state(context)[slice(*self._layout["footholds"])])

    def _calc_solve_time(self, context, output):
        output.SetFromVector([self._state(context)[self._layout["solve_time"]]])

    def _calc_status(self, context, output):
        output.SetFromVector([self._state(context)[self._layout["status"]]])


__all__ = ["ConvexMpc", "MpcSolveRecord", "SolveLog", "SolveStatus", "horizon_foot_positions"]
