"""A run of a scenario, simulated or on hardware: the station (diagrams.station),
the state estimator and the controller sub-diagram (diagrams.controller) in
one Diagram, with its loggers; and the one run loop that serves both
`cheetah3 simulate` and `cheetah3 hardware`.

The loop advances the simulator in chunks: a quarter second at a time in
simulation (as fast as the machine goes), one control period at a time on
hardware, each started at its own deadline on the wall clock (a late tick
starts at once, and the loop does not run the ticks it owes back to back).
Every quarter second it reports progress and checks for the end: a fall (on
the ground truth where there is one, the estimate on a robot), or the
safety supervisor having stopped the motors. Ctrl-C ends it too, with
everything recorded so far; on hardware every end goes through the
supervisor's damped stop. Nothing it keeps per tick grows with the run: the
loggers are Drake's, the hardware loop's timings go to arrays allocated
once, and the garbage collector's set-up objects are frozen.
"""

from __future__ import annotations

import dataclasses
import gc
import time
from collections.abc import Callable

import numpy as np
from pydrake.common import RandomGenerator
from pydrake.geometry import MeshcatVisualizer
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import LogVectorOutput

from cheetah3.hardware.operator_modes import OperatorMode
from cheetah3.hardware.safety_supervisor import SupervisorState
from cheetah3.robot.robot_description import FOOT_FRAME_NAMES, RobotDescription
from cheetah3.robot.robot_state import ROBOT_STATE_SIZE
from cheetah3.systems.operator_command import OperatorCommandSource
from cheetah3.systems.operator_input import OperatorInput
from cheetah3.systems.state_estimator import StateEstimator
from diagrams.contact_logger import FootContactLogger
from diagrams.controller import LocomotionController, make_locomotion_controller
from diagrams.hardware import LoopTiming, TickLog, wait_until
from diagrams.live_view import EstimatedRobotView, add_plan_drawer
from diagrams.rerun_stream import add_rerun_streamer
from diagrams.scenario import Scenario
from diagrams.simulated_robot import has_fallen
from diagrams.station import Station, make_station

LOGGED_SIGNALS = (
    "command",
    "scheduled_contact",
    "foot_forces",
    "footholds",
    "swing_targets",
    "joint_torques",
    "contact",
    "ground_plane",
    "active_gait",
)
CHECK_PERIOD = 0.25  # s between progress reports and checks for the end


@dataclasses.dataclass
class RunDiagram:
    """The built diagram and the handles a run needs. `state_logger` logs
    the ground truth in simulation and the estimate on hardware;
    `contact_logger` is None on hardware."""

    scenario: Scenario
    description: RobotDescription
    diagram: object
    station: Station
    controller: LocomotionController
    estimator: StateEstimator | None
    state_logger: object
    estimate_logger: object | None
    signal_loggers: dict
    contact_logger: FootContactLogger | None
    real_time: bool = False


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
    a hardware run always is). `meshcat`: draw the run there live
    (diagrams.live_view). `rerun_address`: stream it live to a rerun viewer
    there (diagrams.rerun_stream)."""
    description = scenario.robot_description()
    station = make_station(scenario, description, hardware, emulate)
    builder = DiagramBuilder()
    robot = builder.AddNamedSystem("station", station.diagram)
    if operator is None:
        operator = OperatorCommandSource(
            scenario.commands,
            scenario.nominal_body_height,
            scenario.command_limits,
            scenario.initial_body_height,
            scenario.gait_library(),
        )
    controller = make_locomotion_controller(description, scenario.controller, operator, scenario.actuators)
    control = builder.AddNamedSystem("controller", controller.diagram)
    estimator = None
    if hardware or scenario.state_source == "estimator":
        estimator = builder.AddNamedSystem(
            "state_estimator",
            StateEstimator(description, scenario.controller.leg_control_period, scenario.controller.estimator),
        )
        builder.Connect(robot.GetOutputPort("imu"), estimator.GetInputPort("imu"))
        builder.Connect(robot.GetOutputPort("joint_encoders"), estimator.GetInputPort("joint_encoders"))
        builder.Connect(control.GetOutputPort("leg_state"), estimator.GetInputPort("leg_state"))
        builder.Connect(estimator.get_output_port(), control.GetInputPort("robot_state"))
    else:
        builder.Connect(robot.GetOutputPort("ground_truth"), control.GetInputPort("robot_state"))
    builder.Connect(control.GetOutputPort("joint_torques"), robot.GetInputPort("joint_torques"))
    builder.Connect(robot.GetOutputPort("measured_torques"), control.GetInputPort("measured_torques"))
    if hardware:
        builder.Connect(control.GetOutputPort("mode_request"), robot.GetInputPort("mode_request"))
        builder.Connect(robot.GetOutputPort("operator_mode"), control.GetInputPort("operator_mode"))

    period = scenario.log_period
    estimate_logger = None if estimator is None else LogVectorOutput(estimator.get_output_port(), builder, period)
    state_logger = (
        estimate_logger if hardware else LogVectorOutput(robot.GetOutputPort("ground_truth"), builder, period)
    )
    signal_loggers = {name: LogVectorOutput(control.GetOutputPort(name), builder, period) for name in LOGGED_SIGNALS}
    shown_state = estimator.get_output_port() if hardware else robot.GetOutputPort("ground_truth")
    if meshcat is not None:
        _add_live_view(builder, description, meshcat, robot, control, shown_state, hardware)
    if rerun_address is not None:
        add_rerun_streamer(builder, description, rerun_address, shown_state, control)
    contact_logger = None
    if not hardware:
        plant, model = station.robot.plant, station.robot.model
        feet = [plant.GetBodyByName(name, model).index() for name in FOOT_FRAME_NAMES]
        contact_logger = builder.AddNamedSystem(
            "foot_contact_logger", FootContactLogger(feet, period, int(np.ceil(scenario.duration / period)) + 2)
        )
        builder.Connect(robot.GetOutputPort("contact_results"), contact_logger.get_input_port())
    diagram = builder.Build()
    diagram.set_name("cheetah3_hardware" if hardware else "cheetah3_simulation")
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
        contact_logger,
        real_time,
    )


def _add_live_view(builder, description, meshcat, robot, control, state_port, hardware: bool) -> None:
    """The robot in Meshcat (the plant's geometry in simulation, the
    estimate drawn on hardware) and the plan over it."""
    if hardware:
        EstimatedRobotView(builder, description, state_port, meshcat)
    else:
        MeshcatVisualizer.AddToBuilder(builder, robot.GetOutputPort("query_object"), meshcat)
    add_plan_drawer(builder, description, meshcat, state_port, control)


@dataclasses.dataclass
class ScenarioRun:
    """What a run recorded: sample times, robot states (n, 37, canonical
    layout: the ground truth in simulation and emulation, the estimate on a
    robot), controller signals by name (n, size), foot contact forces and
    points (n, 4, 3; none on hardware), MPC solve records, fall, wall-clock
    time, whether the run was interrupted (Ctrl-C) before its end, on
    hardware the loop's timing, and how many non-finite values the
    estimator and the leg controller kept from the robot (`non_finite`)."""

    times: np.ndarray
    robot_states: np.ndarray
    signals: dict
    contact_times: np.ndarray
    contact_forces: np.ndarray
    contact_points: np.ndarray
    mpc_records: list
    fell: bool
    time_of_fall: float | None
    duration: float
    wall_time: float
    interrupted: bool = False
    loop_timing: LoopTiming | None = None
    non_finite: dict = dataclasses.field(default_factory=dict)


def start_simulator(run: RunDiagram) -> Simulator:
    """A simulator of the diagram at the scenario's initial state (the
    random state from its seed; in simulation the robot standing),
    initialised: the estimator's first estimate and the MPC's first plan
    made."""
    simulator = Simulator(run.diagram)
    if run.real_time and not run.station.hardware:
        simulator.set_target_realtime_rate(1.0)
    context = simulator.get_mutable_context()
    run.diagram.SetRandomContext(context, RandomGenerator(run.scenario.sensors.seed))
    run.station.set_initial_state(run.scenario, run.description, context)
    simulator.Initialize()
    return simulator


class _HardwareClock:
    """The hardware loop's pacing and timing: ticks at their deadlines, the
    emulated robot's ground truth sampled at the log period, into arrays
    allocated once."""

    def __init__(self, run: RunDiagram):
        scenario = run.scenario
        self.period = scenario.controller.leg_control_period
        self.legs = run.station.legs
        self.rig = run.station.rig
        stop_ticks = int(np.ceil((self.legs.supervisor.limits.damping_duration + 0.1) / self.period)) + 3
        total_ticks = int(np.ceil(scenario.duration / self.period - 1e-9)) + stop_ticks
        self.ticks = TickLog(total_ticks + 1)
        self.every = max(1, int(round(scenario.log_period / self.period)))
        self.truth_times = np.full(total_ticks // self.every + 2, 0.0)
        self.truth_states = np.full((len(self.truth_times), ROBOT_STATE_SIZE), 0.0)
        self.truth_count = 0
        self.tick = 0
        self.start = time.perf_counter()

    def advance(self, simulator: Simulator, until: float) -> None:
        """One tick, started at its deadline."""
        self.tick += 1
        wait_until(self.start + (self.tick - 1) * self.period)
        tick_start = time.perf_counter()
        simulator.AdvanceTo(until)
        self.ticks.record(tick_start, time.perf_counter() - tick_start, self.legs.log.last_device_time())
        if self.tick % self.every == 0:
            self.sample_truth()

    def sample_truth(self) -> None:
        """Keeps the emulated robot's ground truth now (none on a robot)."""
        if self.rig is not None and self.truth_count < len(self.truth_times):
            self.truth_times[self.truth_count] = self.rig.time
            self.truth_states[self.truth_count] = self.rig.robot_state()
            self.truth_count += 1

    def timing(self) -> LoopTiming:
        log = self.legs.log
        count = min(log.count, log.capacity)
        return self.ticks.timing(log.durations[2:count], self.period)

    def damped_stop(self, simulator: Simulator) -> None:
        """Runs the loop, paced, while the supervisor damps the joints (its
        time, on its wall clock) and until the motors are out of motor mode."""
        supervisor = self.legs.supervisor
        context = simulator.get_context()
        self.start = time.perf_counter() - self.tick * self.period  # a late end does not rush its ticks
        for _ in range(int(np.ceil((supervisor.limits.damping_duration + 0.1) / self.period)) + 2):
            stopped = supervisor.state == SupervisorState.STOPPED
            self.advance(simulator, context.get_time() + self.period)
            if stopped:
                self.advance(simulator, context.get_time() + self.period)  # the exit-motor-mode frames go out
                return


def run_diagram(
    run: RunDiagram,
    progress: Callable[[float, float, LoopTiming | None], None] | None = None,
    stop_on_fall: bool = True,
) -> ScenarioRun:
    """Runs the scenario's duration (see the module docstring) and returns
    what was recorded. `progress(t, duration, loop_timing)` is called every
    quarter second (loop_timing None in simulation)."""
    scenario = run.scenario
    simulator = start_simulator(run)
    context = simulator.get_mutable_context()
    station = run.station
    clock = _HardwareClock(run) if station.hardware else None
    if clock is not None:
        clock.sample_truth()
    truth_port = None if station.hardware else run.diagram.GetSubsystemByName("station").GetOutputPort("ground_truth")
    gc.collect()
    gc.freeze()  # set-up objects out of the collector's reach: no pauses to scan them
    fell_at = None
    interrupted = False
    start = time.perf_counter()
    checks = 0
    try:
        try:
            t = 0.0
            while t < scenario.duration - 1e-9:
                if clock is not None:
                    t = min(clock.tick * clock.period + clock.period, scenario.duration)
                    clock.advance(simulator, t)
                else:
                    t = min(t + CHECK_PERIOD, scenario.duration)
                    simulator.AdvanceTo(t)
                if t < (checks + 1) * CHECK_PERIOD - 1e-9 and t < scenario.duration - 1e-9:
                    continue
                checks += 1
                if progress is not None:
                    progress(t, scenario.duration, None if clock is None else clock.timing())
                if _can_fall(station) and has_fallen(
                    _truth(run, clock, truth_port, context), run.description.nominal_body_height
                ):
                    fell_at = t
                    if stop_on_fall:
                        break
                if station.hardware and station.legs.supervisor.state == SupervisorState.STOPPED:
                    break
        except KeyboardInterrupt:
            interrupted = True
        duration, wall_time = float(context.get_time()), time.perf_counter() - start
        if clock is not None:
            supervisor = station.legs.supervisor
            now = station.legs.transport.clock()
            if interrupted:
                supervisor.trip("operator interrupt (Ctrl-C)", now)
            elif supervisor.state not in (SupervisorState.DAMPING, SupervisorState.STOPPED):
                supervisor.stop("end of the scenario", now)
            clock.damped_stop(simulator)
    finally:
        gc.unfreeze()
        station.close()
    return _recorded(run, context, clock, fell_at, duration, wall_time, interrupted)


def _can_fall(station: Station) -> bool:
    """A fall counts in simulation, and on hardware in locomotion (a robot
    lying, or standing up, is not one that has fallen)."""
    modes = None if station.legs is None else station.legs.modes
    return modes is None or modes.mode == OperatorMode.LOCOMOTION


def _truth(run: RunDiagram, clock: _HardwareClock | None, truth_port, context) -> np.ndarray:
    """The robot's state now: the ground truth where there is one."""
    if clock is None:
        return truth_port.Eval(run.diagram.GetSubsystemByName("station").GetMyContextFromRoot(context))
    if clock.rig is not None:
        return clock.rig.robot_state()
    return run.estimator.get_output_port().Eval(run.estimator.GetMyContextFromRoot(context))


def _recorded(run, context, clock, fell_at, duration, wall_time, interrupted) -> ScenarioRun:
    signals = {name: logger.FindLog(context).data().T for name, logger in run.signal_loggers.items()}
    if run.estimate_logger is not None:
        signals["estimated_state"] = run.estimate_logger.FindLog(context).data().T
    if clock is not None and clock.rig is not None:
        times = clock.truth_times[: clock.truth_count].copy()
        states = clock.truth_states[: clock.truth_count].copy()
    else:
        log = run.state_logger.FindLog(context)
        times, states = log.sample_times(), log.data().T.reshape(-1, ROBOT_STATE_SIZE)
    time_of_fall = None
    standing = run.description.nominal_body_height
    if fell_at is not None:
        # the first sample of the last stretch of fallen ones up to the fall
        upright = [
            i for i, (t, x) in enumerate(zip(times, states)) if t <= fell_at + 1e-9 and not has_fallen(x, standing)
        ]
        first = upright[-1] + 1 if upright else 0
        time_of_fall = float(times[first]) if first < len(times) else fell_at
    if run.contact_logger is not None:
        contact = run.contact_logger
        contact_times, contact_forces, contact_points = np.array(contact.times), contact.forces, contact.points
    else:
        contact_times, contact_forces, contact_points = np.zeros(0), np.zeros((0, 4, 3)), np.zeros((0, 4, 3))
    return ScenarioRun(
        times=times,
        robot_states=states,
        signals=signals,
        contact_times=contact_times,
        contact_forces=contact_forces,
        contact_points=contact_points,
        mpc_records=list(run.controller.mpc.records),
        fell=fell_at is not None,
        time_of_fall=time_of_fall,
        duration=duration,
        wall_time=wall_time,
        interrupted=interrupted,
        loop_timing=None if clock is None else clock.timing(),
        non_finite={
            "estimator_samples": 0 if run.estimator is None else run.estimator.rejected_samples(context),
            "leg_controller_ticks": run.controller.leg_controller.non_finite_ticks(context),
        },
    )


__all__ = ["build_diagram", "run_diagram", "start_simulator", "RunDiagram", "ScenarioRun", "LOGGED_SIGNALS"]
