"""Real-time factor of the closed-loop trot (plant 1 ms, leg control 1 kHz,
MPC at the gait's step, estimator on), and where the time goes.

Runs the trot scenario plain, for the real-time factor, and times the plant
alone, held standing by Drake's C++ PID controller (the floor under the
real-time factor of any controller), back to back, `--repeats` times: the
closed loop's ratio to its plant is printed as the median and range of
those pairs (the machine's speed drifts between runs; a pair measured
together shares its phase); and, in each pair, times the plant alone on the
trot's own states (each 1 ms step of a recorded closed-loop run replayed: the
plant put at the run's state and stepped once under the run's joint torques),
so that what the closed loop costs beyond its plant is not taken for what
the trotting plant's contact costs beyond the standing one's; times the
closed loop's parts in place (each per-tick Python callback under a timer,
no profiler: the MPC's plans, its
per-tick check, the leg controller's and the estimator's ticks, MuJoCo's
step, and the rest, Drake's simulator: its events, state updates and cache
invalidation, the sensors' and actuators' C++ systems, on Drake the plant);
counts the diagram's systems and the Python callbacks the simulator makes
per 1 ms tick (every Python function it enters straight from C++), in all
and per function; and runs it once under cProfile, whose exclusive times are
summed per system (by the module the code lives in; a compiled function by
the module it is bound in: Drake's simulator, Drake's bindings, MuJoCo,
numpy; the compiled core's calls count in the Python system that makes them)
to show each system's share.

With `--physics mujoco` it runs the trot on MuJoCo too and times MuJoCo's
plant alone the same way (MujocoPlant under the same C++ PID), and a bare
mj_step, beside Drake's in the same run; the callbacks and the profile are
then MuJoCo's run's.

  .venv/bin/python analysis/bench_sim.py [--seconds 4] [--repeats 3] [--ground-truth] [--physics mujoco]
      [--out analysis/results/bench_sim_mujoco.txt]

The table's last column is what the issue measures: the controller and
sensors' cost a tick, the closed loop's less its plant's (a plant made
cheaper lowers both, and raises the ratio). --out writes the report,
stamped with the commit (docs/engines.md renders its table).
"""

import argparse
import collections
import cProfile
import pstats
import sys
import time
from pathlib import Path

import mujoco
import numpy as np
from pydrake.systems.analysis import Simulator
from pydrake.systems.controllers import PidController
from pydrake.systems.framework import Diagram, DiagramBuilder, LeafSystem
from pydrake.systems.primitives import ConstantVectorSource, MatrixGain, VectorLogSink

from analysis import results_file
from cheetah3.controller.leg_controller import LegController
from cheetah3.controller.mpc_cadence import MpcCadence
from cheetah3.controller.state_estimator import StateEstimator
from cheetah3.diagrams import SCENARIOS_DIR
from cheetah3.diagrams.mujoco_world import build_mujoco_world, standing_qpos
from cheetah3.diagrams.physics_engines import RobotStart, engine_plant
from cheetah3.diagrams.runner import build_diagram, run_diagram, start_simulator
from cheetah3.diagrams.scenario import (
    CONTACT_APPROXIMATIONS,
    DEFAULT_CONTACT_APPROXIMATION,
    PHYSICS_ENGINES,
    load_scenario,
)
from cheetah3.robot.robot_description import NUM_JOINTS
from cheetah3.robot.robot_state import JOINT_POSITIONS, JOINT_VELOCITIES, ROBOT_STATE_SIZE

REPOSITORY_ROOT = Path(__file__).resolve().parents[1]

# module path fragment -> the system (or part) it belongs to
OWNERS = [
    ("controller/leg_controller", "LegController"),
    ("controller/state_estimator", "StateEstimator"),
    ("controller/convex_mpc", "ConvexMpc"),
    ("controller/mpc_cadence", "MpcCadence (the MPC's check, its requests)"),
    ("mpc/", "ConvexMpc (planner)"),
    ("pydrake/solvers", "ConvexMpc (QP solver)"),
    ("controller/footstep_planner", "FootstepPlanner"),
    ("legs/footstep_planner", "FootstepPlanner"),
    ("robot/leg_kinematics", "leg kinematics"),
    ("controller/gait_clock", "GaitClock"),
    ("gait/", "GaitClock (gait table)"),
    ("controller/operator_command", "OperatorCommandSource"),
    ("controller/reference", "ReferenceTrajectory"),
    ("robot/robot_state", "robot-state unpacking"),
    ("signals/", "named vectors"),
    ("contact_logger", "logging"),
    ("diagrams/mujoco_plant", "MujocoPlant"),
    ("numpy", "numpy internals"),
]
# a compiled function (cProfile's file "~") by the module it is bound in
COMPILED_OWNERS = [
    ("AdvanceTo", "Drake's simulator (events, C++ systems, plant)"),
    ("pydrake", "Drake's bindings (port Eval, state access)"),
    ("mujoco", "MuJoCo (mj_step and its calls, C)"),
    ("numpy", "numpy internals"),
]
# the closed loop's parts timed in place: (class, method) -> part
TIMED_PARTS = {
    (MpcCadence, "_update_plan"): "the MPC's plans",
    (MpcCadence, "_tick"): "the MPC's per-tick check",
    (LegController, "_update"): "the leg controller's tick",
    (StateEstimator, "_update"): "the estimator's tick",
}


def _scenario(seconds: float, estimator: bool, physics: str = "drake"):
    scenario = load_scenario(SCENARIOS_DIR / "trot.yaml")
    scenario.duration = seconds
    scenario.state_source = "estimator" if estimator else "ground_truth"
    scenario.physics = physics
    return scenario


def _hold_standing(builder, description, height: float, ground_truth, joint_torques) -> None:
    """Drake's C++ joint PID controller from the `ground_truth` output port
    (canonical robot state) to the `joint_torques` input port (canonical
    order), holding the standing posture at `height`."""
    select = np.zeros((2 * NUM_JOINTS, ROBOT_STATE_SIZE))
    select[:NUM_JOINTS, JOINT_POSITIONS] = np.eye(NUM_JOINTS)
    select[NUM_JOINTS:, JOINT_VELOCITIES] = np.eye(NUM_JOINTS)
    joint_state = builder.AddSystem(MatrixGain(select))
    builder.Connect(ground_truth, joint_state.get_input_port())
    pid = builder.AddSystem(PidController(np.full(NUM_JOINTS, 300.0), np.zeros(NUM_JOINTS), np.full(NUM_JOINTS, 8.0)))
    builder.Connect(joint_state.get_output_port(), pid.get_input_port_estimated_state())
    desired = np.concatenate([description.standing_joint_positions(height), np.zeros(NUM_JOINTS)])
    setpoint = builder.AddSystem(ConstantVectorSource(desired))
    builder.Connect(setpoint.get_output_port(), pid.get_input_port_desired_state())
    builder.Connect(pid.get_output_port_control(), joint_torques)


def _plant_alone(scenario, physics: str):
    """A builder holding only the scenario's plant and terrain on `physics`,
    the robot starting standing: (the builder, its EnginePlant, the robot
    description, the standing body height)."""
    description = scenario.robot_description()
    builder = DiagramBuilder()
    height = scenario.commands[0].commanded_body_height(scenario.nominal_body_height)
    standing = RobotStart.standing(description, height)
    plant = engine_plant(physics).add_to(builder, scenario, description, standing, payload=None, pushes=False)
    return builder, plant, description, height


def plant_alone_step_time(
    seconds: float, approximation: str = DEFAULT_CONTACT_APPROXIMATION, physics: str = "drake"
) -> float:
    """Wall time (s) of one plant step with no controller in the loop: the
    same plant and terrain (Drake's with the given discrete contact
    approximation, or MuJoCo's, whose step is one Python callback of
    MujocoPlant), the robot held standing by Drake's C++ joint PID
    controller (the floor under any controller's real-time factor)."""
    scenario = _scenario(seconds, estimator=False, physics=physics)
    scenario.contact_approximation = approximation
    builder, plant, description, height = _plant_alone(scenario, physics)
    _hold_standing(builder, description, height, plant.ground_truth, plant.joint_torques)
    simulator = Simulator(builder.Build())
    simulator.Initialize()
    start = time.perf_counter()
    simulator.AdvanceTo(seconds)
    return (time.perf_counter() - start) / (seconds / scenario.plant_time_step)


def trot_plant_inputs(seconds: float, estimator: bool, physics: str) -> tuple[np.ndarray, np.ndarray]:
    """The closed-loop trot's plant inputs at each of its 1 ms steps, from a
    run advanced step by step: the robot state (steps x 37) and the joint
    torques (steps x 12) the plant's step from that instant takes (Drake
    applies an instant's updates at the start of the step from it)."""
    scenario = _scenario(seconds, estimator, physics)
    run = build_diagram(scenario)
    simulator = start_simulator(run)
    root = simulator.get_context()
    plant = run.station.world.plant
    torques_context = plant.joint_torques.get_system().GetMyContextFromRoot(root)
    steps = int(round(seconds / scenario.plant_time_step))
    states, torques = np.empty((steps, ROBOT_STATE_SIZE)), np.empty((steps, NUM_JOINTS))
    for step in range(steps):
        simulator.AdvanceTo(step * scenario.plant_time_step)
        states[step] = plant.robot_state(root)
        torques[step] = plant.joint_torques.Eval(torques_context)
    return states, torques


def plant_on_trot_step_time(states: np.ndarray, torques: np.ndarray, physics: str) -> float:
    """Wall time (s) of one plant step on the trot's own states: the plant
    alone (as plant_alone_step_time builds it, its joint torques an input),
    put at each recorded state with its recorded torques and stepped once
    (only the step timed, a simulator's AdvanceTo of one step)."""
    scenario = _scenario(1.0, estimator=False, physics=physics)
    builder, plant, _, _ = _plant_alone(scenario, physics)
    torques_input = builder.ExportInput(plant.joint_torques, "joint_torques")
    diagram = builder.Build()
    simulator = Simulator(diagram)
    simulator.Initialize()
    root = simulator.get_mutable_context()
    dt = scenario.plant_time_step
    stepping = 0.0
    for step, (state, torque) in enumerate(zip(states, torques, strict=True)):
        plant.set_robot_state(root, state)
        diagram.get_input_port(torques_input).FixValue(root, torque)
        start = time.perf_counter()
        simulator.AdvanceTo((step + 1) * dt)
        stepping += time.perf_counter() - start
    return stepping / len(states)


def interleaved_runs(seconds: float, estimator: bool, physics: str, repeats: int) -> list[tuple[float, float, float]]:
    """`repeats` triples of wall times (s) of one 1 ms step, each measured
    back to back: the closed-loop trot (a plain run, its start-up included,
    as a user runs it), its plant alone standing (plant_alone_step_time; on
    Drake with the default contact approximation) and its plant alone on
    the trot's own states and torques (plant_on_trot_step_time, recorded
    once)."""
    states, torques = trot_plant_inputs(seconds, estimator, physics)
    runs = []
    for _ in range(repeats):
        scenario = _scenario(seconds, estimator, physics)
        run = run_diagram(build_diagram(scenario))
        closed = run.wall_time / (run.duration / scenario.plant_time_step)
        standing = plant_alone_step_time(seconds, physics=physics)
        runs.append((closed, standing, plant_on_trot_step_time(states, torques, physics)))
    return runs


def mj_step_time(seconds: float) -> float:
    """Wall time (s) of one bare mj_step of the standing robot's model, no
    Drake and no controller (zero torques: it sags onto its joint limits),
    MuJoCo's own floor."""
    scenario = _scenario(seconds, estimator=False)
    description = scenario.robot_description()
    height = scenario.commands[0].commanded_body_height(scenario.nominal_body_height)
    world = build_mujoco_world(description, scenario.plant_time_step, scenario.terrain)
    data = mujoco.MjData(world.model)
    data.qpos[:] = standing_qpos(world, height, description.standing_joint_positions(height))
    steps = int(round(seconds / scenario.plant_time_step))
    start = time.perf_counter()
    for _ in range(steps):
        mujoco.mj_step(world.model, data)
    return (time.perf_counter() - start) / steps


def python_callbacks_per_tick(
    seconds: float, estimator: bool, physics: str = "drake"
) -> tuple[float, dict[str, float]]:
    """How many times per 1 ms tick Drake calls into Python while it
    simulates the trot (event callbacks and output calcs: every Python frame
    entered straight from the simulator), in all and per function."""
    scenario = _scenario(seconds, estimator, physics)
    simulator = start_simulator(build_diagram(scenario))
    simulator.AdvanceTo(0.5)  # past the start-up
    counts: collections.Counter = collections.Counter()
    in_c_call: collections.Counter = collections.Counter()  # frames inside a call to compiled code
    ours = tuple(str(REPOSITORY_ROOT / folder) for folder in ("cheetah3", "diagrams", "analysis"))

    def count(frame, event, _argument):
        # a Python function entered while its caller is inside compiled code
        # (the simulator, or a port's Eval) is a callback from C++
        if event == "c_call":
            in_c_call[id(frame)] += 1
        elif event in ("c_return", "c_exception"):
            in_c_call[id(frame)] -= 1
        elif event == "call" and in_c_call[id(frame.f_back)] > 0 and frame.f_code.co_filename.startswith(ours):
            code = frame.f_code
            counts[f"{code.co_filename.rsplit('/', 2)[-1]}:{code.co_name}"] += 1

    advance = simulator.AdvanceTo
    sys.setprofile(count)
    try:
        advance(0.5 + seconds)
    finally:
        sys.setprofile(None)
    ticks = seconds / scenario.plant_time_step
    return sum(counts.values()) / ticks, {name: n / ticks for name, n in counts.most_common()}


def closed_loop_parts(seconds: float, estimator: bool, physics: str = "drake") -> tuple[float, dict[str, float]]:
    """Wall time (s) per 1 ms tick of the closed-loop trot after its start,
    in all and per part (TIMED_PARTS, MuJoCo's step, and the rest: Drake's
    simulator), each per-tick callback under a perf_counter timer (no
    profiler; the timers add well under a microsecond a call)."""
    from cheetah3.diagrams.mujoco_plant import MujocoPlant  # MuJoCo loads only for its runs

    parts = dict(TIMED_PARTS)
    if physics == "mujoco":
        parts[(MujocoPlant, "_step")] = "MuJoCo's step (its plant's callback)"
    spent = dict.fromkeys(parts.values(), 0.0)
    originals = {key: getattr(*key) for key in parts}

    def timed(method, part):
        def call(self, *args, **kwargs):
            start = time.perf_counter()
            try:
                return method(self, *args, **kwargs)
            finally:
                spent[part] += time.perf_counter() - start

        return call

    for (owner, name), part in parts.items():
        setattr(owner, name, timed(originals[(owner, name)], part))
    try:
        simulator = start_simulator(build_diagram(_scenario(seconds + 0.5, estimator, physics)))
        simulator.AdvanceTo(0.5)  # past the start-up
        for part in spent:
            spent[part] = 0.0
        start = time.perf_counter()
        simulator.AdvanceTo(0.5 + seconds)
        total = time.perf_counter() - start
    finally:
        for (owner, name), method in originals.items():
            setattr(owner, name, method)
    ticks = seconds / _scenario(seconds, estimator, physics).plant_time_step
    spent["the MPC's per-tick check"] -= spent["the MPC's plans"]  # the check makes the plans
    spent["the rest: Drake's simulator"] = total - sum(spent.values())
    return total / ticks, {part: t / ticks for part, t in spent.items()}


def diagram_census(diagram) -> dict[str, int]:
    """The diagram's leaf systems, those written in Python, and its loggers."""
    leaves = []
    pending = [diagram]
    while pending:
        system = pending.pop()
        if isinstance(system, Diagram):
            pending.extend(system.GetSystems())
        else:
            leaves.append(system)
    python = [s for s in leaves if isinstance(s, LeafSystem) and not type(s).__module__.startswith("pydrake")]
    loggers = [s for s in leaves if isinstance(s, VectorLogSink)]
    return {"leaf systems": len(leaves), "in Python": len(python), "loggers": len(loggers)}


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--seconds", type=float, default=4.0)
    parser.add_argument("--repeats", type=int, default=3, help="pairs of runs (closed loop, plant alone)")
    parser.add_argument("--ground-truth", action="store_true", help="feed the controller the plant's state")
    parser.add_argument(
        "--physics",
        choices=PHYSICS_ENGINES,
        default="drake",
        help="mujoco: time MuJoCo beside Drake (closed loop and plant alone); the callbacks and profile on it",
    )
    parser.add_argument("--out", type=Path, help="write the report there too, stamped with the commit")
    args = parser.parse_args(argv)
    estimator = not args.ground_truth
    report: list[str] = []

    def say(line: str = "") -> None:
        print(line, flush=True)
        report.append(line)

    engines = dict.fromkeys(["drake", args.physics])
    # the closed loop and its plant alone, back to back, `--repeats` times:
    # the machine's speed drifts (this 2-core VM has phases 2.5 times
    # apart), so each ratio is of a pair measured together, and their
    # median and range are printed
    pairs = {physics: interleaved_runs(args.seconds, estimator, physics, args.repeats) for physics in engines}
    for physics, measured in pairs.items():
        closed = [pair[0] for pair in measured]
        say(
            f"trot on {physics}, {args.seconds:g} s simulated, estimator {'on' if estimator else 'off'}: real-time "
            f"factor best {1e-3 / min(closed):.2f}, all {[round(1e-3 / step, 2) for step in closed]} "
            f"({min(closed) * 1e6:.0f} us of wall time per 1 ms step at best)"
        )
    plant_steps = {name: plant_alone_step_time(args.seconds, name) for name in CONTACT_APPROXIMATIONS}
    others = ", ".join(f"{name} {step * 1e6:.0f} us" for name, step in plant_steps.items())
    say(
        f"the Drake plant alone (standing under Drake's C++ PID, no Python systems) per contact approximation: {others}"
    )
    if args.physics == "mujoco":
        wrapped = float(np.median([pair[1] for pair in pairs["mujoco"]]))
        bare = mj_step_time(args.seconds)
        say(
            f"MuJoCo's plant alone (MujocoPlant in the same diagram, one Python callback a step): "
            f"{wrapped * 1e6:.0f} us a step (median), bare mj_step {bare * 1e6:.0f} us; the LeafSystem's copies "
            f"and ports the other {(wrapped - bare) * 1e6:.0f} us"
        )
    limits = {"drake": 2.0, "mujoco": 2.5}  # issue 37's
    say(
        f"\n| engine | closed loop (us a 1 ms step, median) | plant alone (median) | ratio, median of {args.repeats} "
        "pairs | range | at most | plant alone on the trot's own states (median) | ratio to it, median | "
        "controller and sensors (us, closed loop less plant alone, median) |"
    )
    say("|---|---|---|---|---|---|---|---|---|")
    for name, measured in pairs.items():
        closed, alone, on_trot = (float(np.median(values)) for values in zip(*measured, strict=True))
        ratios = [c / a for c, a, _ in measured]
        ratios_on_trot = [c / t for c, _, t in measured]
        controller = float(np.median([c - a for c, a, _ in measured]))
        say(
            f"| {name} | {closed * 1e6:.0f} | {alone * 1e6:.0f} | {np.median(ratios):.2f} | "
            f"{min(ratios):.2f}-{max(ratios):.2f} | {limits[name]:g} | {on_trot * 1e6:.0f} | "
            f"{np.median(ratios_on_trot):.2f} | {controller * 1e6:.0f} |"
        )
    say("\nthe closed loop's parts per 1 ms tick (timed in place):")
    for name in engines:
        say(f"  {name}:")
        census = diagram_census(build_diagram(_scenario(args.seconds, estimator, name)).diagram)
        say("    the diagram: " + ", ".join(f"{count} {what}" for what, count in census.items()))
        in_place, parts = closed_loop_parts(min(args.seconds, 2.0), estimator, name)
        say(f"    timed in place, {in_place * 1e6:.0f} us a tick:")
        for part, seconds in parts.items():
            say(f"      {part:42s} {seconds * 1e6:6.1f} us")
    per_tick, per_function = python_callbacks_per_tick(min(args.seconds, 2.0), estimator, args.physics)
    every_tick = sum(rate for rate in per_function.values() if rate > 0.99)
    say(
        f"\nPython callbacks per 1 ms tick: {per_tick:.2f} ({every_tick:.2f} every tick, "
        f"{per_tick - every_tick:.2f} at the MPC's rate and in the loggers)"
    )
    for name, rate in per_function.items():
        say(f"  {name:60s} {rate:6.3f}")
    simulation = build_diagram(_scenario(args.seconds, estimator, args.physics))
    profiler = cProfile.Profile()
    profiler.enable()
    run_diagram(simulation)
    profiler.disable()
    stats = pstats.Stats(profiler).stats
    shares = collections.defaultdict(float)
    total = 0.0
    for (filename, _, function), (_, _, exclusive, _, _) in stats.items():
        if function == "<built-in method gc.collect>":
            continue  # run_diagram's collection before its loop: set-up
        total += exclusive
        if filename == "~":
            owner = next((name for fragment, name in COMPILED_OWNERS if fragment in function), "other Python")
        else:
            owner = next((name for fragment, name in OWNERS if fragment in filename), "other Python")
        shares[owner] += exclusive
    say(f"\nwhere the time goes (profiled, {total:.2f} s in all; profiling slows Python down):")
    for owner, seconds in sorted(shares.items(), key=lambda item: -item[1]):
        say(f"  {owner:48s} {seconds:7.3f} s  {100 * seconds / total:5.1f} %")
    if args.out is not None:
        results_file.write_text(args.out, "\n".join(report) + "\n", results_file.measured_on())


if __name__ == "__main__":
    main()
