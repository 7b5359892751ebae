"""The hardware diagram: the same controller sub-diagram as in simulation,
fed by the state estimator on the IMU and the joint encoders, driving the
leg motors over CAN through the safety supervisor, paced in real time.

With `emulate=True` the buses are python-can virtual buses and the motors
are the emulated controllers of diagrams.emulated_robot, backed by a
MultibodyPlant (hardware-in-the-loop); otherwise the buses are opened with
the scenario's `hardware.interface` and an IMU driver must be supplied.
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


def build_hardware(scenario: Scenario, emulate: bool, imu_read: Callable | None = None) -> HardwareDiagram:
    """Assembles the hardware diagram (see the module docstring)."""
    description = RobotDescription.from_urdf(scenario.robot_model_path)
    settings = scenario.hardware
    period = scenario.controller.leg_control_period
    layout = motor_layout(scenario)
    interface = "virtual" if emulate else settings.interface
    host_buses = {channel: can.Bus(interface=interface, channel=channel) for channel in layout.channels}
    buses = list(host_buses.values())
    rig = None
    device_step = None
    if emulate:
        device_buses = {channel: can.Bus(interface="virtual", channel=channel) for channel in layout.channels}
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
        imu_read = VectorNavImu(serial_reader(settings.imu_port, settings.imu_baud)).read
    elif imu_read is None:
        raise ValueError("hardware: a real robot needs an IMU: set hardware.imu_port, or run with --emulate")

    builder = DiagramBuilder()
    supervisor = SafetySupervisor(SafetyLimits.from_model(description))
    supervisor.request_enable()
    transport = CanMotorTransport(layout, host_buses)
    hardware = builder.AddNamedSystem(
        "can_leg_hardware", CanLegHardware(transport, supervisor, period, settings.reply_budget, device_step)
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
    """Control-loop statistics (s): period between ticks, time in the CAN
    exchange, and how many periods exceeded 1.5 x the nominal one.

    In emulation the motors' side (the emulated boards and the plant, which
    a robot's motor controllers would run on their own) is timed inside the
    exchange: emulator_p50 is its median, and host_period_p50 / p99 and
    host_missed_deadlines are the periods with it taken out, an estimate of
    the loop on a robot when the host runs behind (no pacing sleep then)."""

    period_p50: float
    period_p99: float
    period_max: float
    exchange_p50: float
    exchange_p99: float
    missed_deadlines: int
    ticks: int
    emulator_p50: float = 0.0
    host_period_p50: float = 0.0
    host_period_p99: float = 0.0
    host_missed_deadlines: int = 0

    def as_dict(self) -> dict:
        return dataclasses.asdict(self)


def loop_timing(hardware: CanLegHardware, nominal: float) -> LoopTiming:
    starts = np.array(hardware.tick_starts[2:])
    periods = np.diff(starts) if len(starts) > 1 else np.array([nominal])
    durations = np.array(hardware.tick_durations[2:] or [0.0])
    # the emulator's time inside each period (in the exchange that began it)
    device = np.zeros(len(periods))
    measured = hardware.device_durations[2 : 2 + len(periods)]
    device[: len(measured)] = measured
    host_periods = periods - device
    return LoopTiming(
        float(np.median(periods)),
        float(np.percentile(periods, 99)),
        float(np.max(periods)),
        float(np.median(durations)),
        float(np.percentile(durations, 99)),
        int(np.sum(periods > 1.5 * nominal)),
        len(starts),
        float(np.median(device)),
        float(np.median(host_periods)),
        float(np.percentile(host_periods, 99)),
        int(np.sum(host_periods > 1.5 * nominal)),
    )


def run_hardware(
    hardware: HardwareDiagram, progress: Callable[[float, float, LoopTiming], None] | None = None
) -> tuple[SimulationRun, LoopTiming]:
    """Runs the loop in real time for the scenario's duration, or until the
    supervisor stops the motors or the emulated robot falls."""
    scenario = hardware.scenario
    period = scenario.controller.leg_control_period
    simulator = Simulator(hardware.diagram)
    simulator.set_target_realtime_rate(1.0)
    context = simulator.get_mutable_context()
    truth_times, truth_states = [], []
    rig = hardware.rig
    if rig is not None:
        step = rig.step

        def recording_step(now):
            step(now)
            if not truth_times or rig.time - truth_times[-1] >= scenario.log_period - 1e-9:
                truth_times.append(rig.time)
                truth_states.append(rig.robot_state().copy())

        hardware.hardware._device_step = recording_step
    simulator.Initialize()
    simulator.ResetStatistics()
    start = time.perf_counter()
    fell_at = None
    interrupted = False
    gc.disable()  # no collector pauses inside the 1 kHz loop (see the real-time notes)
    try:
        t = 0.0
        while t < scenario.duration - 1e-9:
            t = min(t + 0.25, scenario.duration)
            simulator.AdvanceTo(t)
            gc.collect(0)
            if progress is not None:
                progress(t, scenario.duration, loop_timing(hardware.hardware, period))
            if rig is not None and has_fallen(rig.robot_state()):
                fell_at = t
                break
            if hardware.hardware.supervisor.state == SupervisorState.STOPPED:
                break
    except KeyboardInterrupt:
        # Ctrl-C: damp the joints and leave motor mode before returning.
        interrupted = True
        supervisor = hardware.hardware.supervisor
        supervisor.trip("operator interrupt (Ctrl-C)", hardware.hardware.transport.clock())
        limit = context.get_time() + supervisor.limits.damping_duration + 10 * period
        while supervisor.state != SupervisorState.STOPPED and context.get_time() < limit:
            simulator.AdvanceTo(context.get_time() + period)
        simulator.AdvanceTo(context.get_time() + 2 * period)  # the exit-motor-mode frames go out
    finally:
        gc.enable()
        for bus in hardware.buses:
            bus.shutdown()
    wall_time = time.perf_counter() - start
    signals = {name: logger.FindLog(context).data().T for name, logger in hardware.signal_loggers.items()}
    estimate = hardware.estimate_logger.FindLog(context)
    signals["estimated_state"] = estimate.data().T
    if rig is not None:
        times, states = np.array(truth_times), np.array(truth_states)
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
        duration=float(context.get_time()),
        wall_time=wall_time,
        interrupted=interrupted,
    )
    return run, loop_timing(hardware.hardware, period)


__all__ = ["build_hardware", "run_hardware", "loop_timing", "LoopTiming", "HardwareDiagram"]
