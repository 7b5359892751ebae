"""The run loop's clocks: how a run advances its simulator.

SimulationClock advances as fast as the machine goes (or at the wall
clock's rate, for a live operator or view). HardwareClock runs one control
period at a time, each tick started at its own deadline on the wall clock
(a late tick starts at once, and the loop does not run the ticks it owes
back to back), and times every tick into arrays allocated once.
"""

from __future__ import annotations

import time
from collections.abc import Callable

import numpy as np
from pydrake.systems.analysis import Simulator

from cheetah3.hardware.loop_timing import SPIN, LoopTiming, TickLog, wait_until
from cheetah3.hardware.realtime import is_realtime


class SimulationClock:
    """Advances in one stretch to each time asked for."""

    def __init__(self, real_time: bool = False):
        self.real_time = real_time

    def prepare(self, simulator: Simulator) -> None:
        if self.real_time:
            simulator.set_target_realtime_rate(1.0)

    def advance_to(self, simulator: Simulator, t: float) -> None:
        simulator.AdvanceTo(t)

    def timing(self, root_context) -> LoopTiming | None:
        return None


class HardwareClock:
    """Ticks of `period` at their deadlines; `exchange_waits(root_context)`
    is a view of the emulated motors' share of the last tick (0 on a robot)
    and the time it then waited for the motors' replies (made once a run,
    read after every tick), and
    `exchange_durations(root_context)` every exchange's duration, for the
    timing statistics (HardwareStation's)."""

    def __init__(
        self,
        period: float,
        duration: float,
        stop_duration: float,
        exchange_waits: Callable[[object], tuple[float, float]],
        exchange_durations: Callable[[object], np.ndarray],
    ):
        self.period = period
        stop_ticks = int(np.ceil((stop_duration + 0.1) / period)) + 3
        self.ticks = TickLog(int(np.ceil(duration / period - 1e-9)) + stop_ticks + 1)
        self._exchange_waits = exchange_waits
        self._exchange_durations = exchange_durations
        self.tick = 0
        self.start = time.perf_counter()
        self._spin = SPIN
        self._waits = np.zeros(2)  # the last exchange's, a view into the run's context once prepared

    def prepare(self, simulator: Simulator) -> None:
        self._waits = self._exchange_waits(simulator.get_context())
        self.start = time.perf_counter()
        # a real-time loop sleeps to its deadlines; an ordinary one spins their last 0.2 ms
        self._spin = 0.0 if is_realtime() else SPIN

    def _advance_one(self, simulator: Simulator, until: float) -> None:
        self.tick += 1
        wait_until(self.start + (self.tick - 1) * self.period, self._spin)
        tick_start = time.perf_counter()
        simulator.AdvanceTo(until)
        step = time.perf_counter() - tick_start
        device, reply_wait = self._waits
        self.ticks.record(tick_start, step, device, reply_wait)

    def advance_to(self, simulator: Simulator, t: float) -> None:
        """Tick by tick up to `t`."""
        while self.tick * self.period < t - 1e-9:
            self._advance_one(simulator, min((self.tick + 1) * self.period, t))

    def run_until_stopped(self, simulator: Simulator, stopped: Callable[[], bool], stop_duration: float) -> None:
        """Runs the loop, paced, through a damped stop of `stop_duration` (on
        the wall clock) and until `stopped()` (out of motor mode), then one
        tick more (the exit-motor-mode frames go out)."""
        self.start = time.perf_counter() - self.tick * self.period  # a late end does not rush its ticks
        for _ in range(int(np.ceil((stop_duration + 0.1) / self.period)) + 2):
            was_stopped = stopped()
            self._advance_one(simulator, simulator.get_context().get_time() + self.period)
            if was_stopped:
                self._advance_one(simulator, simulator.get_context().get_time() + self.period)
                return

    def timing(self, root_context) -> LoopTiming:
        return self.ticks.timing(self._exchange_durations(root_context)[2:], self.period)


__all__ = ["SimulationClock", "HardwareClock"]
