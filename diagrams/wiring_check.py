"""`cheetah3 hardware SCENARIO --check`: the wiring check before a robot's
first power-up. It reads every motor and the IMU and enables nothing.

Each motor gets a few zero-gain command frames (kp = kd = 0, no torque) and
never the enter-motor-mode frame: the firmware answers every frame with its
state and applies nothing outside motor mode, and the stale command it keeps
is harmless. The IMU is read for half a second. One line per motor (joint,
bus, CAN id, position against its limits) and one for the IMU (packets,
roll and pitch), then a verdict: exit 0 when every motor answered within
its limits and the IMU streamed, else 1, the verdict line naming what is
wrong.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable

import numpy as np

from cheetah3.hardware.can_transport import CanMotorTransport
from cheetah3.hardware.safety_supervisor import JointCommands
from cheetah3.hardware.vectornav import VectorNavImu, serial_reader
from cheetah3.robot.robot_description import JOINT_NAMES, NUM_JOINTS, RobotDescription
from cheetah3.robot.robot_state import roll_pitch_yaw, rotation_from_quaternion
from cheetah3.systems.operator_command import scheduled_modes
from diagrams.hardware import HardwareUnavailable, motor_layout, open_buses
from diagrams.scenario import Scenario
from diagrams.station import make_emulated_robot

EXCHANGES = 20  # rounds of frames to every motor
IMU_READ_TIME = 0.5  # s


def check_wiring(scenario: Scenario, emulate: bool = False, report: Callable[[str], None] = print) -> bool:
    """Runs the check (see the module docstring); True if all is well.
    HardwareUnavailable for a bus or IMU port that cannot be opened."""
    description = RobotDescription.from_urdf(scenario.robot_model_path)
    settings = scenario.hardware
    layout = motor_layout(scenario)
    buses = open_buses("virtual" if emulate else settings.interface, layout.channels)
    opened = list(buses.values())
    try:
        device_step = None
        if emulate:
            device_buses = open_buses("virtual", layout.channels)
            opened += list(device_buses.values())
            initial_mode = scheduled_modes(scenario.commands)[0]
            rig = make_emulated_robot(scenario, description, layout, device_buses, initial_mode)
            device_step, read_imu = rig.answer_frames, rig.imu_sample
        elif settings.imu_port:
            try:
                read_imu = VectorNavImu(serial_reader(settings.imu_port, settings.imu_baud), stale_after=0.1).read
            except OSError as error:
                raise HardwareUnavailable(f"hardware.imu_port: cannot open {settings.imu_port}: {error}") from error
        else:
            raise HardwareUnavailable("hardware.imu_port: the check reads the IMU; set it, or run with --emulate")
        transport = CanMotorTransport(layout, buses)
        answered = np.zeros(NUM_JOINTS, dtype=int)
        zeros = np.zeros(NUM_JOINTS)
        for _ in range(EXCHANGES):
            measured = transport.measurements
            transport.send(JointCommands(np.nan_to_num(measured.position), zeros, zeros, zeros, zeros))
            if device_step is not None:
                device_step()
            measured = transport.collect(transport.clock() + settings.reply_budget + 0.002)
            answered += measured.missed == 0
        imu_samples, imu_errors, sample = 0, "", None
        stop = time.monotonic() + IMU_READ_TIME
        while time.monotonic() < stop:
            try:
                sample = np.asarray(read_imu(), dtype=float)
                imu_samples += 1
            except (TimeoutError, ValueError) as error:
                imu_errors = str(error)
            time.sleep(0.005)
    finally:
        for bus in opened:
            bus.shutdown()
    return _report(layout, description, transport, answered, sample, imu_samples, imu_errors, report)


def _report(layout, description, transport, answered, sample, imu_samples, imu_error, report) -> bool:
    problems = []
    positions = transport.measurements.position
    lower, upper = description.joint_lower_limits, description.joint_upper_limits
    by_joint = {motor.joint: motor for motor in layout.motors}
    for joint in range(NUM_JOINTS):
        motor = by_joint[joint]
        where = f"{JOINT_NAMES[joint]:>9} on {motor.channel} id {motor.can_id}"
        if answered[joint] == 0:
            report(f"  {where}: no reply")
            problems.append(f"no reply from {JOINT_NAMES[joint]} ({motor.channel} id {motor.can_id})")
            continue
        q = positions[joint]
        inside = lower[joint] <= q <= upper[joint]
        report(
            f"  {where}: {answered[joint]}/{EXCHANGES} replies, position {q:+.3f} rad "
            f"(limits {lower[joint]:+.2f} .. {upper[joint]:+.2f}){'' if inside else ' OUTSIDE ITS LIMITS'}"
        )
        if not inside:
            problems.append(f"{JOINT_NAMES[joint]} reads {q:+.3f} rad, outside its limits (zeroed? wired to another?)")
    if sample is None:
        report(f"  IMU: no sample ({imu_error or 'nothing read'})")
        problems.append("no IMU samples")
    else:
        roll, pitch, _ = roll_pitch_yaw(rotation_from_quaternion(sample[:4]))
        gravity = float(np.linalg.norm(sample[7:10]))
        report(
            f"  IMU: {imu_samples} reads in {IMU_READ_TIME:g} s, roll {math.degrees(roll):+.1f} deg, "
            f"pitch {math.degrees(pitch):+.1f} deg, specific force {gravity:.2f} m/s^2"
        )
    count = int(np.sum(answered > 0))
    if problems:
        report(f"wiring check FAILED: {'; '.join(problems[:4])}" + (" ..." if len(problems) > 4 else ""))
        return False
    report(f"wiring check passed: {count} of {NUM_JOINTS} motors answered, the IMU streams; nothing was enabled")
    return True


__all__ = ["check_wiring"]
