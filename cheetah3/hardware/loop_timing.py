"""The hardware control loop's pacing and timing statistics: LoopTiming (the
periods, exchange times and misses of a run), TickLog (the per-tick record it
is computed from, preallocated) and wait_until (sleep, then spin, to a
deadline). The run loop (diagrams.run_clock) paces and times a hardware run
with them.
"""

import dataclasses
import time

import numpy as np


@dataclasses.dataclass
class LoopTiming:
    """Control-loop statistics (s) of the run loop, which paces the ticks
    itself: the period between tick starts, the time in the CAN exchange,
    and how many periods exceeded 1.5 x the nominal one.

    In emulation in the host's process the motors' side (the emulated
    boards and the plant, which a robot's motor controllers would run on
    their own) is timed inside the exchange: emulator_p50 is its median, and
    host_period_p50 / p99 and host_missed_deadlines are the periods with the
    emulator's time taken out: the loop on a robot (with the emulator in a
    process of its own, or on a robot, they are the periods).
    host_compute_p50 / p99 are what the host computed per tick: the tick's
    whole step (every system of the controller diagram, the exchange's
    codec), less the emulator's time and less the time spent waiting for
    the motors' replies after sending (reply_wait_p50 its median: on a
    robot the motors' answer, with an emulator process the emulator's)."""

    period_p50: float
    period_p99: float
    period_max: float
    exchange_p50: float
    exchange_p99: float
    missed_deadlines: int
    ticks: int
    emulator_p50: float = 0.0
    host_compute_p50: float = 0.0
    host_compute_p99: float = 0.0
    host_period_p50: float = 0.0
    host_period_p99: float = 0.0
    host_missed_deadlines: int = 0
    reply_wait_p50: float = 0.0

    def as_dict(self) -> dict:
        return dataclasses.asdict(self)


class TickLog:
    """Per tick of the run loop, in arrays allocated once: when it started
    (s), how long its step took, the emulator's time inside it, and the
    time then spent waiting for the replies."""

    def __init__(self, capacity: int):
        # written through at once (np.full), so that memory does not grow as they fill
        self.starts = np.full(capacity, 0.0)
        self.steps = np.full(capacity, 0.0)
        self.device = np.full(capacity, 0.0)
        self.reply_wait = np.full(capacity, 0.0)
        self.count = 0

    def record(self, start: float, step: float, device: float, reply_wait: float = 0.0) -> None:
        if self.count < len(self.starts):
            i = self.count
            self.starts[i], self.steps[i], self.device[i], self.reply_wait[i] = start, step, device, reply_wait
            self.count += 1

    def timing(self, exchanges: np.ndarray, nominal: float, skip: int = 2) -> LoopTiming:
        """The statistics of the ticks after the first `skip` (the start-up)."""
        starts = self.starts[skip : self.count]
        periods = np.diff(starts) if len(starts) > 1 else np.array([nominal])
        device = self.device[skip + 1 : self.count]
        waits = self.reply_wait[skip : self.count]
        host_compute = self.steps[skip : self.count] - self.device[skip : self.count] - waits
        host_periods = periods - device
        exchanges = exchanges if len(exchanges) else np.zeros(1)
        host_compute = host_compute if len(host_compute) else np.zeros(1)
        return LoopTiming(
            float(np.median(periods)),
            float(np.percentile(periods, 99)),
            float(np.max(periods)),
            float(np.median(exchanges)),
            float(np.percentile(exchanges, 99)),
            int(np.sum(periods > 1.5 * nominal)),
            len(starts),
            float(np.median(device)) if len(device) else 0.0,
            float(np.median(host_compute)),
            float(np.percentile(host_compute, 99)),
            float(np.median(host_periods)),
            float(np.percentile(host_periods, 99)),
            int(np.sum(host_periods > 1.5 * nominal)),
            float(np.median(waits)) if len(waits) else 0.0,
        )


SPIN = 2e-4  # s an ordinary thread spins before its deadline


def wait_until(deadline: float, spin: float = SPIN) -> None:
    """Sleeps until `spin` before `deadline` (perf_counter s), then spins:
    the OS wakes an ordinary sleeper late by 50-100 us on these machines. A
    SCHED_FIFO thread (cheetah3.hardware.realtime) is woken within about
    0.1 ms with no timer slack, and spins not at all (spin=0): the 20 % of a
    core that spinning at 1 kHz took is the planner's and the emulator's."""
    remaining = deadline - time.perf_counter()
    if remaining > spin + 1e-4:
        time.sleep(remaining - spin)
    while time.perf_counter() < deadline:
        pass


__all__ = [
    "wait_until",
    "LoopTiming",
    "TickLog",
]
