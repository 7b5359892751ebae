"""ImuInput: an IMU driver behind the same output port as the simulated IMU.

Every period it calls `read()`, which returns the sample (ImuSampleVector:
quaternion w, x, y, z; body angular velocity; body specific force) of a real
IMU driver or of the hardware-in-the-loop rig, and holds it. A read that
fails or returns a wrong size holds the last sample and is counted, in the
context.

Output ports:
  imu (ImuSampleVector): see cheetah3.world.simulated_sensors.
State: the sample; the failed reads (a count).
"""

import logging

import numpy as np
from pydrake.systems.framework import BasicVector, EventStatus, LeafSystem

from cheetah3.signals import ImuSampleVector
from cheetah3.witness_functions import WithoutWitnessFunctions

LOGGER = logging.getLogger("cheetah3.imu")
IMU_SIZE = ImuSampleVector.size()


class ImuInput(WithoutWitnessFunctions, LeafSystem):
    def __init__(self, read, period: float):
        super().__init__()
        self._read = read
        initial = ImuSampleVector.of(quaternion=[1.0, 0.0, 0.0, 0.0])
        self._sample_index = self.DeclareDiscreteState(BasicVector(initial.value()))
        self._failed_index = self.DeclareDiscreteState(1)
        self.DeclarePeriodicDiscreteUpdateEvent(period, 0.0, self._sample)
        self.DeclareInitializationDiscreteUpdateEvent(self._sample)
        self.DeclareStateOutputPort("imu", self._sample_index)

    def failed_reads(self, root_context) -> int:
        """How many reads failed, in the root context."""
        return int(self.GetMyContextFromRoot(root_context).get_discrete_state(self._failed_index).GetAtIndex(0))

    def _sample(self, context, discrete_state):
        try:
            sample = np.asarray(self._read(), dtype=float)
            if sample.shape != (IMU_SIZE,):
                raise ValueError(f"an IMU sample has {IMU_SIZE} values, got shape {sample.shape}")
        except Exception as error:  # a driver error must not stop the loop
            failed = discrete_state.get_mutable_value(self._failed_index)
            failed[0] += 1
            if failed[0] == 1:
                LOGGER.warning("IMU read failed (%s); holding the last sample", error)
            return EventStatus.Succeeded()
        discrete_state.get_mutable_value(self._sample_index)[:] = sample
        return EventStatus.Succeeded()
