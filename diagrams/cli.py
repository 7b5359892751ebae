"""The `cheetah3` command line.

  cheetah3 simulate SCENARIO [--out DIR] [--set FIELD=VALUE ...]   (a shipped scenario's name or a YAML file)
  cheetah3 hardware SCENARIO --out DIR [--emulate]
  cheetah3 hardware SCENARIO --check | --zero [--emulate]
  cheetah3 emulate SCENARIO [--physics mujoco]
  cheetah3 list [scenarios | robots | gaits]
  cheetah3 --version

`simulate` runs one scenario in simulation and writes DIR/metrics.json, DIR/run.rrd (rerun) and PNG
plots (DIR defaults to out/SCENARIO). Exit status 0 when the run completes (a fall is a result,
recorded in the metrics), 2 with a one-line message for a bad scenario or argument, 130 after
Ctrl-C (what the run had is written first).
`hardware` runs the same controller over CAN through the safety supervisor,
on the buses and IMU port of the scenario's hardware section (--emulate:
against emulated motor controllers backed by a simulated robot, in the same
process), and adds the loop timing to metrics.json. `emulate` serves an
emulated robot (motor boards and VectorNav) on those buses and that port,
in its own process, until SIGTERM or Ctrl-C. `list` names the shipped
scenarios, robots and gaits.

`--set FIELD=VALUE` (repeatable) sets a field over the scenario file, as if
written there (diagrams.settings): `--set controller.mpc.horizon=12`,
`--set commands[1].vx=0.8`. Results go to stdout; progress, log lines
(`-v` more, `-q` fewer) and errors to stderr.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import logging
import math
import os
import sys
from pathlib import Path

# The MPC's matrices are small: BLAS threads gain nothing on them, and their
# spinning takes the cores that the control loop and the emulator process
# need (missed CAN replies fell from 1.4 % to 0.5 % with one thread). Set
# before numpy loads.
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

from cheetah3.diagrams.progress import note, simulation_progress  # noqa: E402
from cheetah3.diagrams.scenario import PHYSICS_ENGINES, ScenarioError, load_scenario  # noqa: E402

EXIT_NOT_RUN = 1  # the run could not start: the MPC's planner process failed
EXIT_BAD_INPUT = 2
EXIT_INTERRUPTED = 130  # 128 + SIGINT, as a shell reports Ctrl-C


class _ArgumentParser(argparse.ArgumentParser):
    def error(self, message):  # one line, exit 2
        print(f"cheetah3: error: {message}", file=sys.stderr)
        raise SystemExit(EXIT_BAD_INPUT)


def scenario_file(scenario: str) -> Path:
    """A scenario named on the command line: a YAML file's path, or a shipped
    scenario's name (`trot`, `go1`, `robots/go1`; `cheetah3 list` lists them).
    ScenarioError (one line) if it is neither."""
    from cheetah3.package_data import scenario_path

    path = Path(scenario)
    if path.suffix in (".yaml", ".yml") or path.exists():
        return path
    try:
        return scenario_path(scenario)
    except FileNotFoundError as error:
        raise ScenarioError(f"scenario: {error}") from None


def scenario_name(scenario: str) -> str:
    """The run's name: the scenario file's stem (a robot's scenario, by its robot)."""
    return scenario_file(scenario).stem


def _load(args):
    """The scenario of the command line with its --set settings, its physics
    engine set by --physics where given."""
    scenario = load_scenario(scenario_file(args.scenario), args.settings or ())
    if getattr(args, "physics", None) is not None:
        scenario.physics = args.physics
    return scenario


def _prepare(args):
    """Loads the scenario and creates the output folder; (scenario, out) or
    an exit code after a one-line error."""
    try:
        scenario = _load(args)
        if args.duration is not None:
            if not (math.isfinite(args.duration) and args.duration > 0):
                raise ScenarioError(f"--duration: must be a positive finite number, got {args.duration}")
            scenario.duration = args.duration
    except ScenarioError as error:
        print(f"cheetah3: error: {error}", file=sys.stderr)
        return EXIT_BAD_INPUT
    out = Path(args.out) if args.out is not None else Path("out") / scenario_name(args.scenario)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as error:
        print(f"cheetah3: error: --out: cannot create {out} ({error.strerror})", file=sys.stderr)
        return EXIT_BAD_INPUT
    mpc = scenario.controller.mpc
    step = "each gait's step" if mpc.step is None else f"every {mpc.step * 1e3:g} ms"
    name = scenario_name(args.scenario)
    print(f"cheetah3: {name}: {scenario.duration:g} s, MPC {mpc.solver} {step}, horizon {mpc.horizon}")
    return scenario, out


def _write_outputs(args, scenario, run, description, out: Path, extra: dict | None = None) -> dict:
    """metrics.json, plots and run.rrd, and the summary on stdout."""
    from cheetah3.diagrams.metrics import compute_metrics
    from cheetah3.diagrams.plots import write_plots
    from cheetah3.diagrams.recording import write_recording

    metrics = compute_metrics(scenario, run, name=scenario_name(args.scenario))
    metrics.update(extra or {})
    (out / "metrics.json").write_text(json.dumps(metrics, indent=2) + "\n")
    write_plots(run, out)
    if not args.no_recording:
        write_recording(run, description, out / "run.rrd", scenario.terrain)
    outcome = f"FELL at {metrics['time_of_fall']:.2f} s" if metrics["fell"] else "did not fall"
    if metrics["interrupted"]:
        outcome = f"interrupted at {metrics['duration']:.2f} s; " + outcome
    print(
        f"  {outcome}; final position {[round(v, 2) for v in metrics['final_position']]} m; "
        f"max |roll| {math.degrees(metrics['max_abs_roll']):.1f} deg, "
        f"max |pitch| {math.degrees(metrics['max_abs_pitch']):.1f} deg"
    )
    for segment in metrics["segments"]:
        if segment["mean_vx"] is None:
            continue
        command = segment["command"]
        print(
            f"  {segment['start']:5.1f}-{segment['end']:5.1f} s {segment['gait']:>6}: "
            f"vx {segment['mean_vx']:+.2f} (cmd {command['vx']:+.2f}) m/s, "
            f"vy {segment['mean_vy']:+.2f} (cmd {command['vy']:+.2f}) m/s, "
            f"yaw rate {segment['mean_yaw_rate']:+.2f} (cmd {command['yaw_rate']:+.2f}) rad/s"
        )
    solve = metrics["mpc_solve_ms"]
    print(
        f"  MPC update median {solve['median']:.2f} ms, p99 {solve['p99']:.2f} ms, max {solve['max']:.2f} ms; "
        f"{metrics['mpc_failures']} failures; real-time factor {metrics['real_time_factor']:.2f}"
    )
    if "mpc_planner" in metrics:
        planner = metrics["mpc_planner"]
        print(
            f"  MPC planner process: {planner['requested']} plans asked for, {planner['delivered']} delivered "
            f"({planner['late']} late, {planner['dropped']} dropped), longest latency "
            f"{planner['max_latency'] * 1e3:.2f} ms"
        )
    written = "metrics.json, plots" + ("" if args.no_recording else ", run.rrd")
    print(f"  wrote {written} in {out}")
    return metrics


def _loop_line(t: float, timing, status: dict, period: float) -> str:
    counters = status["can_counters"]
    return (
        f"    t {t:.1f} s: loop period p50 {timing.period_p50 * 1e3:.2f} ms (nominal {period * 1e3:g}), "
        f"p99 {timing.period_p99 * 1e3:.2f} ms, missed {timing.missed_deadlines}; "
        f"missed replies {counters['missed_replies']} (read late {counters['late_replies']}); "
        f"supervisor {status['supervisor_state']}\n"
    )


def _gamepad_operator(path: str, scenario):
    """The operator on the gamepad at `path` (an evdev event device)."""
    from cheetah3.controller.operator_command import scheduled_modes
    from cheetah3.hardware.gamepad import EvdevGamepad
    from cheetah3.hardware.gamepad_command import GamepadCommandSource

    height = scenario.starting_body_height
    mode = scheduled_modes(scenario.commands)[0]
    return GamepadCommandSource(
        EvdevGamepad(path), height, scenario.command_limits, mode, gaits=scenario.gait_library()
    )


def _live_view(args):
    """Meshcat for --meshcat (its address printed), else None."""
    if not args.meshcat:
        return None
    from cheetah3.diagrams.live_view import start_meshcat

    meshcat = start_meshcat(args.meshcat_host or "localhost")
    print(f"cheetah3: live view at {meshcat.web_url()}", flush=True)
    return meshcat


def make_realtime(priority: int, what: str) -> None:
    """`what` (the loop, the emulated robot) on SCHED_FIFO at `priority`, its
    memory locked, saying so in one line (or why not); 0: left alone."""
    if priority == 0:
        return
    from cheetah3.hardware.realtime import make_loop_realtime, scheduling_policy

    failures = make_loop_realtime(priority)
    if failures:
        print(f"cheetah3: note: {what} runs at {scheduling_policy()}: {'; '.join(failures)}", flush=True)
    else:
        print(f"cheetah3: {what} runs at {scheduling_policy()}, its memory locked", flush=True)


def _run(args, hardware: bool) -> int:
    """`simulate` and `hardware`: one station (simulated or real), one run
    loop, one set of outputs."""
    # Imported here so that argument errors answer without loading Drake.
    from cheetah3.diagrams.hardware_buses import HardwareUnavailable
    from cheetah3.diagrams.runner import build_diagram, run_diagram
    from cheetah3.mpc.planner_process import PlannerStopped

    prepared = _prepare(args)
    if isinstance(prepared, int):
        return prepared
    scenario, out = prepared
    try:
        operator = None if args.gamepad is None else _gamepad_operator(args.gamepad, scenario)
        meshcat = _live_view(args)
        diagram = build_diagram(
            scenario,
            hardware=hardware,
            emulate=getattr(args, "emulate", False),
            operator=operator,
            real_time=operator is not None or meshcat is not None,
            meshcat=meshcat,
            rerun_address=args.rerun_connect,
        )
    except (HardwareUnavailable, OSError) as error:
        print(f"cheetah3: error: {error}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except PlannerStopped as error:  # the MPC's planner process did not start
        print(f"cheetah3: error: {error}", file=sys.stderr)
        return EXIT_NOT_RUN
    period = scenario.controller.leg_control_period
    if hardware:
        # after the build: the planner process it starts runs at the ordinary priority
        make_realtime(scenario.hardware.realtime_priority, "the control loop")
    try:
        what = "running" if hardware else "simulating"
        with simulation_progress(scenario.duration, what, args.verbosity >= 0) as bar:

            def progress(t, duration, timing, status):
                bar(t)
                if timing is not None and int(4 * t) % 4 == 0:
                    note(_loop_line(t, timing, status, period))

            run = run_diagram(diagram, progress=progress)
    except PlannerStopped as error:  # no first plan: the run's loop never started
        print(f"cheetah3: error: {error}", file=sys.stderr)
        return EXIT_NOT_RUN
    finally:
        diagram.close()
    extra = {}
    if args.gamepad is not None:
        # a live operator: the scenario's command segments are not what was asked
        extra.update({"operator": f"gamepad {args.gamepad}", "segments": []})
    if run.loop_timing is not None:
        extra |= {"loop_timing": run.loop_timing.as_dict(), **run.hardware}
    _write_outputs(args, scenario, run, diagram.description, out, extra)
    if run.loop_timing is not None:
        timing, state, fault = run.loop_timing, run.hardware["supervisor_state"], run.hardware["supervisor_fault"]
        print(
            f"  loop: period p50 {timing.period_p50 * 1e3:.2f} ms, p99 {timing.period_p99 * 1e3:.2f} ms, "
            f"max {timing.period_max * 1e3:.2f} ms; {timing.missed_deadlines} of {timing.ticks} periods over 1.5x; "
            f"supervisor {state}" + (f" ({fault})" if fault else "")
        )
    if run.interrupted:
        print(f"cheetah3: interrupted at {run.duration:.2f} s (Ctrl-C); wrote what the run had", file=sys.stderr)
        return EXIT_INTERRUPTED
    if meshcat is not None:  # the recorded run, to scrub in the page or open from replay.html
        from cheetah3.diagrams.live_view import publish_replay, serve_until_interrupted

        publish_replay(meshcat, diagram.description, out / "replay.html")
        where = f"cheetah3: replay at {meshcat.web_url()} and in {out / 'replay.html'}; Ctrl-C to end"
        serve_until_interrupted(meshcat, where)
    return 0


def simulate(args) -> int:
    return _run(args, hardware=False)


def hardware(args) -> int:
    if args.check or args.zero:
        step = "--check" if args.check else "--zero"
        given = [option for option, value in _RUN_ONLY_OPTIONS.items() if getattr(args, value) not in (None, False)]
        if given:
            print(f"cheetah3: error: hardware {step}: {given[0]} applies to a run, not to {step}", file=sys.stderr)
            return EXIT_BAD_INPUT
        return _bring_up(args)
    if args.out is None:
        print("cheetah3: error: hardware: --out is needed for a run (or --check the wiring)", file=sys.stderr)
        return EXIT_BAD_INPUT
    return _run(args, hardware=True)


def _bring_up(args) -> int:
    """--check (the wiring) or --zero (the motors' zero in the calibration posture)."""
    from cheetah3.diagrams.bring_up import check_wiring, zero_motors
    from cheetah3.diagrams.hardware_buses import HardwareUnavailable

    try:
        scenario = _load(args)
        step = zero_motors if args.zero else check_wiring
        return 0 if step(scenario, emulate=args.emulate) else 1
    except (ScenarioError, HardwareUnavailable) as error:
        print(f"cheetah3: error: {error}", file=sys.stderr)
        return EXIT_BAD_INPUT


def emulate(args) -> int:
    from cheetah3.diagrams.emulator import run_emulator

    try:
        scenario = _load(args)
    except ScenarioError as error:
        print(f"cheetah3: error: {error}", file=sys.stderr)
        return EXIT_BAD_INPUT
    if not scenario.hardware.imu_port:
        print("cheetah3: error: hardware.imu_port: the emulator serves its IMU there, and none is set", file=sys.stderr)
        return EXIT_BAD_INPUT
    priority = scenario.hardware.emulator_priority()
    if priority:
        make_realtime(priority, "the emulated robot")
    else:  # the host's loop beside it is not real-time either: never preempt it
        from cheetah3.hardware.realtime import run_beside_the_loop

        run_beside_the_loop()
    return run_emulator(scenario, _live_view(args))


def list_names(args) -> int:
    """`cheetah3 list`: the shipped scenarios, robots and gaits (one kind
    with its name), a name a line under each kind's heading."""
    from cheetah3.diagrams.api import gaits, robots, scenarios

    kinds = {"scenarios": scenarios, "robots": robots, "gaits": gaits}
    chosen = [args.kind] if args.kind else list(kinds)
    for index, kind in enumerate(chosen):
        if len(chosen) > 1:
            print(("\n" if index else "") + f"{kind}:")
        for name in kinds[kind]():
            print(("  " if len(chosen) > 1 else "") + name)
    return 0


# hardware options that only a run takes (not --check or --zero): option -> attribute
_RUN_ONLY_OPTIONS = {
    "--out": "out",
    "--duration": "duration",
    "--gamepad": "gamepad",
    "--no-recording": "no_recording",
    "--rerun-connect": "rerun_connect",
    "--meshcat": "meshcat",
}


class _StderrHandler(logging.StreamHandler):
    """Log lines to sys.stderr as it is at each line (not at set-up)."""

    def __init__(self):
        super().__init__(sys.stderr)
        self.setFormatter(logging.Formatter("%(name)s: %(levelname)s: %(message)s"))

    @property
    def stream(self):
        return sys.stderr

    @stream.setter
    def stream(self, value) -> None:
        """Always sys.stderr."""


@contextlib.contextmanager
def configured_logging(verbosity: int):
    """Log lines on stderr for the command's length: INFO by default
    (operator-mode changes, the supervisor's stops, notes), DEBUG with -v,
    WARNING with -q, ERROR with -qq; the root logger as it was afterwards
    (main() called from Python leaves nothing behind)."""
    level = {-2: logging.ERROR, -1: logging.WARNING, 0: logging.INFO}.get(max(verbosity, -2), logging.DEBUG)
    root = logging.getLogger()
    handler, previous = _StderrHandler(), root.level
    root.addHandler(handler)
    root.setLevel(level)
    try:
        yield
    finally:
        root.removeHandler(handler)
        root.setLevel(previous)


def _verbosity_options() -> argparse.ArgumentParser:
    """-v and -q (mutually exclusive), for every command."""
    common = argparse.ArgumentParser(add_help=False)
    group = common.add_mutually_exclusive_group()
    group.add_argument("-v", "--verbose", action="count", default=0, help="more log lines (DEBUG)")
    group.add_argument("-q", "--quiet", action="count", default=0, help="fewer: warnings, no progress (-qq: errors)")
    return common


def _settings_option(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--set",
        dest="settings",
        action="append",
        metavar="FIELD=VALUE",
        help="set a scenario field over the file, as if written there (repeatable; e.g. controller.mpc.horizon=12)",
    )


def main(argv: list[str] | None = None) -> int:
    """The command line; its exit status (Ctrl-C outside a run: 130)."""
    try:
        return _main(argv)
    except KeyboardInterrupt:
        print("cheetah3: interrupted (Ctrl-C)", file=sys.stderr)
        return EXIT_INTERRUPTED


def _main(argv: list[str] | None) -> int:
    from cheetah3 import __version__

    parser = _ArgumentParser(prog="cheetah3", description="MIT Cheetah 3 convex-MPC locomotion on Drake")
    parser.add_argument("--version", action="version", version=f"cheetah3 {__version__}")
    common = _verbosity_options()
    commands = parser.add_subparsers(dest="command", required=True)
    simulate_parser = commands.add_parser("simulate", parents=[common], help="run one scenario in simulation")
    simulate_parser.add_argument("scenario", help="a shipped scenario's name (trot, go1, ...) or a YAML file")
    simulate_parser.add_argument("--out", help="output directory (default: out/SCENARIO)")
    simulate_parser.add_argument("--duration", type=float, help="override the scenario's duration (s)")
    simulate_parser.add_argument("--no-recording", action="store_true", help="skip run.rrd")
    simulate_parser.add_argument("--gamepad", help="drive it from this gamepad (/dev/input/eventN), in real time")
    hardware_parser = commands.add_parser(
        "hardware", parents=[common], help="run the controller on the robot's CAN buses"
    )
    hardware_parser.add_argument("scenario", help="a scenario's name or YAML file (with its hardware section)")
    hardware_parser.add_argument("--out", help="output directory (needed for a run)")
    bring_up = hardware_parser.add_mutually_exclusive_group()
    bring_up.add_argument(
        "--check", action="store_true", help="read every motor and the IMU, enabling nothing, and exit"
    )
    bring_up.add_argument(
        "--zero",
        action="store_true",
        help="set every motor's zero where it stands (legs held in the calibration posture), enabling nothing",
    )
    hardware_parser.add_argument("--emulate", action="store_true", help="emulated motors backed by a simulated robot")
    hardware_parser.add_argument("--duration", type=float, help="override the scenario's duration (s)")
    hardware_parser.add_argument("--no-recording", action="store_true", help="skip run.rrd")
    hardware_parser.add_argument("--gamepad", help="drive it from this gamepad (/dev/input/eventN)")
    emulate_parser = commands.add_parser(
        "emulate",
        parents=[common],
        help="serve an emulated robot on the scenario's buses and IMU port, for `hardware`",
    )
    emulate_parser.add_argument("scenario", help="a scenario's name or YAML file (with its hardware section)")
    list_parser = commands.add_parser("list", parents=[common], help="the shipped scenarios, robots and gaits")
    list_parser.add_argument("kind", nargs="?", choices=("scenarios", "robots", "gaits"), help="only these")
    for live in (simulate_parser, hardware_parser):
        live.add_argument(
            "--rerun-connect",
            metavar="ADDRESS",
            help="stream the run live to a rerun viewer (rerun+http://HOST:PORT/proxy)",
        )
    for live in (simulate_parser, hardware_parser, emulate_parser):
        _settings_option(live)
        live.add_argument(
            "--physics",
            choices=PHYSICS_ENGINES,
            help="the simulated robot's physics engine (default: the scenario's `physics`, else drake)",
        )
        live.add_argument(
            "--meshcat",
            action="store_true",
            help="show the robot live in Meshcat (paced in real time); after a simulate or hardware run, serve its "
            "replay until Ctrl-C and write replay.html",
        )
        live.add_argument("--meshcat-host", help="where Meshcat listens (default localhost; '*' for any)")
    args = parser.parse_args(argv)
    if getattr(args, "meshcat_host", None) is not None and not args.meshcat:
        parser.error("--meshcat-host: applies only with --meshcat")
    args.verbosity = args.verbose - args.quiet
    commands = {"simulate": simulate, "hardware": hardware, "emulate": emulate, "list": list_names}
    with configured_logging(args.verbosity):
        return commands[args.command](args)


if __name__ == "__main__":
    sys.exit(main())
