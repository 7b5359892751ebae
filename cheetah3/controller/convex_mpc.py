"""ConvexMpc: the predictive ground-reaction-force controller of Sec. IV as a
periodic discrete update that holds its force plan in discrete state; and
the solve records of its log."""

from __future__ import annotations

import dataclasses
import time

import numpy as np

from cheetah3.controller.mpc_cadence import MpcCadence
from cheetah3.controller_config import MpcConfig
from cheetah3.mpc.force_planner import CondensedForcePlanner, SolveStatus
from cheetah3.mpc.lumped_body import LumpedBody
from cheetah3.mpc.plan_update import ForcePlanUpdate, horizon_foot_positions
from cheetah3.mpc.single_rigid_body import STATE_SIZE
from cheetah3.robot.actuator_model import ActuatorConfig
from cheetah3.robot.leg_kinematics import LegKinematics
from cheetah3.robot.robot_description import RobotDescription
from cheetah3.signals import MpcRequestVector, MpcSolveRecordVector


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


def solve_records(log: np.ndarray) -> list[MpcSolveRecord]:
    """The updates in a log of ConvexMpc's `solve_record` output, (n,
    MpcSolveRecordVector): one record per update seen, in order. A log
    sampled at the MPC's check period sees every update; one sampled more
    slowly (a run's log period) misses an update followed by another within
    a sample, which the record's counts (updates, failures, non_finite) and
    its max_solve_time still hold."""
    records, last = [], 0
    for row in log:
        entry = MpcSolveRecordVector(row)
        if entry.updates() > last:
            last = entry.updates()
            records.append(
                MpcSolveRecord(
                    entry.time(),
                    entry.solve_time(),
                    int(entry.status()),
                    int(entry.num_variables()),
                    entry.update_time(),
                )
            )
    return records


class ConvexMpc(MpcCadence):
    """Plans ground reaction forces once per MPC step, inside the control
    loop: at a due tick (see MpcCadence for when, and for the ports) the
    update (ForcePlanUpdate) runs on the request of that instant, and its
    plan is in use from the next tick.

    Input ports besides MpcCadence's:
      reference (13 k): from ReferenceTrajectory.
      heading (1): from ReferenceTrajectory: the held heading, which the
        plan keeps (MpcPlanVector.heading) for the next reference to
        continue from. Unconnected: the plan keeps none.
      heading_error (1): from ReferenceTrajectory: the filtered heading
        error its reference corrects, which the plan keeps
        (MpcPlanVector.heading_error) for the next reference's filter.
        Unconnected: the plan keeps none.
      footholds (12): from FootstepPlanner, world frame (m).

    State: the plan; the cadence (MpcCadenceVector: the surprises of the last
    plan, the time of the last regular plan); the solve record. The last plan
    is also the next solve's warm start, and the one kept when a solve has
    nothing finite to plan on; nothing changes outside the context.
    `kinematics`: the legs' evaluator, which the controller diagram shares
    with the leg controller (None: one of its own).
    """

    def __init__(
        self,
        description: RobotDescription,
        body: LumpedBody,
        config: MpcConfig,
        check_period: float,
        actuators: ActuatorConfig | None = None,
        kinematics: LegKinematics | None = None,
    ):
        super().__init__(config, check_period)
        k = config.horizon
        self._reference = self.DeclareVectorInputPort("reference", STATE_SIZE * k)
        self._heading = self.DeclareVectorInputPort("heading", 1)
        self._heading_error = self.DeclareVectorInputPort("heading_error", 1)
        self._footholds = self.DeclareVectorInputPort("footholds", 12)
        self._update = ForcePlanUpdate(description, body, config, actuators, kinematics)

    @property
    def planner(self) -> CondensedForcePlanner:
        return self._update.planner

    def planned_motion(self, root_context) -> np.ndarray:
        """(h, 13): the single-rigid-body states (srb layout) that the MPC's
        model predicts for the next h steps under the plan it would make at
        this instant (its request and update; the context is not changed):
        the motion the MPC plans, to compare with the one the robot makes."""
        request, _ = self._sample_request(self.GetMyContextFromRoot(root_context))
        plan, _ = self._update.plan(request)
        return self._update.predicted_states(request, plan)

    def _sample_request(self, context) -> tuple[MpcRequestVector, np.ndarray]:
        """The request of this instant, and the contact surprises it holds."""
        request = MpcRequestVector(horizon=self._config.horizon)
        surprise = self._sample_instant(context, request)
        values, fields = request.value(), MpcRequestVector.slices(self._config.horizon)
        values[fields["steps"].start] = self._gait_timing.Eval(context)[self._mpc_steps]
        values[fields["reference"]] = self._reference.Eval(context)
        for name, port in (("heading", self._heading), ("heading_error", self._heading_error)):
            values[fields[name].start] = port.Eval(context)[0] if port.HasValue(context) else np.nan
        values[fields["footholds"]] = self._footholds.Eval(context)
        return request, surprise

    def _make_plan(self, context, discrete_state, request: MpcRequestVector, started: float) -> None:
        plan, solution = self._update.plan(request)
        update_time = time.perf_counter() - started  # its inputs' evaluation included
        self._publish(discrete_state, plan, solution.solve_time, solution.status, solution.num_variables, update_time)


__all__ = ["ConvexMpc", "MpcSolveRecord", "SolveStatus", "horizon_foot_positions", "solve_records"]
