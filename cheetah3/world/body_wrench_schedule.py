"""BodyWrenchSchedule: scheduled pushes on a body (kicks, disturbances).

A push may be drawn anew for each run: its start uniformly within a window,
its direction reversed in half the runs. The draws come from the Drake
context's random state (a RandomSource the schedule reads, drawn once per
run by `SetRandomContext`), so that one built diagram gives each seed its
own kick, as Drake's RandomSimulation and MonteCarloSimulation expect.
"""

from __future__ import annotations

import dataclasses

import numpy as np
from pydrake.common import RandomDistribution
from pydrake.common.value import Value
from pydrake.multibody.math import SpatialForce
from pydrake.multibody.plant import ExternallyAppliedSpatialForce
from pydrake.systems.framework import Diagram, DiagramBuilder, LeafSystem
from pydrake.systems.primitives import RandomSource

from cheetah3.witness_functions import WithoutWitnessFunctions

# uniform draws per push: its start within the window, its direction
DRAWS_PER_WRENCH = 2
# a RandomSource drawn at the start of a run and not again within any run
ONCE_PER_RUN = 1e9  # s


@dataclasses.dataclass
class BodyWrench:
    """A force (N) and torque (N m) in world coordinates, applied at the body
    origin from `start` for `duration` seconds. With a `window` (earliest,
    latest start, s) the start is drawn per run within it instead; with
    `random_direction` the force and torque are reversed in half the runs."""

    start: float
    duration: float
    force: np.ndarray
    torque: np.ndarray
    window: tuple[float, float] | None = None
    random_direction: bool = False

    @property
    def is_drawn(self) -> bool:
        return self.window is not None or self.random_direction

    def drawn(self, start_draw: float, direction_draw: float) -> BodyWrench:
        """This push for one run, from two uniform draws in [0, 1)."""
        start = self.start if self.window is None else self.window[0] + start_draw * (self.window[1] - self.window[0])
        sign = -1.0 if self.random_direction and direction_draw < 0.5 else 1.0
        return BodyWrench(start, self.duration, sign * np.asarray(self.force), sign * np.asarray(self.torque))


class BodyWrenchSchedule(WithoutWitnessFunctions, LeafSystem):
    """Input ports (only when a push is drawn per run):
      draws (2 per push): uniform draws in [0, 1), constant over a run.
    Output ports:
      applied_spatial_force (abstract list[ExternallyAppliedSpatialForce]):
        the wrenches active now, for MultibodyPlant's
        applied_spatial_force input.
    """

    def __init__(self, body_index, wrenches: list[BodyWrench]):
        super().__init__()
        self._body_index = body_index
        self._wrenches = list(wrenches)
        self._draws = None
        prerequisites = {self.time_ticket()}
        if any(wrench.is_drawn for wrench in self._wrenches):
            self._draws = self.DeclareVectorInputPort("draws", DRAWS_PER_WRENCH * len(self._wrenches))
            prerequisites.add(self._draws.ticket())
        self.DeclareAbstractOutputPort(
            "applied_spatial_force",
            lambda: Value[list[ExternallyAppliedSpatialForce]]([]),
            self._calc_forces,
            prerequisites_of_calc=prerequisites,
        )

    def wrenches(self, context) -> list[BodyWrench]:
        """The pushes of this run (their draws taken)."""
        if self._draws is None:
            return self._wrenches
        draws = self._draws.Eval(context).reshape(-1, DRAWS_PER_WRENCH)
        return [wrench.drawn(*draw) if wrench.is_drawn else wrench for wrench, draw in zip(self._wrenches, draws)]

    def _calc_forces(self, context, output):
        t = context.get_time()
        forces = []
        for wrench in self.wrenches(context):
            if wrench.start <= t < wrench.start + wrench.duration:
                applied = ExternallyAppliedSpatialForce()
                applied.body_index = self._body_index
                applied.p_BoBq_B = np.zeros(3)
                applied.F_Bq_W = SpatialForce(tau=np.asarray(wrench.torque, float), f=np.asarray(wrench.force, float))
                forces.append(applied)
        output.set_value(forces)


class DrawnBodyWrenches(Diagram):
    """A BodyWrenchSchedule with the RandomSource of its draws (when a push
    is drawn per run). Output port: applied_spatial_force, as the schedule's."""

    def __init__(self, body_index, wrenches: list[BodyWrench]):
        super().__init__()
        builder = DiagramBuilder()
        self.schedule = builder.AddNamedSystem("schedule", BodyWrenchSchedule(body_index, wrenches))
        if self.schedule.num_input_ports():
            draws = builder.AddNamedSystem(
                "draws",
                RandomSource(RandomDistribution.kUniform, DRAWS_PER_WRENCH * len(wrenches), ONCE_PER_RUN),
            )
            builder.Connect(draws.get_output_port(), self.schedule.get_input_port())
        builder.ExportOutput(self.schedule.get_output_port(), "applied_spatial_force")
        builder.BuildInto(self)
