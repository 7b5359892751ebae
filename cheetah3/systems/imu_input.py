"""ImuInput: an IMU driver behind the same output port as the simulated IMU.

Every period it calls `read()`, which returns the 10-vector sample
(quaternion w, x, y, z; body angular velocity; body specific force) of a real
IMU driver or of the hardware-in-the-loop rig, and holds it. A read that
fails or returns a wrong size holds the last sample and is counted.

Output ports:
  imu (10): see cheetah3.systems.simulated_sensors.
"""

import logging

import numpy as np
from pydrake.systems.framework import BasicVector, LeafSystem

from cheetah3.systems.simulated_sensors import IMU_SIZE

LOGGER = logging.getLogger("cheetah3.imu")


class ImuInput(LeafSystem):
    def __init__(self, read, period: float):
        super().__init__()
        self._read = read
        self.failed_reads = 0
        initial = np.zeros(IMU_SIZE)
        initial[0] = 1.0
        self._state = self.DeclareDiscreteState(BasicVector(initial))
        self.DeclarePeriodicDiscreteUpdateEvent(period, 0.0, self._sample)
        self.DeclareInitializationDiscreteUpdateEvent(self._sample)
        self.DeclareStateOutputPort("imu", self._state)

    def _sample(self, context, discrete_state):
        try:
            sample = np.asarray(self._read(), dtype=float)
            if sample.shape != (IMU_SIZE,):
                raise ValueError(f"an IMU sample has {IMU_SIZE} values, got shape {sample.shape}")
        except Exception as error:  # a driver error must not stop the loop
            self.failed_reads += 1
            if self.failed_reads == 1:
                LOGGER.warning("IMU read failed (%s); holding the last sample", error)
            return
        discrete_state.get_mutable_vector(self._state).set_value(sample)
