"""The real-time hygiene of a robot's control loop, as MIT's host code keeps
it (SCHED_FIFO priority 49, memory locked): the loop's thread runs before
any ordinary process, so that another program on the robot's computer (a
planner process, a logger, a simulation) cannot hold it up, and its pages
stay in memory. It also asks for 1 ns of timer slack, so that its sleeps
end on time (the kernel's default 50 us of slack otherwise).

The loop sleeps between ticks (it spins only the last 0.2 ms), so a
SCHED_FIFO loop leaves the processor to others most of each period, and the
kernel's real-time throttling never has to step in.

Needs the privilege to (root, or CAP_SYS_NICE and CAP_IPC_LOCK); without
it the loop runs at its ordinary priority, and the caller says so in one
line.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import os

LOOP_PRIORITY = 49  # SCHED_FIFO priority of MIT's control loop
_MCL_CURRENT, _MCL_FUTURE = 1, 2
_PR_SET_TIMERSLACK = 29


def _libc():
    return ctypes.CDLL(ctypes.util.find_library("c") or "libc.so.6", use_errno=True)


def make_loop_realtime(priority: int = LOOP_PRIORITY, lock_memory: bool = True) -> list[str]:
    """Puts the calling thread on SCHED_FIFO at `priority` (1-99), locks the
    process's memory (`lock_memory`) and sets 1 ns of timer slack; what
    could not be done, one line each (empty: all of it).

    A process that allocates much as it goes (a planner: numpy's arrays and
    the solver's workspace, a few hundred kB a solve) is better left
    unlocked: with every new page locked as it is mapped, the Mini
    Cheetah's standing MPC update took 8.8 ms instead of 6.1."""
    if not 1 <= priority <= 99:
        raise ValueError(f"realtime priority: SCHED_FIFO takes 1 to 99, got {priority}")
    failures = []
    if not hasattr(os, "sched_setscheduler"):
        return ["real-time scheduling: this platform has no SCHED_FIFO"]
    try:
        # the processes it starts (the planner) run at the ordinary priority
        os.sched_setscheduler(0, os.SCHED_FIFO | os.SCHED_RESET_ON_FORK, os.sched_param(priority))
    except OSError as error:
        failures.append(f"SCHED_FIFO priority {priority}: {error.strerror} (needs root or CAP_SYS_NICE)")
    libc = _libc()
    if lock_memory and libc.mlockall(_MCL_CURRENT | _MCL_FUTURE) != 0:
        failures.append(f"locking memory: {os.strerror(ctypes.get_errno())} (needs root or CAP_IPC_LOCK)")
    if libc.prctl(_PR_SET_TIMERSLACK, 1, 0, 0, 0) != 0:
        failures.append(f"timer slack: {os.strerror(ctypes.get_errno())}")
    return failures


def run_beside_the_loop() -> bool:
    """The calling process on SCHED_BATCH, for a process that serves a
    control loop on the same machine without real-time priority (the MPC's
    planner, the emulated robot): the scheduler then never lets it preempt
    the loop that wakes it (on the ordinary policy a planner woken by the
    loop's request took the loop's core for its solve: one request in ten
    kept the loop 1.3 ms or more in the write), and it still has its share
    of the machine. Whether the policy was set."""
    if not hasattr(os, "SCHED_BATCH"):
        return False
    try:
        os.sched_setscheduler(0, os.SCHED_BATCH, os.sched_param(0))
    except OSError:
        return False
    return True


def is_realtime() -> bool:
    """Whether the calling thread runs on SCHED_FIFO or SCHED_RR."""
    if not hasattr(os, "sched_getscheduler"):
        return False
    return os.sched_getscheduler(0) & ~os.SCHED_RESET_ON_FORK in (os.SCHED_FIFO, os.SCHED_RR)


def scheduling_policy() -> str:
    """The calling thread's policy and priority, e.g. 'SCHED_FIFO 49'."""
    policy = os.sched_getscheduler(0) & ~os.SCHED_RESET_ON_FORK
    names = {os.SCHED_OTHER: "SCHED_OTHER", os.SCHED_FIFO: "SCHED_FIFO", os.SCHED_RR: "SCHED_RR"}
    return f"{names.get(policy, str(policy))} {os.sched_getparam(0).sched_priority}"


__all__ = ["LOOP_PRIORITY", "is_realtime", "make_loop_realtime", "run_beside_the_loop", "scheduling_policy"]
