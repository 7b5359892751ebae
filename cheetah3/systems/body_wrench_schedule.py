"""BodyWrenchSchedule: scheduled pushes on a body (kicks, disturbances)."""

from __future__ import annotations

import dataclasses

import numpy as np
from pydrake.common.value import Value
from pydrake.multibody.math import SpatialForce
from pydrake.multibody.plant import ExternallyAppliedSpatialForce
from pydrake.systems.framework import LeafSystem


@dataclasses.dataclass
class BodyWrench:
    """A force (N) and torque (N m) in world coordinates, applied at the body
    origin from `start` for `duration` seconds."""

    start: float
    duration: float
    force: np.ndarray
    torque: np.ndarray


class BodyWrenchSchedule(LeafSystem):
    """Output ports:
    applied_spatial_force (abstract list[ExternallyAppliedSpatialForce]):
      the wrenches active now, for MultibodyPlant's
      applied_spatial_force input.
    """

    def __init__(self, body_index, wrenches: list[BodyWrench]):
        super().__init__()
        self._body_index = body_index
        self._wrenches = list(wrenches)
        self.DeclareAbstractOutputPort(
            "applied_spatial_force",
            lambda: Value[list[ExternallyAppliedSpatialForce]]([]),
            self._calc_forces,
            prerequisites_of_calc={self.time_ticket()},
        )

    def _calc_forces(self, context, output):
        t = context.get_time()
        forces = []
        for wrench in self._wrenches:
            if wrench.start <= t < wrench.start + wrench.duration:
                applied = ExternallyAppliedSpatialForce()
                applied.body_index = self._body_index
                applied.p_BoBq_B = np.zeros(3)
                applied.F_Bq_W = SpatialForce(tau=np.asarray(wrench.torque, float), f=np.asarray(wrench.force, float))
                forces.append(applied)
        output.set_value(forces)
