"""The hardware diagram: the same controller sub-diagram as in simulation,
fed by the state estimator on the IMU and the joint encoders, driving the
leg motors over CAN through the safety supervisor, paced in real time.

With `emulate=True` the buses are python-can virtual buses and the motors
are the emulated controllers of diagrams.emulated_robot, backed by a
MultibodyPlant, in this process and in lock step (hardware-in-the-loop);
otherwise the buses are opened with the scenario's `hardware.interface` and
`channels`, and the IMU is the VectorNav at `hardware.imu_port`: a robot's,
or the emulator's of `cheetah3 emulate` (diagrams.emulator) in another
process.
"""

import dataclasses
import gc
import time
from collections.abc import Callable

import can
import numpy as np
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import LogVectorOutput

from cheetah3.hardware.can_transport import CanMotorTransport
from cheetah3.hardware.motor_layout import MotorAssignment, MotorLayout, default_layout
from cheetah3.hardware.motor_protocol import CHEETAH3_RANGES, MINI_CHEETAH_RANGES
from cheetah3.hardware.safety_supervisor import SafetyLimits, SafetySupervisor, SupervisorState
from cheetah3.hardware.vectornav import VectorNavImu, serial_reader
from cheetah3.robot.robot_description import RobotDescription
from cheetah3.robot.robot_state import ROBOT_STATE_SIZE
from cheetah3.systems.can_leg_hardware import CanLegHardware
from cheetah3.systems.imu_input import ImuInput
from cheetah3.systems.operator_command import OperatorCommandSource
from cheetah3.systems.state_estimator import StateEstimator
from diagrams.controller import make_locomotion_controller
from diagrams.emulated_robot import EmulatedRobot
from diagrams.scenario import Scenario
from diagrams.simulation import LOGGED_SIGNALS, SimulationRun, has_fallen

RANGES = {"cheetah3": CHEETAH3_RANGES, "mini_cheetah": MINI_CHEETAH_RANGES}


@dataclasses.dataclass
class HardwareDiagram:
    scenario: Scenario
    description: RobotDescription
    diagram: object
    hardware: CanLegHardware
    controller: object
    signal_loggers: dict
    estimate_logger: object
    rig: EmulatedRobot | None
    buses: list


def motor_layout(scenario: Scenario) -> MotorLayout:
    settings = scenario.hardware
    ranges = RANGES[settings.ranges]
    if not settings.channels:
        return default_layout(ranges, settings.channel_prefix)
    motors = [
        MotorAssignment(settings.channels[leg], joint + 1, 3 * leg + joint, ranges=ranges)
        for leg in range(4)
        for joint in range(3)
    ]
    return MotorLayout(tuple(motors))


class HardwareUnavailable(RuntimeError):
    """A bus or the IMU that cannot be opened; the message is one line."""


def _shut_down(buses) -> None:
    for bus in buses:
        bus.shutdown()


def open_buses(interface: str, channels: list[str]) -> dict:
    """channel -> python-can bus of `interface`; HardwareUnavailable (and
    none left open) if one cannot be opened."""
    buses = {}
    for channel in channels:
        try:
            buses[channel] = can.Bus(interface=interface, channel=channel)
        except (can.CanError, OSError, NotImplementedError, ValueError) as error:
            _shut_down(buses.values())
            detail = str(error).splitlines()[0] if str(error) else type(error).__name__
            message = f"hardware: cannot open CAN channel {channel!r} on {interface!r}: {detail}"
            raise HardwareUnavailable(message) from error
    return buses


def build_hardware(scenario: Scenario, emulate: bool, imu_read: Callable | None = None) -> HardwareDiagram:
    """Assembles the hardware diagram (see the module docstring)."""
    description = RobotDescription.from_urdf(scenario.robot_model_path)
    settings = scenario.hardware
    period = scenario.controller.leg_control_period
    layout = motor_layout(scenario)
    interface = "virtual" if emulate else settings.interface
    host_buses = open_buses(interface, layout.channels)
    buses = list(host_buses.values())
    rig = None
    device_step = None
    if emulate:
        device_buses = open_buses("virtual", layout.channels)
        buses += list(device_buses.values())
        height = scenario.initial_body_height or scenario.commands[0].commanded_body_height()
        rig = EmulatedRobot(
            description,
            layout,
            device_buses,
            period,
            scenario.plant_time_step,
            scenario.terrain,
            height,
            scenario.contact_approximation,
        )
        imu_read = rig.imu_sample
        device_step = rig.step
    elif imu_read is None and settings.imu_port:
        try:
            imu_read = VectorNavImu(serial_reader(settings.imu_port, settings.imu_baud)).read
        except OSError as error:  # pyserial's SerialException is one
            _shut_down(buses)
            raise HardwareUnavailable(f"hardware.imu_port: cannot open {settings.imu_port}: {error}") from error
    elif imu_read is None:
        _shut_down(buses)
        raise HardwareUnavailable("hardware.imu_port: a real robot needs an IMU; set it, or run with --emulate")

    builder = DiagramBuilder()
    supervisor = SafetySupervisor(SafetyLimits.from_model(description))
    supervisor.request_enable()
    transport = CanMotorTransport(layout, host_buses)
    hardware = builder.AddNamedSystem(
        "can_leg_hardware",
        CanLegHardware(
            transport,
            supervisor,
            period,
            settings.reply_budget,
            device_step,
            log_capacity=int(np.ceil(scenario.duration / period)) + 1000,
        ),
    )
    imu = builder.AddNamedSystem("imu", ImuInput(imu_read, period))
    estimator = builder.AddNamedSystem(
        "state_estimator", StateEstimator(description, period, scenario.controller.estimator)
    )
    operator = OperatorCommandSource(scenario.commands, scenario.command_limits, scenario.initial_body_height)
    controller = make_locomotion_controller(description, scenario.controller, operator, scenario.actuators)
    control = builder.AddNamedSystem("controller", controller.diagram)
    builder.Connect(imu.get_output_port(), estimator.GetInputPort("imu"))
    builder.Connect(imu.get_output_port(), hardware.GetInputPort("imu"))
    builder.Connect(hardware.GetOutputPort("joint_encoders"), estimator.GetInputPort("joint_encoders"))
    builder.Connect(control.GetOutputPort("leg_state"), estimator.GetInputPort("leg_state"))
    builder.Connect(estimator.get_output_port(), control.GetInputPort("robot_state"))
    builder.Connect(control.GetOutputPort("joint_torques"), hardware.GetInputPort("joint_torques"))
    builder.Connect(hardware.GetOutputPort("measured_torques"), control.GetInputPort("measured_torques"))
    loggers = {
        name: LogVectorOutput(control.GetOutputPort(name), builder, scenario.log_period) for name in LOGGED_SIGNALS
    }
    estimate_logger = LogVectorOutput(estimator.get_output_port(), builder, scenario.log_period)
    diagram = builder.Build()
    diagram.set_name("cheetah3_hardware")
    return HardwareDiagram(scenario, description, diagram, hardware, controller, loggers, estimate_logger, rig, buses)


@dataclasses.dataclass
class LoopTiming:
    """Control-loop statistics (s) of the run loop, which paces the ticks
    itself: the period between tick starts, the time in the CAN exchange,
    and how many periods exceeded 1.5 x the nominal one.

    In emulation the motors' side (the emulated boards and the plant, which
    a robot's motor controllers would run on their own) is timed inside the
    exchange: emulator_p50 is its median; host_compute_p50 / p99 are what
    the host itself spent per tick (the tick's whole step, every system of
    the controller diagram with the exchange, less the emulator's time), and
    host_period_p50 / p99 and host_missed_deadlines the periods with the
    emulator's time taken out: the loop on a robot."""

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

    def as_dict(self) -> dict:
        return dataclasses.asdict(self)


class TickLog:
    """Per tick of the run loop, in arrays allocated once: when it started
    (s), how long its step took, and the emulator's time inside it."""

    def __init__(self, capacity: int):
        # written through at once (np.full), so that memory does not grow as they fill
        self.starts = np.full(capacity, 0.0)
        self.steps = np.full(capacity, 0.0)
        self.device = np.full(capacity, 0.0)
        self.count = 0

    def record(self, start: float, step: float, device: float) -> None:
        if self.count < len(self.starts):
            self.starts[self.count], self.steps[self.count], self.device[self.count] = start, step, device
            self.count += 1

    def timing(self, exchanges: np.ndarray, nominal: float, skip: int = 2) -> LoopTiming:
        """The statistics of the ticks after the first `skip` (the start-up)."""
        starts = self.starts[skip : self.count]
        periods = np.diff(starts) if len(starts) > 1 else np.array([nominal])
        device = self.device[skip + 1 : self.count]
        host_compute = self.steps[skip : self.count] - self.device[skip : self.count]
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
        )


def loop_timing(hardware: HardwareDiagram, ticks: TickLog) -> LoopTiming:
    log = hardware.hardware.log
    count = min(log.count, log.capacity)
    period = hardware.scenario.controller.leg_control_period
    return ticks.timing(log.durations[2:count], period)


def _wait_until(deadline: float) -> None:
    """Sleeps until shortly before `deadline` (perf_counter s), then spins:
    the OS wakes a sleeper late by 50-100 us on these machines."""
    remaining = deadline - time.perf_counter()
    if remaining > 3e-4:
        time.sleep(remaining - 2e-4)
    while time.perf_counter() < deadline:
        pass


def _run_damped_stop(simulator, supervisor: SafetySupervisor, period: float) -> None:
    """Runs the loop, paced, while the supervisor damps the joints (its time,
    on its wall clock) and until it has taken the motors out of motor mode."""
    context = simulator.get_context()
    resume = time.perf_counter()
    for extra in range(1, int(np.ceil((supervisor.limits.damping_duration + 0.1) / period)) + 3):
        if supervisor.state == SupervisorState.STOPPED:
            simulator.AdvanceTo(context.get_time() + 2 * period)  # the exit-motor-mode frames go out
            return
        _wait_until(resume + (extra - 1) * period)
        simulator.AdvanceTo(context.get_time() + period)


def run_hardware(
    hardware: HardwareDiagram, progress: Callable[[float, float, LoopTiming], None] | None = None
) -> tuple[SimulationRun, LoopTiming]:
    """Runs the loop in real time for the scenario's duration, or until the
    supervisor stops the motors or the emulated robot falls: one simulator
    step per control period, started at its own deadline (a late tick starts
    at once, and the loop does not run the ticks it owes back to back), with
    the garbage collector's set-up objects frozen and nothing allocated per
    tick that grows with the run."""
    scenario = hardware.scenario
    period = scenario.controller.leg_control_period
    simulator = Simulator(hardware.diagram)
    context = simulator.get_mutable_context()
    rig = hardware.rig
    total_ticks = int(np.ceil(scenario.duration / period - 1e-9))
    ticks = TickLog(total_ticks + 1)
    every = max(1, int(round(scenario.log_period / period)))
    truth_times = np.full(total_ticks // every + 2, 0.0)
    truth_states = np.full((len(truth_times), ROBOT_STATE_SIZE), 0.0)
    truth_count = 0
    simulator.Initialize()
    gc.collect()
    gc.freeze()  # set-up objects out of the collector's reach: no pauses to scan them
    fell_at = None
    interrupted = False
    supervisor = hardware.hardware.supervisor
    start = time.perf_counter()
    tick = 0
    try:
        while tick < total_ticks:
            tick += 1
            _wait_until(start + (tick - 1) * period)
            tick_start = time.perf_counter()
            simulator.AdvanceTo(min(tick * period, scenario.duration))
            ticks.record(tick_start, time.perf_counter() - tick_start, hardware.hardware.log.last_device_time())
            if rig is not None and tick % every == 0:
                truth_times[truth_count] = rig.time
                truth_states[truth_count] = rig.robot_state()
                truth_count += 1
            if tick % max(1, int(round(0.25 / period))) == 0:
                if progress is not None:
                    progress(context.get_time(), scenario.duration, loop_timing(hardware, ticks))
                if rig is not None and has_fallen(rig.robot_state()):
                    fell_at = context.get_time()
                    break
                if supervisor.state == SupervisorState.STOPPED:
                    break
        duration, wall_time = float(context.get_time()), time.perf_counter() - start
        if supervisor.state not in (SupervisorState.DAMPING, SupervisorState.STOPPED):
            supervisor.stop("end of the scenario", hardware.hardware.transport.clock())
        _run_damped_stop(simulator, supervisor, period)
    except KeyboardInterrupt:
        # Ctrl-C: damp the joints and leave motor mode before returning.
        interrupted = True
        duration, wall_time = float(context.get_time()), time.perf_counter() - start
        supervisor.trip("operator interrupt (Ctrl-C)", hardware.hardware.transport.clock())
        _run_damped_stop(simulator, supervisor, period)
    finally:
        gc.unfreeze()
        for bus in hardware.buses:
            bus.shutdown()
    signals = {name: logger.FindLog(context).data().T for name, logger in hardware.signal_loggers.items()}
    estimate = hardware.estimate_logger.FindLog(context)
    signals["estimated_state"] = estimate.data().T
    if rig is not None:
        times, states = truth_times[:truth_count].copy(), truth_states[:truth_count].copy()
    else:
        times, states = estimate.sample_times(), estimate.data().T
    empty = np.zeros((0, 4, 3))
    run = SimulationRun(
        times=times,
        robot_states=states,
        signals=signals,
        contact_times=np.zeros(0),
        contact_forces=empty,
        contact_points=empty,
        mpc_records=list(hardware.controller.mpc.records),
        fell=fell_at is not None,
        time_of_fall=fell_at,
        duration=duration,
        wall_time=wall_time,
        interrupted=interrupted,
    )
    return run, loop_timing(hardware, ticks)


__all__ = [
    "build_hardware",
    "run_hardware",
    "loop_timing",
    "open_buses",
    "motor_layout",
    "LoopTiming",
    "HardwareDiagram",
    "HardwareUnavailable",
]
