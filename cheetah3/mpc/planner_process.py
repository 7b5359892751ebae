"""PlannerProcess: the MPC's update (ForcePlanUpdate) in a process of its
own, beside the 1 kHz control loop, as the paper's Fig. 2 runs it (and as
MIT's and OCS2's MPC / MRT splits do): the loop sends a request (the
values of what the planner's `plan` takes: an MpcRequestVector for
ForcePlanUpdate, sampled at the instant a plan is due) and goes on; the
planner answers with the plan (MpcPlanVector, stamped with the request's
time) and its solve record (MpcSolveRecordVector: solve and update times,
status, size), which the loop takes in at a later tick, never waiting.

A process, not a thread: the planner's Python would hold the interpreter's
lock for most of its 1-2 ms, and the loop would wait for it. The process
is a new interpreter (`python -m cheetah3.mpc.planner_process FD`: it
imports nothing of the program that starts it, so that any script can
start one, guarded by `if __name__ == "__main__"` or not), and the two ends
are a Unix socket pair, with multiprocessing's length-prefixed messages on
it: first the pickled (make_update, arguments, realtime priority) it builds
its update from, then a request or a reply a message, float64s. With a
priority it plans on SCHED_FIFO (cheetah3.hardware.realtime), as MIT's MPC
thread does, below the loop's, its memory not locked: a robot's computer
busy with other programs then still plans in time. The planner is stateless
(the warm start is the request's plan in use) and answers in order; when
requests come faster than it plans, it plans on the newest, and the others
are never answered (a plan made on a stale state would come later still). It
ignores SIGINT (an operator's Ctrl-C is the loop's to handle: a damped
stop) and ends when the loop's end of the socket closes.
"""

from __future__ import annotations

import contextlib
import os
import pickle
import select
import signal
import socket
import subprocess
import sys
import time
import weakref
from collections.abc import Callable
from multiprocessing.connection import Connection
from typing import Protocol

import numpy as np

from cheetah3.hardware.realtime import make_loop_realtime, run_beside_the_loop
from cheetah3.mpc.force_planner import ForcePlan
from cheetah3.signals import MpcPlanVector, MpcSolveRecordVector

_READY = b"ready"
# the planner's matrices are small: one thread each for the linear algebra
# libraries (their worker threads spin while they wait for work, and would
# run at the ordinary priority beside a real-time planner: a solve of 1 ms
# took tens while other programs were busy)
SINGLE_THREADED = {name: "1" for name in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")}
_ERROR = b"error: "


class PlannerStopped(RuntimeError):
    """The planner process has ended (or never started); the message is one line."""


def _one_line(error: BaseException) -> str:
    text = str(error).strip().splitlines()
    return f"{type(error).__name__}: {text[0]}" if text else type(error).__name__


class Planner(Protocol):
    """What a planner process runs: ForcePlanUpdate, or anything that plans
    k steps from the values of a request."""

    horizon: int

    def plan(self, values: np.ndarray) -> tuple[np.ndarray, ForcePlan]: ...


def _serve(connection: Connection) -> None:
    """The planner process: builds its update, then answers each request in
    order until the loop's end closes."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        make_update, arguments, priority = pickle.loads(connection.recv_bytes())
        update = make_update(*arguments)
        if priority:
            # without the privilege, the loop's own note says so
            make_loop_realtime(priority, lock_memory=False)
        else:
            # not real-time: a planner woken by a request must not take the loop's core
            run_beside_the_loop()
    except Exception as error:  # reported to the loop as one line
        connection.send_bytes(_ERROR + _one_line(error).encode())
        return
    connection.send_bytes(_READY)
    k = update.horizon
    record = MpcSolveRecordVector()
    while True:
        try:
            message = connection.recv_bytes()
            # plan on the newest request: the ones it overtook are stale
            # (the loop counts them as never delivered)
            while connection.poll(0.0):
                message = connection.recv_bytes()
        except (EOFError, OSError):
            return
        started = time.perf_counter()
        plan, solution = update.plan(np.frombuffer(message, dtype=np.float64).copy())
        record.set_time(MpcPlanVector(plan, horizon=k).time())
        record.set_solve_time(solution.solve_time)
        record.set_status(solution.status)
        record.set_num_variables(solution.num_variables)
        record.set_update_time(time.perf_counter() - started)
        try:
            connection.send_bytes(np.concatenate([plan, record.value()]).tobytes())
        except (BrokenPipeError, OSError):
            return


class PlannerProcess:
    """The loop's end of a planner process (see the module docstring).

    `make_update(*arguments)` builds the planner in the new process (an
    importable callable and picklable arguments: the process is a new
    interpreter, not a fork, so that it shares nothing with the loop's
    threads): an object with `horizon` and `plan(values)` -> (MpcPlanVector
    values, ForcePlan), as ForcePlanUpdate. The constructor waits for it to be
    ready, up to
    `start_timeout` seconds; PlannerStopped (one line) if it fails to start.
    `realtime_priority`: the SCHED_FIFO priority it plans at (0: ordinary).
    """

    def __init__(
        self,
        make_update: Callable[..., Planner],
        arguments: tuple,
        horizon: int,
        start_timeout: float = 120.0,
        realtime_priority: int = 0,
    ):
        ours, theirs = socket.socketpair(socket.AF_UNIX, socket.SOCK_STREAM)
        self._connection = Connection(ours.detach())
        child = theirs.detach()
        try:
            self._process = subprocess.Popen(
                [sys.executable, "-m", "cheetah3.mpc.planner_process", str(child)],
                pass_fds=(child,),
                env=os.environ | SINGLE_THREADED,
            )
        finally:
            os.close(child)
        self._closer = weakref.finalize(self, PlannerProcess._shut_down, self._connection, self._process)
        # whether a reply waits, asked every tick: one poll object, made once
        # (the connection's own poll makes a selector each call: 3 us, 14
        # us on a loaded machine, against 0.4)
        self._replies_waiting = select.poll()
        self._replies_waiting.register(self._connection.fileno(), select.POLLIN)
        self._connection.send_bytes(pickle.dumps((make_update, arguments, realtime_priority)))
        self.horizon = horizon
        self._plan_size = MpcPlanVector.size(horizon)
        if not self._connection.poll(start_timeout):
            self.close()
            raise PlannerStopped(f"MPC planner process: not ready within {start_timeout:.0f} s")
        try:
            message = self._connection.recv_bytes()
        except (EOFError, OSError):
            self.close()
            raise PlannerStopped(
                f"MPC planner process: ended while starting (exit code {self._process.poll()})"
            ) from None
        if message != _READY:
            self.close()
            raise PlannerStopped(f"MPC planner process: {message.removeprefix(_ERROR).decode()}")

    @property
    def pid(self) -> int | None:
        return self._process.pid

    @property
    def exit_code(self) -> int | None:
        """The process's exit status (negative: the signal that ended it);
        None while it runs."""
        return self._process.poll()

    def request(self, request: np.ndarray) -> bool:
        """Sends a request (MpcRequestVector values); False if the planner
        has stopped (its end of the pipe closed, or this one: nothing sent).
        The handle keeps no flag of its own: whether the planner answers is
        the pipe's state, asked anew each call, and the fault it leads to is
        the caller's to keep (AsynchronousMpc's link state, in its context)."""
        try:
            self._connection.send_bytes(np.ascontiguousarray(request, dtype=np.float64).tobytes())
        except (BrokenPipeError, ConnectionResetError, OSError):
            return False
        return True

    def arrived(self, timeout: float = 0.0) -> list[tuple[np.ndarray, MpcSolveRecordVector]]:
        """The replies that have arrived, oldest first, each (MpcPlanVector
        values, its MpcSolveRecordVector), waiting up to `timeout` s for the
        first (0: never waits). PlannerStopped once the process has ended."""
        replies = []
        ended = False
        try:
            while self._replies_waiting.poll(1e3 * timeout if not replies else 0.0):
                values = np.frombuffer(self._connection.recv_bytes(), dtype=np.float64)
                replies.append((values[: self._plan_size], MpcSolveRecordVector(values[self._plan_size :].copy())))
        except (EOFError, OSError):  # its end closed (it exited), or this one (closed)
            ended = True
            # its end closes as it exits: give it a moment to be reaped, for its exit status
            with contextlib.suppress(subprocess.TimeoutExpired):
                self._process.wait(timeout=0.05)
        if ended and not replies:
            raise PlannerStopped(f"the MPC planner process has ended (exit code {self._process.poll()})")
        return replies

    def close(self) -> None:
        """Ends the process (closing its pipe ends it; then it is waited for,
        or killed); later requests return False, and `arrived` raises
        PlannerStopped."""
        self._closer()

    @staticmethod
    def _shut_down(connection: Connection, process: subprocess.Popen) -> None:
        connection.close()
        try:
            process.wait(timeout=2.0)
        except subprocess.TimeoutExpired:
            process.kill()
            process.wait(timeout=2.0)


__all__ = ["PlannerProcess", "PlannerStopped"]

if __name__ == "__main__":
    _serve(Connection(int(sys.argv[1])))
