"""FootContacts: the plant's contact forces on each foot as a vector, for a
Drake logger (the run's contact forces and points are that logger's log, in
the context)."""

from __future__ import annotations

import numpy as np
from pydrake.common.value import Value
from pydrake.multibody.plant import ContactResults
from pydrake.systems.framework import LeafSystem

from cheetah3.witness_functions import WithoutWitnessFunctions

NUM_FEET = 4
FOOT_CONTACTS_SIZE = 6 * NUM_FEET


def split_foot_contacts(log: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(forces, points), each (n, 4, 3), of a log (n, 24) of FootContacts."""
    log = np.asarray(log).reshape(-1, 2, NUM_FEET, 3)
    return log[:, 0], log[:, 1]


class FootContacts(WithoutWitnessFunctions, LeafSystem):
    """Input ports:
      contact_results (abstract ContactResults) from the MultibodyPlant.
    Output ports:
      foot_contacts (24): the total contact force of the ground on each foot
        body (world frame, N; (4, 3)), then each foot's contact point (world
        frame, m; NaN where the foot touches nothing). Computed only when
        read (by a logger, at its period).
    """

    def __init__(self, foot_body_indices):
        super().__init__()
        self._feet = {int(index): leg for leg, index in enumerate(foot_body_indices)}
        self._contact = self.DeclareAbstractInputPort("contact_results", Value(ContactResults()))
        self.DeclareVectorOutputPort(
            "foot_contacts", FOOT_CONTACTS_SIZE, self._calc_foot_contacts, {self._contact.ticket()}
        )

    def _calc_foot_contacts(self, context, output):
        results = self._contact.Eval(context)
        contacts = np.zeros((2, NUM_FEET, 3))  # forces, then points
        contacts[1] = np.nan
        feet = self._feet
        for i in range(results.num_point_pair_contacts()):
            info = results.point_pair_contact_info(i)
            # contact_force() acts on body B; the ground is the other body.
            leg, sign = feet.get(int(info.bodyB_index())), 1.0
            if leg is None:
                leg, sign = feet.get(int(info.bodyA_index())), -1.0
            if leg is not None:
                contacts[0, leg] += sign * info.contact_force()
                contacts[1, leg] = info.contact_point()
        output.SetFromVector(contacts.ravel())
