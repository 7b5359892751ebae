"""Bringing up a robot: `cheetah3 hardware SCENARIO --check`, the wiring
check before a first power-up, and `--zero`, the motors' zero set in the
calibration posture (zero_motors). Neither enables a motor.

The check reads every motor and the IMU.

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

from cheetah3.diagrams.hardware_buses import motor_layout
from cheetah3.diagrams.hardware_station import connect_robot
from cheetah3.diagrams.scenario import Scenario
from cheetah3.hardware.can_transport import CanMotorTransport, MotorBusState
from cheetah3.hardware.motor_protocol import ZERO_POSITION
from cheetah3.hardware.safety_supervisor import JointCommands
from cheetah3.robot.robot_description import JOINT_NAMES, NUM_JOINTS
from cheetah3.robot.robot_state import roll_pitch_yaw, rotation_from_quaternion

EXCHANGES = 20  # rounds of frames to every motor
IMU_READ_TIME = 0.5  # s
ZERO_TOLERANCE = 0.01  # rad: a zeroed motor reads its calibration angle within this


class _MotorBench:
    """The motors and the IMU of a scenario's hardware section, opened for
    reading (or, emulate=True, the emulated robot's in this process), and
    one round of frames at a time; nothing enables the motors. The bench
    keeps the measurements and counters between rounds (`bus_state`; no Drake
    context here: a script of rounds, not a run)."""

    def __init__(self, scenario: Scenario, emulate: bool):
        self.description = scenario.robot_description()
        self.settings = scenario.hardware
        self.layout = motor_layout(scenario)
        self._connection = connect_robot(scenario, self.description, emulate, imu_stale_after=0.1)
        rig = self._connection.rig
        self._device_step = None if rig is None else rig.answer_frames
        self.read_imu = self._connection.read_imu
        self.transport = CanMotorTransport(self.layout, self._connection.host_buses)
        self.bus_state = MotorBusState.unknown()

    def exchange(self, special: bytes | None = None) -> np.ndarray:
        """One round: `special` to every motor, else a zero-gain frame (kp =
        kd = 0, no torque) at the last position read; whether each motor
        answered (12 bools)."""
        zeros = np.zeros(NUM_JOINTS)
        position = self.bus_state.measured.known_positions()
        self.transport.send(self.bus_state, JointCommands(position, zeros, zeros, zeros, zeros), special)
        if self._device_step is not None:
            self._device_step()
        measured = self.transport.collect(self.bus_state, self.transport.clock() + self.settings.reply_budget + 0.002)
        return measured.missed == 0

    def close(self) -> None:
        self._connection.close()


def check_wiring(scenario: Scenario, emulate: bool = False, report: Callable[[str], None] = print) -> bool:
    """Runs the check (see the module docstring); True if all is well.
    HardwareUnavailable for a bus or IMU port that cannot be opened."""
    bench = _MotorBench(scenario, emulate)
    try:
        answered = np.zeros(NUM_JOINTS, dtype=int)
        for _ in range(EXCHANGES):
            answered += bench.exchange()
        imu_samples, imu_errors, sample = 0, "", None
        stop = time.monotonic() + IMU_READ_TIME
        while time.monotonic() < stop:
            try:
                sample = np.asarray(bench.read_imu(), dtype=float)
                imu_samples += 1
            except (TimeoutError, ValueError) as error:
                imu_errors = str(error)
            time.sleep(0.005)
    finally:
        bench.close()
    positions = bench.bus_state.measured.position
    return _report(bench.layout, bench.description, positions, answered, sample, imu_samples, imu_errors, report)


def zero_motors(scenario: Scenario, emulate: bool = False, report: Callable[[str], None] = print) -> bool:
    """`cheetah3 hardware SCENARIO --zero`: sets every motor's zero where it
    stands, with the legs held in the calibration posture (each joint at
    the joint angle of motor angle 0 in the motor layout: all joints at
    0 rad with the default layout). The zero-position frame acts in the firmware's menu
    mode only, and nothing here enters motor mode. Reads every motor back
    and checks it reads the calibration posture; True if all did."""
    bench = _MotorBench(scenario, emulate)
    try:
        before = bench.exchange()
        positions_before = bench.bus_state.measured.position.copy()
        bench.exchange(ZERO_POSITION)
        answered = np.zeros(NUM_JOINTS, dtype=int)
        for _ in range(EXCHANGES):
            answered += bench.exchange()
    finally:
        bench.close()
    motors = sorted(bench.layout.motors, key=lambda motor: motor.joint)
    zeros = np.zeros(NUM_JOINTS)
    expected = bench.layout.to_joint(zeros, zeros, zeros)[0]
    after = bench.bus_state.measured.position
    problems = []
    for motor in motors:
        j = motor.joint
        where = f"{JOINT_NAMES[j]:>9} on {motor.channel} id {motor.can_id}"
        if not before[j] or answered[j] == 0:
            report(f"  {where}: no reply")
            problems.append(f"no reply from {JOINT_NAMES[j]}")
            continue
        report(f"  {where}: {positions_before[j]:+.3f} -> {after[j]:+.3f} rad (calibration posture {expected[j]:+.3f})")
        if abs(after[j] - expected[j]) > ZERO_TOLERANCE:
            problems.append(f"{JOINT_NAMES[j]} reads {after[j]:+.3f} rad after zeroing (in motor mode? not powered?)")
    if problems:
        report(f"zeroing FAILED: {'; '.join(problems[:4])}" + (" ..." if len(problems) > 4 else ""))
        return False
    report(f"zeroing done: {NUM_JOINTS} motors read the calibration posture; nothing was enabled")
    return True


def _report(layout, description, positions, answered, sample, imu_samples, imu_error, report) -> bool:
    problems = []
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


__all__ = ["check_wiring", "zero_motors"]
