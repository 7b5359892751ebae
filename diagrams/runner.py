"""A run of a scenario, simulated or on hardware: the station (a Station of
diagrams.station: simulated or real), the state estimator and the
controller sub-diagram (diagrams.controller) in one Diagram, with its
loggers; and the one run loop that serves both `cheetah3 simulate` and
`cheetah3 hardware`. It picks the station (make_station) and the clock
(make_clock) and asks nothing else of which they are.

A run is a function of its context: the built diagram holds no state of its
own (every system keeps its state in the context, the loggers are Drake's),
so that running one built diagram twice, from fresh contexts with the same
seed, gives the same run.

The loop advances the simulator a quarter second at a time (SimulationClock:
as fast as the machine goes; HardwareClock: tick by tick at the deadlines of
the wall clock, diagrams.run_clock), reports progress and checks for the
end: a fall (of the ground truth where there is one, of the estimate on a
robot), or the station having stopped (a robot's supervisor). Ctrl-C ends
it too, with everything recorded so far; the station's `finish` then runs
(on hardware the supervisor's damped stop). Nothing it keeps per tick grows
with the run, and the garbage collector's set-up objects are frozen.
"""

from __future__ import annotations

import dataclasses
import gc
import logging
import time
from collections.abc import Callable
from typing import TYPE_CHECKING

import numpy as np
from pydrake.common import RandomGenerator
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder

from cheetah3.controller.convex_mpc import MpcSolveRecord, solve_records
from cheetah3.controller.operator_command import OperatorCommandSource
from cheetah3.controller.operator_input import OperatorInput
from cheetah3.controller.state_estimator import StateEstimator
from cheetah3.diagrams.controller import LocomotionController, make_locomotion_controller
from cheetah3.diagrams.run_clock import HardwareClock, SimulationClock
from cheetah3.diagrams.scenario import Scenario
from cheetah3.diagrams.signal_log import LoggedSignal, SignalLog
from cheetah3.diagrams.simulated_robot import has_fallen
from cheetah3.diagrams.simulated_station import SimulatedStation
from cheetah3.diagrams.station import Station
from cheetah3.hardware.loop_timing import LoopTiming
from cheetah3.robot.robot_description import RobotDescription
from cheetah3.robot.robot_state import ROBOT_STATE_SIZE
from cheetah3.signals import LegStateVector, MpcPlanVector, MpcSolveRecordVector, PlannerLinkVector

if TYPE_CHECKING:  # rerun, MuJoCo and python-can load only for the runs that use them
    from cheetah3.diagrams.rerun_stream import RerunStreamer

LOGGER = logging.getLogger("cheetah3.run")

# the controller's outputs logged every log period, by name
LOGGED_SIGNALS = ("command", "leg_state", "plan", "gait_timing", "foot_forces", "swing_targets", "joint_torques")
# the fields of the logged named vectors that a run's signals also hold by name
SIGNAL_FIELDS = {
    "contact": ("leg_state", LegStateVector, "contact"),
    "scheduled_contact": ("leg_state", LegStateVector, "scheduled"),
    "contact_probability": ("leg_state", LegStateVector, "probability"),
    "ground_plane": ("leg_state", LegStateVector, "ground_plane"),
    "footholds": ("plan", MpcPlanVector, "footholds"),
}
CHECK_PERIOD = 0.25  # s between progress reports and checks for the end


def make_station(
    scenario: Scenario, description: RobotDescription, hardware: bool = False, emulate: bool = False
) -> Station:
    """The simulated station (hardware=False; the scenario's simulated
    world, diagrams.simulated_world, on its physics engine), or the real one: on the
    scenario's buses and IMU port, or (emulate=True) on Unix-datagram buses
    (in a temporary folder) to emulated motors backed by a simulated robot,
    in this process. HardwareUnavailable (one line) for a bus or IMU port
    that cannot be opened."""
    if hardware:
        from cheetah3.diagrams.hardware_station import HardwareStation

        return HardwareStation(scenario, description, emulate)
    return SimulatedStation(scenario, description)


def make_clock(station: Station, scenario: Scenario, real_time: bool) -> SimulationClock | HardwareClock:
    """The clock of a run on `station`: tick by tick on the wall clock for a
    robot's (paced) station, else as fast as it goes (`real_time`: at the
    wall clock's rate)."""
    if station.paced:
        return HardwareClock(
            scenario.controller.leg_control_period,
            scenario.duration,
            station.legs.damping_duration,
            station.exchange_waits,
            station.exchange_durations,
        )
    return SimulationClock(real_time)


@dataclasses.dataclass
class RunDiagram:
    """The built diagram and the handles a run needs: the logged robot
    state (`state_logger`: the ground truth where there is one, the
    estimate on a robot), the logged estimate (None without an estimator),
    the controller's logged signals, and the MPC's solve records; each a
    LoggedSignal of the run's one logger (diagrams.signal_log)."""

    scenario: Scenario
    description: RobotDescription
    diagram: object
    station: Station
    controller: LocomotionController
    estimator: StateEstimator | None
    state_logger: LoggedSignal
    estimate_logger: LoggedSignal | None
    signal_loggers: dict[str, LoggedSignal]
    solve_logger: LoggedSignal
    real_time: bool = False
    rerun_streamer: RerunStreamer | None = None

    def close(self) -> None:
        """Flushes and closes the live rerun stream (if any); the diagram's
        station closes with each run."""
        if self.rerun_streamer is not None:
            self.rerun_streamer.close()


def scheduled_operator(scenario: Scenario) -> OperatorCommandSource:
    """The operator of the scenario's schedule of commands, rate-limited by
    its command_limits, on its robot's gaits."""
    return OperatorCommandSource(
        scenario.commands,
        scenario.nominal_body_height,
        scenario.command_limits,
        scenario.initial_body_height,
        scenario.gait_library(),
    )


def build_diagram(
    scenario: Scenario,
    hardware: bool = False,
    emulate: bool = False,
    operator: OperatorInput | None = None,
    real_time: bool = False,
    meshcat=None,
    rerun_address: str | None = None,
) -> RunDiagram:
    """The station of `scenario` (simulated, or real: see make_station),
    the estimator on its sensors (or, in a ground-truth simulation, the
    plant's state) feeding the controller, and the loggers. `operator`:
    who commands (default: the scenario's schedule). `real_time`: a
    simulation paced at the wall clock's rate (for a live operator or view;
    a hardware run always is). `meshcat`: draw the run there live, the
    camera following the body, and record it for a replay
    (diagrams.live_view: publish_replay). `rerun_address`: stream it live to a rerun viewer
    there (diagrams.rerun_stream)."""
    description = scenario.robot_description()
    station = make_station(scenario, description, hardware, emulate)
    builder = DiagramBuilder()
    robot = builder.AddNamedSystem("station", station.diagram)
    if operator is None:
        operator = scheduled_operator(scenario)
    if hardware and scenario.controller.mpc.planner == "in_loop":
        LOGGER.warning(
            "controller.mpc.planner is in_loop: the control loop waits for every MPC solve "
            "(planner: process plans beside it, as the shipped hardware scenarios do)"
        )
    controller = make_locomotion_controller(
        description,
        scenario.controller,
        operator,
        scenario.actuators,
        planner_priority=scenario.hardware.planner_priority() if hardware else 0,
    )
    control = builder.AddNamedSystem("controller", controller.diagram)
    estimator = None
    if station.feeds_ground_truth(scenario):
        builder.Connect(robot.GetOutputPort("ground_truth"), control.GetInputPort("robot_state"))
    else:
        estimator = builder.AddNamedSystem(
            "state_estimator",
            StateEstimator(
                description,
                scenario.controller.leg_control_period,
                scenario.controller.estimator,
                controller.kinematics,
            ),
        )
        builder.Connect(robot.GetOutputPort("imu"), estimator.GetInputPort("imu"))
        builder.Connect(robot.GetOutputPort("joint_encoders"), estimator.GetInputPort("joint_encoders"))
        builder.Connect(control.GetOutputPort("leg_state"), estimator.GetInputPort("leg_state"))
        builder.Connect(estimator.get_output_port(), control.GetInputPort("robot_state"))
    builder.Connect(control.GetOutputPort("joint_torques"), robot.GetInputPort("joint_torques"))
    builder.Connect(robot.GetOutputPort("measured_torques"), control.GetInputPort("measured_torques"))
    station.connect_supervision(builder, robot, control)

    period = scenario.log_period
    estimate_port = None if estimator is None else estimator.get_output_port()
    truth = station.truth_port(robot, estimate_port)
    # every logged signal in one logger (diagrams.signal_log): the robot
    # state, the estimate, the controller's signals, the MPC's solve
    # records and the station's (a simulation's foot contacts), the solve
    # records sampled at the log period like the others (every tick would
    # take 48 kB a second): an update followed by another within
    # a period is missed by the log, not by the record's counts
    # (ScenarioRun.mpc_totals)
    logged = {"robot_state": truth}
    if estimate_port is not None and truth is not estimate_port:
        logged["estimated_state"] = estimate_port
    logged.update({name: control.GetOutputPort(name) for name in (*LOGGED_SIGNALS, "solve_record")})
    logged.update(station.logged_signals(robot))
    log = SignalLog(builder, logged, period, "run_log")
    state_logger = log.signal("robot_state")
    estimate_logger = None
    if estimate_port is not None:
        estimate_logger = state_logger if truth is estimate_port else log.signal("estimated_state")
    signal_loggers = {name: log.signal(name) for name in LOGGED_SIGNALS}
    solve_logger = log.signal("solve_record")
    station.add_loggers(builder, robot, period, log)
    if meshcat is not None:
        from cheetah3.diagrams.live_view import add_camera_follower, add_plan_drawer, start_replay

        station.add_live_view(builder, robot, description, meshcat, estimate_port)
        add_plan_drawer(builder, description, meshcat, truth, control, controller.horizon)
        add_camera_follower(builder, description, meshcat, truth)
        start_replay(meshcat)
    streamer = None
    if rerun_address is not None:
        from cheetah3.diagrams.rerun_stream import add_rerun_streamer

        streamer = add_rerun_streamer(builder, description, rerun_address, truth, control, scenario.terrain)
    diagram = builder.Build()
    diagram.set_name("cheetah3_run")
    return RunDiagram(
        scenario,
        description,
        diagram,
        station,
        controller,
        estimator,
        state_logger,
        estimate_logger,
        signal_loggers,
        solve_logger,
        real_time,
        streamer,
    )


@dataclasses.dataclass
class ScenarioRun:
    """What a run recorded: sample times, robot states (n, 37, canonical
    layout: the ground truth in simulation and emulation, the estimate on a
    robot), controller signals by name (n, size; the logged named vectors,
    and the fields of SIGNAL_FIELDS), foot contact forces and points (n, 4,
    3; none on hardware), MPC solve records, fall, wall-clock time, whether
    the run was interrupted (Ctrl-C) before its end, on hardware the loop's
    timing and the station's state (`hardware`), and how many non-finite
    values the estimator and the leg controller kept from the robot
    (`non_finite`)."""

    times: np.ndarray
    robot_states: np.ndarray
    signals: dict
    contact_times: np.ndarray
    contact_forces: np.ndarray
    contact_points: np.ndarray
    mpc_records: list[MpcSolveRecord]
    fell: bool
    time_of_fall: float | None
    duration: float
    wall_time: float
    interrupted: bool = False
    loop_timing: LoopTiming | None = None
    non_finite: dict = dataclasses.field(default_factory=dict)
    hardware: dict = dataclasses.field(default_factory=dict)
    # the MPC's counts over the whole run (updates, failures, non_finite) and
    # its longest solve (s): exact, where mpc_records is sampled
    mpc_totals: dict = dataclasses.field(default_factory=dict)


def new_context(run: RunDiagram, seed: int | None = None):
    """A fresh context of the run's diagram, its random state drawn from
    `seed` (default: the scenario's sensors.seed). Its default state is the
    scenario's start (in simulation the robot standing at rest), so this is
    what Drake's RandomSimulation makes of the diagram too."""
    context = run.diagram.CreateDefaultContext()
    run.diagram.SetRandomContext(context, RandomGenerator(run.scenario.sensors.seed if seed is None else seed))
    return context


def start_simulator(run: RunDiagram, context=None) -> Simulator:
    """A simulator of the diagram on `context` (default: new_context(run)),
    initialised: the estimator's first estimate and the MPC's first plan
    made."""
    simulator = Simulator(run.diagram, new_context(run) if context is None else context)
    simulator.Initialize()
    return simulator


def run_diagram(
    run: RunDiagram,
    progress: Callable[[float, float, LoopTiming | None, dict], None] | None = None,
    stop_on_fall: bool = True,
    context=None,
) -> ScenarioRun:
    """Runs the scenario's duration (see the module docstring) from
    `context` (default: a new one, new_context(run)) and returns what was
    recorded. `progress(t, duration, loop_timing, status)` is called every
    quarter second (loop_timing None in simulation; status the station's)."""
    scenario, station = run.scenario, run.station
    clock = make_clock(station, scenario, run.real_time)
    simulator = Simulator(run.diagram, new_context(run) if context is None else context)
    try:
        simulator.Initialize()
    except BaseException:  # (a planner process's first plan that never came): nothing left open
        station.close()
        run.controller.close()
        raise
    context = simulator.get_mutable_context()
    gc.collect()
    gc.freeze()  # set-up objects out of the collector's reach: no pauses to scan them
    # after the initialisation, which may wait (a planner process's first
    # plan), and after the collection, which may take a tenth of a second on
    # a loaded machine: a hardware loop's first deadlines then lie ahead, not
    # behind it (it would otherwise run the ticks it owes back to back)
    clock.prepare(simulator)
    fell_at = None
    interrupted = False
    start = time.perf_counter()
    try:
        try:
            t = float(context.get_time())
            while t < scenario.duration - 1e-9:
                t = min(t + CHECK_PERIOD, scenario.duration)
                clock.advance_to(simulator, t)
                if progress is not None:
                    progress(t, scenario.duration, clock.timing(context), station.status(context))
                if station.may_fall(context) and has_fallen(
                    run.state_logger.Eval(context), run.description.nominal_body_height
                ):
                    fell_at = t
                    if stop_on_fall:
                        break
                if station.has_stopped(context):
                    break
        except KeyboardInterrupt:
            interrupted = True
        duration, wall_time = float(context.get_time()), time.perf_counter() - start
        station.finish(simulator, clock, interrupted)
    finally:
        gc.unfreeze()
        station.close()
        run.controller.close()
    return _recorded(run, context, clock, fell_at, duration, wall_time, interrupted)


def recorded_run(run: RunDiagram, context, wall_time: float = 0.0) -> ScenarioRun:
    """What was recorded in `context`, a simulation of the run's diagram that
    something else advanced (Drake's RandomSimulation, MonteCarloSimulation
    or a Simulator of one's own): the run as run_diagram would return it,
    its fall found in the logged state (the run went on after it)."""
    log = run.state_logger.FindLog(context)
    standing = run.description.nominal_body_height
    fallen = [t for t, x in zip(log.sample_times(), log.data().T) if has_fallen(x, standing)]
    fell_at = float(fallen[0]) if fallen else None
    clock = SimulationClock()
    return _recorded(run, context, clock, fell_at, float(context.get_time()), wall_time, False)


def run_signals(run: RunDiagram, context) -> dict:
    """The logged controller signals by name (n, size), and the fields of
    SIGNAL_FIELDS read out of them by name."""
    signals = {name: logger.FindLog(context).data().T for name, logger in run.signal_loggers.items()}
    for name, (signal, layout, field) in SIGNAL_FIELDS.items():
        horizon = run.controller.horizon if layout.LAYOUT.per_step else 0
        signals[name] = signals[signal][:, layout.slice(field, horizon)]
    if run.estimate_logger is not None:
        signals["estimated_state"] = run.estimate_logger.FindLog(context).data().T
    return signals


def _recorded(run, context, clock, fell_at, duration, wall_time, interrupted) -> ScenarioRun:
    log = run.state_logger.FindLog(context)
    times, states = log.sample_times().copy(), log.data().T.reshape(-1, ROBOT_STATE_SIZE)
    time_of_fall = None
    standing = run.description.nominal_body_height
    if fell_at is not None:
        # the first sample of the last stretch of fallen ones up to the fall
        upright = [
            i for i, (t, x) in enumerate(zip(times, states)) if t <= fell_at + 1e-9 and not has_fallen(x, standing)
        ]
        first = upright[-1] + 1 if upright else 0
        time_of_fall = float(times[first]) if first < len(times) else fell_at
    record = run.station.record(context)
    return ScenarioRun(
        times=times,
        robot_states=states,
        signals=run_signals(run, context),
        contact_times=record.contact_times,
        contact_forces=record.contact_forces,
        contact_points=record.contact_points,
        mpc_records=solve_records(run.solve_logger.FindLog(context).data().T),
        fell=fell_at is not None,
        time_of_fall=time_of_fall,
        duration=duration,
        wall_time=wall_time,
        interrupted=interrupted,
        loop_timing=clock.timing(context),
        non_finite={
            "estimator_samples": 0 if run.estimator is None else run.estimator.rejected_samples(context),
            "leg_controller_ticks": run.controller.leg_controller.non_finite_ticks(context),
        },
        hardware=record.hardware,
        mpc_totals=_mpc_totals(run, context),
    )


def _mpc_totals(run: RunDiagram, context) -> dict:
    """The MPC's counts; with a planner process, its link's too (plans
    requested, delivered, late, dropped, the longest latency, s)."""
    mpc = run.controller.mpc
    mpc_context = mpc.GetMyContextFromRoot(context)
    last = MpcSolveRecordVector(mpc.GetOutputPort("solve_record").Eval(mpc_context))
    totals = {
        "updates": int(last.updates()),
        "failures": int(last.failures()),
        "non_finite": int(last.non_finite()),
        "max_solve_time": float(last.max_solve_time()),
    }
    if mpc.HasOutputPort("planner_link"):
        link = PlannerLinkVector(mpc.GetOutputPort("planner_link").Eval(mpc_context))
        totals["planner"] = {
            "requested": int(link.requested()),
            "delivered": int(link.delivered()),
            "late": int(link.late()),
            "dropped": int(link.dropped()),
            "max_latency": float(link.max_latency()),
        }
    return totals


__all__ = [
    "build_diagram",
    "make_clock",
    "make_station",
    "new_context",
    "recorded_run",
    "run_diagram",
    "run_signals",
    "scheduled_operator",
    "start_simulator",
    "RunDiagram",
    "ScenarioRun",
    "LOGGED_SIGNALS",
    "SIGNAL_FIELDS",
]
