"""Timing of the hardware control loop as users run it: `cheetah3 emulate` in
a process of its own serves the emulated robot (its motor boards on
unix_datagram CAN buses, its VectorNav on a pseudo-terminal), and the host
loop runs here on them, as `cheetah3 hardware` does on a robot: paced in
real time, the CAN codec, the safety supervisor and the controller diagram.

For each leg-loop rate, the same trot (1 s standing, 1 s trotting in place,
then `--seconds` at 0.5 m/s) once per MPC placement, side by side:
`in_loop` (ConvexMpc: the MPC's update inside the tick, as a simulation
runs it) and `process` (AsynchronousMpc: a planner process beside the loop,
the paper's Fig. 2). It prints the host's compute per tick p50 / p99 (the
tick's step less the wait for the motors' replies), the wait's median, the
period p50 / p99 / max, the periods that missed their deadline (longer than
1.5 x the nominal period), and the MPC's plans: planned, delivered, late
(arrived after their own first step had ended) and dropped (never used:
the planner skipped them for a newer request); whether the robot fell, from
the emulator's ground truth.

  .venv/bin/python analysis/bench_hardware_loop.py [--seconds 30] [--rates 1000 500]
      [--planners in_loop process] [--exchanges lock_step pipelined] [--in-process]
      [--scenario hardware_mini_cheetah]

--exchanges: hardware.exchange, each run once per kind: lock_step (each
tick waits for its round's replies: the wait is in the period) and
pipelined (MIT's SPIne: each tick takes the last round's replies, queued
during the period, and sends without waiting; a period more latency).

--scenario: the hardware scenario of diagrams/scenarios whose robot, gains
and motor layout it runs (default hardware_trot: the Cheetah 3); --mpc-step
fixes the MPC's step (s), for a robot whose gaits' steps the leg period
does not divide (the Mini Cheetah's at 500 Hz: 0.014).

Each rate starts with the machine's floor under those figures: the host
loop's own pacing (HardwareClock, at the loop's priority) around a busy
wait of `--floor-compute` ms a tick (default 0.25, the compute the issue
asks for) in place of the controller, with nothing else running: the
periods that it misses, and its longest, are this machine's (its
hypervisor's and kernel's stalls), which no change to the controller
removes.

--in-process runs the emulator inside the host's loop instead (`hardware
--emulate`; its time is then taken out of the host's figures).

--physics: the emulated world's engine (default mujoco: its plant steps in
about 45 us a period where Drake's takes about 200, so that the emulator
keeps up beside the host on two cores; on Drake a late host's ticks are
caught up by the emulator in rounds of several periods).

--out FILE writes the runs as a Markdown table stamped with the commit
(analysis/results_file; docs/hardware.md renders
analysis/results/hardware_loop.md); with --append the runs are added to
FILE's table, which must have been measured on the same commit (a robot
needing another --mpc-step runs in an invocation of its own):

  .venv/bin/python analysis/bench_hardware_loop.py --rates 1000 500 --out analysis/results/hardware_loop.md
  .venv/bin/python analysis/bench_hardware_loop.py --rates 500 --scenario hardware_mini_cheetah \
      --mpc-step 0.014 --planners process --out analysis/results/hardware_loop.md --append
"""

from __future__ import annotations

import argparse
import contextlib
import dataclasses
import itertools
import re
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

import numpy as np
import yaml

from analysis import results_file
from cheetah3.diagrams import SCENARIOS_DIR
from cheetah3.diagrams.cli import make_realtime
from cheetah3.diagrams.run_clock import HardwareClock
from cheetah3.diagrams.runner import build_diagram, run_diagram
from cheetah3.diagrams.scenario import PHYSICS_ENGINES, load_scenario
from cheetah3.hardware.loop_timing import LoopTiming

TROT_SPEED = 0.5  # m/s


@dataclasses.dataclass
class LoopRun:
    """One run's loop timing, its MPC's counts and when it fell."""

    timing: LoopTiming
    mpc: dict
    fell_at: float | None  # s of the run, from the emulator's ground truth (None: did not fall)


def scenario_file(
    folder: Path,
    base: str,
    rate_hz: float,
    seconds: float,
    planner: str,
    mpc_step: float | None = None,
    realtime_priority: int | None = None,
    exchange: str | None = None,
    physics: str | None = None,
) -> Path:
    """The bench's scenario (the robot, gains and motor layout of the
    scenario `base`, its world on `physics`: None the scenario's) with its
    buses and IMU port in `folder`."""
    scenario = yaml.safe_load((SCENARIOS_DIR / f"{base}.yaml").read_text())
    scenario["duration"] = 2.0 + seconds
    if physics is not None:
        scenario["physics"] = physics
    controller = scenario.setdefault("controller", {})
    controller["leg_control_period"] = 1.0 / rate_hz
    mpc = controller.setdefault("mpc", {})
    mpc["planner"] = planner
    if mpc_step is not None:
        mpc["step"] = mpc_step
    scenario["commands"] = [
        {"time": 0.0, "gait": "stand"},
        {"time": 1.0, "gait": "trot"},
        {"time": 2.0, "gait": "trot", "vx": TROT_SPEED},
    ]
    hardware = scenario.setdefault("hardware", {})
    hardware.update(
        {
            "interface": "unix_datagram",
            "channel_prefix": str(folder / "can"),
            "imu_port": str(folder / "imu"),
        }
    )
    if realtime_priority is not None:
        hardware["realtime_priority"] = realtime_priority
    if exchange is not None:
        hardware["exchange"] = exchange
    path = folder / "bench.yaml"
    path.write_text(yaml.safe_dump(scenario))
    return path


@contextlib.contextmanager
def emulator_process(path: Path):
    """`cheetah3 emulate` on the scenario at `path`, ready; yields the list
    its status lines gather in."""
    process = subprocess.Popen(
        [sys.executable, "-m", "cheetah3.diagrams.cli", "emulate", str(path)],
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
    )
    lines: list[str] = []
    try:
        ready = next((line for line in process.stdout if line.startswith("emulator: ready")), None)
        if ready is None:
            raise RuntimeError(f"the emulator did not start (exit code {process.wait()})")
        reader = threading.Thread(target=lambda: lines.extend(process.stdout), daemon=True)
        reader.start()
        yield lines
    finally:
        process.terminate()
        process.wait(timeout=30)


def measure(
    base: str,
    rate_hz: float,
    seconds: float,
    planner: str,
    in_process: bool,
    mpc_step: float | None = None,
    realtime_priority: int | None = None,
    exchange: str | None = None,
    physics: str | None = None,
) -> LoopRun:
    """Runs the bench's trot of scenario `base` at `rate_hz` with the MPC
    `planner`, the motor exchange `exchange` and the world on `physics`
    (None: the scenario's)."""
    with tempfile.TemporaryDirectory(prefix="cheetah3-bench-") as folder:
        path = scenario_file(
            Path(folder), base, rate_hz, seconds, planner, mpc_step, realtime_priority, exchange, physics
        )
        scenario = load_scenario(path)
        if in_process:
            run = run_diagram(build_diagram(scenario, hardware=True, emulate=True))
            return LoopRun(run.loop_timing, run.mpc_totals, run.time_of_fall)
        with emulator_process(path) as status_lines:
            run = run_diagram(build_diagram(scenario, hardware=True))
        fallen = [re.match(r"emulator: t ([\d.]+) s, .* fallen yes", line) for line in status_lines]
        # before the scenario's end: its damped stop then lowers the robot to the ground
        times = [float(match.group(1)) for match in fallen if match]
        fell_at = next((t for t in times if t < scenario.duration - 1e-6), None)
        return LoopRun(run.loop_timing, run.mpc_totals, fell_at)


class _BusyTick:
    """A stand-in for the loop's simulator: each tick a busy wait of
    `compute` s (the floor's controller)."""

    def __init__(self, compute: float):
        self.compute = compute

    def AdvanceTo(self, t: float) -> None:  # noqa: N802 (Simulator's name)
        end = time.perf_counter() + self.compute
        while time.perf_counter() < end:
            pass

    def get_context(self) -> None:
        return None


def machine_floor(rate_hz: float, seconds: float, compute: float) -> LoopTiming:
    """The floor's loop timing: HardwareClock's ticks at `rate_hz` for
    `seconds`, each a busy wait of `compute` s, nothing else running."""
    period = 1.0 / rate_hz
    clock = HardwareClock(period, seconds, 0.0, lambda context: np.zeros(2), lambda context: np.zeros(0))
    ticks = _BusyTick(compute)
    clock.prepare(ticks)
    clock.advance_to(ticks, seconds)
    return clock.timing(None)


def plans_line(mpc: dict) -> str:
    """planned / delivered / late / dropped, and the longest latency."""
    if "planner" not in mpc:
        # in the loop: every plan is made and used at its own tick
        return f"{mpc['updates']:7d} {mpc['updates']:9d} {'-':>5} {'-':>7} {'-':>8}"
    planner = mpc["planner"]
    return (
        f"{planner['requested']:7d} {planner['delivered']:9d} {planner['late']:5d} {planner['dropped']:7d} "
        f"{planner['max_latency'] * 1e3:8.2f}"
    )


TABLE_HEADER = (
    "| robot | world | rate | planner | exchange | compute p50 | p99 | wait | period p50 | p99 | max | missed "
    "| planned | delivered | late | dropped | latency max | fell |\n" + "|---" * 18 + "|\n"
)
ROBOT_NAMES = {"cheetah3": "Cheetah 3", "mini_cheetah": "Mini Cheetah"}
ENGINE_NAMES = {"drake": "Drake", "mujoco": "MuJoCo"}


def table_row(
    robot: str, physics: str, rate: float, mpc_step: float | None, planner: str, exchange: str, result: LoopRun
) -> str:
    """One run as a row of the results table (times in ms)."""
    timing, mpc = result.timing, result.mpc
    ticks = max(timing.ticks, 1)
    if "planner" in mpc:
        p = mpc["planner"]
        plans = f"{p['requested']} | {p['delivered']} | {p['late']} | {p['dropped']} | {p['max_latency'] * 1e3:.0f}"
    else:
        plans = f"{mpc['updates']} | {mpc['updates']} | - | - | -"
    fell = "no" if result.fell_at is None else f"at {result.fell_at:.0f} s"
    step = "" if mpc_step is None else f" (MPC {mpc_step * 1e3:g} ms)"
    return (
        f"| {ROBOT_NAMES.get(robot, robot)} | {ENGINE_NAMES.get(physics, physics)} | {rate:.0f} Hz{step} | "
        f"{planner} | {exchange} | "
        f"{timing.host_compute_p50 * 1e3:.3f} | {timing.host_compute_p99 * 1e3:.2f} | "
        f"{timing.reply_wait_p50 * 1e3:.2f} | {timing.host_period_p50 * 1e3:.3f} | "
        f"{timing.host_period_p99 * 1e3:.2f} | {timing.period_max * 1e3:.2f} | "
        f"{100 * timing.host_missed_deadlines / ticks:.2f} % | {plans} | {fell} |"
    )


def floor_row(rate: float, compute: float, timing: LoopTiming) -> str:
    """The machine's floor as a row of the results table (times in ms)."""
    ticks = max(timing.ticks, 1)
    return (
        f"| the machine's floor | - | {rate:.0f} Hz | none: {compute * 1e3:g} ms busy | - | "
        f"{timing.host_compute_p50 * 1e3:.3f} | {timing.host_compute_p99 * 1e3:.2f} | - | "
        f"{timing.host_period_p50 * 1e3:.3f} | {timing.host_period_p99 * 1e3:.2f} | {timing.period_max * 1e3:.2f} | "
        f"{100 * timing.host_missed_deadlines / ticks:.2f} % | - | - | - | - | - | - |"
    )


def write_table(path: Path, rows: list[str], append: bool) -> None:
    """The rows as the stamped results table at `path`; with `append`, after
    the rows it holds, which must be of the same commit."""
    measured = results_file.measured_on()
    if append and path.exists():
        text, earlier = results_file.read_text(path)
        if earlier["commit"] != measured["commit"] or measured["commit"].endswith("+changes"):
            raise SystemExit(
                f"{path}: measured on {earlier['commit']}, the code is at {measured['commit']}: "
                "re-run its whole table without --append"
            )
        rows = [line for line in text.splitlines() if line.startswith("| ") and not line.startswith("| robot")] + rows
    results_file.write_text(path, TABLE_HEADER + "\n".join(rows) + "\n", measured)


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--seconds", type=float, default=30.0, help="of trotting at 0.5 m/s")
    parser.add_argument("--rates", type=float, nargs="+", default=[1000.0])
    parser.add_argument("--planners", nargs="+", default=["in_loop", "process"], choices=["in_loop", "process"])
    parser.add_argument(
        "--exchanges",
        nargs="+",
        default=["lock_step", "pipelined"],
        choices=["lock_step", "pipelined"],
        help="hardware.exchange: each tick waits for its round's replies, or takes the last round's",
    )
    parser.add_argument("--in-process", action="store_true", help="the emulator inside the host's loop")
    parser.add_argument("--scenario", default="hardware_trot", help="hardware scenario of diagrams/scenarios")
    parser.add_argument(
        "--physics", default="mujoco", choices=PHYSICS_ENGINES, help="the emulated world's engine (default mujoco)"
    )
    parser.add_argument("--mpc-step", type=float, help="the MPC's step (s; default: the scenario's)")
    parser.add_argument(
        "--realtime-priority", type=int, help="hardware.realtime_priority (default: the scenario's; 0: none)"
    )
    parser.add_argument(
        "--floor-compute", type=float, default=0.25, help="ms of busy wait a tick of the machine's floor"
    )
    parser.add_argument("--out", type=Path, help="write the runs as a stamped Markdown table there")
    parser.add_argument("--append", action="store_true", help="with --out: add to its table (same commit only)")
    args = parser.parse_args(argv)
    base = load_scenario(SCENARIOS_DIR / f"{args.scenario}.yaml")
    # as `cheetah3 hardware` runs its loop (the emulator process, as `cheetah3 emulate`, one below)
    priority = base.hardware.realtime_priority if args.realtime_priority is None else args.realtime_priority
    make_realtime(priority, "the control loop")
    where = "in the host's process" if args.in_process else "in its own process"
    print(
        f"{base.robot}; emulator {where}, its world on {args.physics}; {args.seconds:g} s of trot at "
        f"{TROT_SPEED} m/s after 2 s of standing and stepping"
    )
    print(
        f"{'rate':>5} {'planner':>8} {'exchange':>9} | {'compute p50':>11} {'p99':>5} {'wait':>5} | "
        f"{'period p50':>10} {'p99':>5} {'max':>6} {'missed':>7} | "
        f"{'planned':>7} {'delivered':>9} {'late':>5} {'dropped':>7} {'latency':>8} (ms)"
    )
    rows = []
    for rate in args.rates:
        floor_compute = args.floor_compute * 1e-3
        floor = machine_floor(rate, 2.0 + args.seconds, floor_compute)
        print(
            f"{rate:5.0f} {'floor':>8} {'-':>9} | {floor.host_compute_p50 * 1e3:11.3f} "
            f"{floor.host_compute_p99 * 1e3:5.2f} {'-':>5} | {floor.host_period_p50 * 1e3:10.3f} "
            f"{floor.host_period_p99 * 1e3:5.2f} {floor.period_max * 1e3:6.2f} "
            f"{floor.host_missed_deadlines / max(floor.ticks, 1):7.2%} |  the machine's floor: {floor.ticks} ticks "
            f"of {args.floor_compute:g} ms busy, nothing else running",
            flush=True,
        )
        rows.append(floor_row(rate, floor_compute, floor))
        for planner, exchange in itertools.product(args.planners, args.exchanges):
            result = measure(
                args.scenario,
                rate,
                args.seconds,
                planner,
                args.in_process,
                args.mpc_step,
                args.realtime_priority,
                exchange,
                args.physics,
            )
            timing = result.timing
            ticks = max(timing.ticks, 1)
            print(
                f"{rate:5.0f} {planner:>8} {exchange:>9} | {timing.host_compute_p50 * 1e3:11.3f} "
                f"{timing.host_compute_p99 * 1e3:5.2f} {timing.reply_wait_p50 * 1e3:5.2f} | "
                f"{timing.host_period_p50 * 1e3:10.3f} {timing.host_period_p99 * 1e3:5.2f} "
                f"{timing.period_max * 1e3:6.2f} {timing.host_missed_deadlines / ticks:7.2%} | "
                f"{plans_line(result.mpc)}  {timing.ticks} ticks"
                + ("" if result.fell_at is None else f", FELL by {result.fell_at:.0f} s"),
                flush=True,
            )
            rows.append(table_row(base.robot, args.physics, rate, args.mpc_step, planner, exchange, result))
    if args.out is not None:
        write_table(args.out, rows, args.append)


if __name__ == "__main__":
    main()
