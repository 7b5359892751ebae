"""FootContactLogger: samples the plant's contact forces on each foot."""

from __future__ import annotations

import numpy as np
from pydrake.common.value import Value
from pydrake.multibody.plant import ContactResults
from pydrake.systems.framework import LeafSystem


class FootContactLogger(LeafSystem):
    """Input ports:
      contact_results (abstract ContactResults) from the MultibodyPlant.

    Every `period` seconds it records the total contact force of the ground on
    each foot body (world frame, N) and the contact point; `times`, `forces`
    (n, 4, 3) and `points` (n, 4, 3) hold them.
    """

    def __init__(self, foot_body_indices, period: float):
        super().__init__()
        self._feet = {int(index): leg for leg, index in enumerate(foot_body_indices)}
        self._contact = self.DeclareAbstractInputPort("contact_results", Value(ContactResults()))
        self.DeclarePeriodicPublishEvent(period, 0.0, self._record)
        self.times: list[float] = []
        self._forces: list[np.ndarray] = []
        self._points: list[np.ndarray] = []

    def _record(self, context):
        results = self._contact.Eval(context)
        forces = np.zeros((len(self._feet), 3))
        points = np.full((len(self._feet), 3), np.nan)
        for i in range(results.num_point_pair_contacts()):
            info = results.point_pair_contact_info(i)
            # contact_force() acts on body B; the ground is the other body.
            for body, sign in ((info.bodyB_index(), 1.0), (info.bodyA_index(), -1.0)):
                leg = self._feet.get(int(body))
                if leg is not None:
                    forces[leg] += sign * info.contact_force()
                    points[leg] = info.contact_point()
        self.times.append(context.get_time())
        self._forces.append(forces)
        self._points.append(points)

    @property
    def forces(self) -> np.ndarray:
        return np.array(self._forces).reshape(-1, len(self._feet), 3)

    @property
    def points(self) -> np.ndarray:
        return np.array(self._points).reshape(-1, len(self._feet), 3)
