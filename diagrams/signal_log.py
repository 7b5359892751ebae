"""SignalLog: one logger for many vector output ports, sampled together.

Each of Drake's loggers (VectorLogSink) is a system that the simulator
visits on every step, whether or not it samples then: its next event time is
worked out, its events merged into the step's. A run logs a dozen signals at
its log period; logged through one Multiplexer into one VectorLogSink they
cost the simulator one logger (the multiplexer is evaluated only when the
logger samples) and are recorded alike, the same samples at the same times.

`signal(name)` is a LoggedSignal: the rows of one port in the shared log,
with the logger's own calls (FindLog(root_context) gives an object with
sample_times() and data(), as Drake's VectorLog does) and Eval(root_context),
the logged port's value now.
"""

from __future__ import annotations

import numpy as np
from pydrake.systems.framework import DiagramBuilder, OutputPort
from pydrake.systems.primitives import LogVectorOutput, Multiplexer


class LoggedRows:
    """What FindLog gives: the samples of one signal in the shared log, as
    Drake's VectorLog gives them (times (n,), data (size, n))."""

    def __init__(self, log, rows: slice):
        self._log = log
        self._rows = rows

    def sample_times(self) -> np.ndarray:
        return self._log.sample_times()

    def num_samples(self) -> int:
        return self._log.num_samples()

    def data(self) -> np.ndarray:
        return self._log.data()[self._rows]


class LoggedSignal:
    """One logged output port (`port`, whose system is in the diagram the
    logger is) and its rows in the shared logger (`sink`)."""

    def __init__(self, sink, port: OutputPort, rows: slice):
        self.sink = sink
        self.port = port
        self._rows = rows

    def FindLog(self, root_context) -> LoggedRows:
        """The signal's samples in the logger's log of `root_context`."""
        return LoggedRows(self.sink.FindLog(root_context), self._rows)

    def Eval(self, root_context) -> np.ndarray:
        """The logged port's value in `root_context` (not a sample: now)."""
        return self.port.Eval(self.port.get_system().GetMyContextFromRoot(root_context))


class SignalLog:
    """One VectorLogSink (named `name`) of `ports` (name -> vector output
    port of a system in `builder`), sampled every `period` seconds."""

    def __init__(self, builder: DiagramBuilder, ports: dict[str, OutputPort], period: float, name: str = "signal_log"):
        sizes = [port.size() for port in ports.values()]
        stacked = builder.AddNamedSystem(f"{name}_inputs", Multiplexer(sizes))
        for index, port in enumerate(ports.values()):
            builder.Connect(port, stacked.get_input_port(index))
        self.sink = LogVectorOutput(stacked.get_output_port(), builder, period)
        self.sink.set_name(name)
        self._signals = {}
        start = 0
        for signal, port in ports.items():
            self._signals[signal] = LoggedSignal(self.sink, port, slice(start, start + port.size()))
            start += port.size()

    def signal(self, name: str) -> LoggedSignal:
        return self._signals[name]


__all__ = ["SignalLog", "LoggedSignal", "LoggedRows"]
