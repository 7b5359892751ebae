"""ImuInput: an IMU driver behind the same output port as the simulated IMU.

Every period it calls `read()`, which returns the sample (ImuSampleVector:
quaternion w, x, y, z; body angular velocity; body specific force) of a real
IMU driver or of the hardware-in-the-loop rig, and holds it. A read that
fails or returns a wrong size holds the last sample and is counted, in the
context, and the time of the first such read is kept (`lost_since`): the
loop's supervisor trips on it (CanLegHardware's imu_lost_since), so that a
robot whose IMU stops (the VectorNav driver's reads fail once it has sent
no good packet for 25 ms) damps to a stop instead of walking on a held
sample. The initialization waits for the first sample, up to
`first_sample_timeout` s of wall time: an IMU that starts sending after the
loop (an emulator's VectorNav, a serial port just opened) is not taken for a
lost one, and the loop does not start on the level placeholder sample.

Output ports:
  imu (ImuSampleVector): see cheetah3.world.simulated_sensors.
  lost_since (1): the run's time (s) of the first read that failed; NaN
    while none has.
State: the sample; the failed reads (a count); lost_since.
"""

import logging
import math
import time

import numpy as np
from pydrake.systems.framework import BasicVector, EventStatus, LeafSystem

from cheetah3.signals import ImuSampleVector
from cheetah3.witness_functions import WithoutWitnessFunctions

LOGGER = logging.getLogger("cheetah3.imu")
IMU_SIZE = ImuSampleVector.size()
FIRST_SAMPLE_TIMEOUT = 1.0  # s of wall time the initialization waits for the IMU's first sample


class ImuInput(WithoutWitnessFunctions, LeafSystem):
    def __init__(self, read, period: float, first_sample_timeout: float = FIRST_SAMPLE_TIMEOUT):
        super().__init__()
        self._read = read
        self._first_sample_timeout = first_sample_timeout
        initial = ImuSampleVector.of(quaternion=[1.0, 0.0, 0.0, 0.0])
        self._sample_index = self.DeclareDiscreteState(BasicVector(initial.value()))
        self._failed_index = self.DeclareDiscreteState(1)
        self._lost_index = self.DeclareDiscreteState(BasicVector([np.nan]))
        self.DeclarePeriodicDiscreteUpdateEvent(period, 0.0, self._sample)
        self.DeclareInitializationDiscreteUpdateEvent(self._first_sample)
        self.DeclareStateOutputPort("imu", self._sample_index)
        self.DeclareStateOutputPort("lost_since", self._lost_index)

    def failed_reads(self, root_context) -> int:
        """How many reads failed, in the root context."""
        return int(self.GetMyContextFromRoot(root_context).get_discrete_state(self._failed_index).GetAtIndex(0))

    def _first_sample(self, context, discrete_state):
        deadline = time.monotonic() + self._first_sample_timeout
        sample, error = self._read_sample()
        while error is not None and time.monotonic() < deadline:
            time.sleep(1e-3)
            sample, error = self._read_sample()
        return self._take(context, discrete_state, sample, error)

    def _sample(self, context, discrete_state):
        sample, error = self._read_sample()
        return self._take(context, discrete_state, sample, error)

    def _read_sample(self) -> tuple[np.ndarray | None, Exception | None]:
        try:
            sample = np.asarray(self._read(), dtype=float)
            if sample.shape != (IMU_SIZE,):
                raise ValueError(f"an IMU sample has {IMU_SIZE} values, got shape {sample.shape}")
        except Exception as error:  # a driver error must not stop the loop
            return None, error
        return sample, None

    def _take(self, context, discrete_state, sample: np.ndarray | None, error: Exception | None):
        if error is None:
            discrete_state.get_mutable_value(self._sample_index)[:] = sample
            return EventStatus.Succeeded()
        failed = discrete_state.get_mutable_value(self._failed_index)
        failed[0] += 1
        if failed[0] == 1:
            LOGGER.warning("IMU read failed (%s); holding the last sample", error)
        lost = discrete_state.get_mutable_value(self._lost_index)
        if math.isnan(lost[0]):
            lost[0] = context.get_time()
        return EventStatus.Succeeded()
