"""SnapshotPlanner: the planner process's side of AsynchronousMpc
(cheetah3.controller.asynchronous_mpc), run by PlannerProcess
(cheetah3.mpc.planner_process): from the loop's snapshot of an instant, the
reference, the footholds and then the plan that ConvexMpc would make inside
the loop from the same instant."""

from __future__ import annotations

import numpy as np

from cheetah3.controller.footstep_planner import FootstepPlanner
from cheetah3.controller.reference import ReferenceTrajectory
from cheetah3.controller_config import ControllerConfig
from cheetah3.mpc.force_planner import ForcePlan
from cheetah3.mpc.lumped_body import LumpedBody
from cheetah3.mpc.plan_update import ForcePlanUpdate
from cheetah3.robot.actuator_model import ActuatorConfig
from cheetah3.robot.robot_description import RobotDescription
from cheetah3.signals import GaitTimingVector, MpcPlanVector, MpcRequestVector, MpcSnapshotVector


class SnapshotPlanner:
    """The planner process's side of AsynchronousMpc: from a snapshot
    (MpcSnapshotVector values) the reference of ReferenceTrajectory and the
    footholds of FootstepPlanner at the snapshot's instant (those systems
    themselves, on their own contexts), then the plan of the request they
    make (ForcePlanUpdate): what ConvexMpc plans inside the loop from the
    same instant."""

    def __init__(
        self,
        description: RobotDescription,
        body: LumpedBody,
        config: ControllerConfig,
        actuators: ActuatorConfig | None = None,
    ):
        self.horizon = config.mpc.horizon
        self._update = ForcePlanUpdate(description, body, config.mpc, actuators)
        self._reference = ReferenceTrajectory.of(body, config.mpc)
        self._reference_context = self._reference.CreateDefaultContext()
        self._footsteps = FootstepPlanner(description, config.swing)
        self._footsteps_context = self._footsteps.CreateDefaultContext()

    @property
    def planner(self):
        return self._update.planner

    def plan(self, values: np.ndarray) -> tuple[np.ndarray, ForcePlan]:
        """(MpcPlanVector values, ForcePlan) of the snapshot `values`."""
        snapshot = MpcSnapshotVector(values, horizon=self.horizon)
        in_use = MpcPlanVector.of(
            horizon=self.horizon,
            time=snapshot.previous_time(),
            heading=snapshot.previous_heading(),
            heading_error=snapshot.previous_heading_error(),
        )
        for system, context, inputs in (
            (self._reference, self._reference_context, {"plan": in_use.value()}),
            (self._footsteps, self._footsteps_context, {}),
        ):
            context.SetTime(snapshot.time())
            inputs |= {
                "robot_state": snapshot.robot_state(),
                "command": snapshot.command(),
                "leg_state": snapshot.leg_state(),
                "gait_timing": snapshot.gait_timing(),
            }
            for name, value in inputs.items():
                system.GetInputPort(name).FixValue(context, value)
        request = MpcRequestVector(horizon=self.horizon)
        for name in ("time", "step", "robot_state", "contact_schedule", "previous_forces", "previous_time"):
            getattr(request, f"set_{name}")(getattr(snapshot, name)())
        request.set_previous_step(snapshot.previous_step())
        request.set_steps(GaitTimingVector(snapshot.gait_timing()).mpc_steps())
        request.set_reference(self._reference.GetOutputPort("reference").Eval(self._reference_context))
        for name in ("heading", "heading_error"):
            getattr(request, f"set_{name}")(self._reference.GetOutputPort(name).Eval(self._reference_context)[0])
        request.set_footholds(self._footsteps.GetOutputPort("footholds").Eval(self._footsteps_context))
        return self._update.plan(request)


__all__ = ["SnapshotPlanner"]
