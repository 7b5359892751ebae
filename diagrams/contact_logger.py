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
    each foot body (world frame, N) and the contact point, into arrays
    allocated once for `capacity` samples (the last ones kept past it);
    `times`, `forces` (n, 4, 3) and `points` (n, 4, 3) hold them.
    """

    def __init__(self, foot_body_indices, period: float, capacity: int = 100_000):
        super().__init__()
        self._feet = {int(index): leg for leg, index in enumerate(foot_body_indices)}
        self._contact = self.DeclareAbstractInputPort("contact_results", Value(ContactResults()))
        self.DeclarePeriodicPublishEvent(period, 0.0, self._record)
        # written through at once (np.full), so that memory does not grow as they fill
        self._times = np.full(capacity, 0.0)
        self._forces = np.full((capacity, len(self._feet), 3), 0.0)
        self._points = np.full((capacity, len(self._feet), 3), 0.0)
        self._count = 0

    def _record(self, context):
        results = self._contact.Eval(context)
        row = self._count % len(self._times)
        forces, points = self._forces[row], self._points[row]
        forces[:] = 0.0
        points[:] = np.nan
        for i in range(results.num_point_pair_contacts()):
            info = results.point_pair_contact_info(i)
            # contact_force() acts on body B; the ground is the other body.
            for body, sign in ((info.bodyB_index(), 1.0), (info.bodyA_index(), -1.0)):
                leg = self._feet.get(int(body))
                if leg is not None:
                    forces[leg] += sign * info.contact_force()
                    points[leg] = info.contact_point()
        self._times[row] = context.get_time()
        self._count += 1

    def _ordered(self, values: np.ndarray) -> np.ndarray:
        capacity = len(self._times)
        if self._count <= capacity:
            return values[: self._count].copy()
        start = self._count % capacity
        return np.concatenate([values[start:], values[:start]])

    @property
    def times(self) -> np.ndarray:
        return self._ordered(self._times)

    @property
    def forces(self) -> np.ndarray:
        return self._ordered(self._forces)

    @property
    def points(self) -> np.ndarray:
        return self._ordered(self._points)
