"""The hardware path against emulated motor controllers, on python-can's
virtual bus (python-can Messages) and on Unix-datagram buses (the
transport's fast path of raw SocketCAN frames): the enable sequence, limits,
and fault injection (each fault ends in the safe state with one clear log
line and no exception)."""

import dataclasses
import logging
import socket
import tempfile
import threading
from pathlib import Path

import can
import numpy as np
import pytest
from pydrake.math import RollPitchYaw

from cheetah3 import _core
from cheetah3.hardware.can_transport import CanMotorTransport, MotorBusState, can_counters
from cheetah3.hardware.motor_emulator import EmulatedMotor, MotorBoardEmulator
from cheetah3.hardware.motor_layout import HOST_ID, default_layout
from cheetah3.hardware.motor_protocol import ENTER_MOTOR_MODE, MINI_CHEETAH_RANGES, MotorCommand, pack_command
from cheetah3.hardware.safety_supervisor import (
    JointCommands,
    JointMeasurements,
    SafetyLimits,
    SafetySupervisor,
    SupervisorState,
    SupervisorStatus,
)
from cheetah3.hardware.unix_datagram_bus import UnixDatagramBus
from cheetah3.robot.robot_description import JOINT_NAMES

TICK = 0.001


class FakeClock:
    """Time that moves 50 us per reading, so deadlines always pass."""

    def __init__(self):
        self.t = 0.0

    def __call__(self):
        self.t += 50e-6
        return self.t


class Rig:
    """Host transport + supervisor + one emulated board per bus, run in
    lock step: send, let the motors answer, collect."""

    def __init__(self, description, channel_prefix, interface="virtual", folder=None, layout=None, motor_layout=None):
        """`layout`: the host's motor layout (default: every motor +1, no
        offset); `motor_layout`: how the motors are really mounted (default:
        as the host believes). The rig's joints are `joint_positions` and
        `joint_velocities`; each tick sets its motors' shafts from them."""
        self.clock = FakeClock()
        self.layout = default_layout(channel_prefix=channel_prefix) if layout is None else layout
        self.mounted = self.layout if motor_layout is None else motor_layout

        def bus(channel):
            path = channel if folder is None else str(folder / channel)
            return can.Bus(interface=interface, channel=path)

        self.host_buses = {c: bus(c) for c in self.layout.channels}
        self.boards, self.motors = {}, {}
        height = 0.45 if description.name == "cheetah3" else description.nominal_body_height
        self.start_positions = description.standing_joint_positions(height) + 0.01 * np.arange(12)
        for channel in self.layout.channels:
            motors = [EmulatedMotor(m.can_id, m.ranges) for m in self.mounted.on_channel(channel)]
            for assignment, motor in zip(self.mounted.on_channel(channel), motors):
                self.motors[assignment.joint] = motor
            self.boards[channel] = MotorBoardEmulator(bus(channel), motors)
        self.joint_positions = self.start_positions.copy()
        self.joint_velocities = np.zeros(12)
        self._move_motors()
        self.transport = CanMotorTransport(self.layout, self.host_buses, clock=self.clock)
        self.joint_of = {(m.channel, m.can_id): m.joint for m in self.layout.motors}
        self.supervisor = SafetySupervisor(SafetyLimits.from_model(description))
        # the supervisor's state, the measurements and the frame counters, which the rig keeps between ticks
        # (as CanLegHardware's context does)
        self.status = SupervisorStatus()
        self.bus_state = MotorBusState.unknown()
        self.silent: set[int] = set()
        self.delayed: set[int] = set()  # their replies reach the bus after the deadline

    @property
    def measured(self):
        return self.bus_state.measured

    @property
    def counters(self) -> dict[str, int]:
        return can_counters(self.bus_state.counters)

    def tick(self, desired=None, roll_pitch=(0.0, 0.0), estop=False, reply_window=0.0008, pipelined=False):
        """One exchange in lock step, or pipelined: the last round's replies
        taken first, this round's left on the buses for the next tick."""
        now = self.clock()
        if pipelined:
            self.transport.take_last_round(self.bus_state)
        measured = self.bus_state.measured
        if desired is None:
            desired = JointCommands.torque_only(np.zeros(12), np.nan_to_num(measured.position))
        output = self.supervisor.step(self.status, now, desired, measured, roll_pitch, estop)
        self.status = output.status
        self.transport.send(self.bus_state, output.commands, output.special)
        late = []
        for channel, board in self.boards.items():
            late.extend(self._service(board, channel, now))
        if pipelined:
            self.transport.hand_over_round(self.bus_state, self.clock() + reply_window)
        else:
            self.transport.collect(self.bus_state, self.clock() + reply_window)
        for board, reply in late:
            board.bus.send(reply)
        self.clock.t += TICK
        return output

    def _move_motors(self):
        positions, velocities, _ = self.mounted.to_motor(self.joint_positions, self.joint_velocities, np.zeros(12))
        for joint, motor in self.motors.items():
            motor.position, motor.velocity = positions[joint], velocities[joint]

    def move(self, joint_positions, joint_velocities=None):
        """The joints' new state (the motors' shafts follow)."""
        self.joint_positions = np.asarray(joint_positions, dtype=float).copy()
        self.joint_velocities = np.zeros(12) if joint_velocities is None else np.asarray(joint_velocities, float)
        self._move_motors()

    def applied_joint_torques(self, now):
        """The torques the motors apply now, at the joints."""
        motor_torques = np.array([self.motors[j].torque(now) for j in range(12)])
        return self.mounted.to_joint(np.zeros(12), np.zeros(12), motor_torques)[2]

    def _service(self, board, channel, now):
        """Answers the board's frames; returns the replies held back for later."""
        held_back = []
        while (message := board.bus.recv(0.0)) is not None:
            joint = self.joint_of[(channel, message.arbitration_id)]
            reply = board.motors[message.arbitration_id].receive(message.data, now)
            if joint in self.silent:
                continue  # the frame was acted on, its reply is lost
            frame = can.Message(arbitration_id=HOST_ID, data=reply, is_extended_id=False)
            if joint in self.delayed:
                held_back.append((board, frame))
            else:
                board.bus.send(frame)
        return held_back

    def close(self):
        for bus in self.host_buses.values():
            bus.shutdown()
        for board in self.boards.values():
            board.bus.shutdown()


@pytest.fixture(params=["virtual", "unix_datagram"])
def rig(description, request):
    if request.param == "virtual":
        rig = Rig(description, request.node.name)
        yield rig
        rig.close()
        return
    # a socket's path has at most 107 bytes: a short folder of its own
    with tempfile.TemporaryDirectory(prefix="c3-") as folder:
        rig = Rig(description, "leg", "unix_datagram", Path(folder))
        yield rig
        rig.close()


@pytest.fixture
def virtual_rig(description, request):
    """On python-can's virtual bus, whose queues hold any number of frames
    (a Unix datagram socket's holds 10)."""
    rig = Rig(description, request.node.name)
    yield rig
    rig.close()


def run_until_running(rig):
    rig.tick()  # zero-gain frames: the motors answer with their positions
    rig.status = rig.supervisor.request_enable(rig.status)
    for _ in range(3):
        rig.tick()
    assert rig.status.state == SupervisorState.RUNNING


def test_the_transport_sends_raw_frames_where_the_bus_takes_them(rig):
    # a Unix-datagram bus takes SocketCAN frames as they are: no python-can
    # Message is built on the host's side
    built = []
    original = can.Message.__init__

    def counting(self, *args, **kwargs):
        built.append(1)
        original(self, *args, **kwargs)

    can.Message.__init__ = counting
    try:
        rig.transport.send(rig.bus_state, JointCommands.torque_only(np.zeros(12), np.zeros(12)))
        for board in rig.boards.values():
            board.service(0.0)
        built.clear()
        rig.transport.collect(rig.bus_state, rig.clock() + 0.0008)
        replies_built = len(built)
        rig.transport.send(rig.bus_state, JointCommands.torque_only(np.zeros(12), np.zeros(12)))
    finally:
        can.Message.__init__ = original
    assert rig.counters["received"] == 12
    if isinstance(rig.transport.buses[rig.layout.channels[0]], UnixDatagramBus):
        assert replies_built == 0 and len(built) == 0
    else:  # python-can's API: a Message per frame sent
        assert len(built) >= 12


def test_the_first_round_finds_nothing_amiss(rig, caplog):
    # the late replies are read before the first frames go out: on frame
    # sockets the core must already hold every bus's socket then
    with caplog.at_level(logging.WARNING):
        rig.tick()
    assert [record.getMessage() for record in caplog.records] == []
    assert rig.counters["received"] == 12


def test_the_supervisor_decides_on_the_measurements_in_the_context(description):
    """CanLegHardware on the rig's buses: two contexts of one system, on one
    transport, that differ only in one motor's count of missed replies
    decide differently at their next tick; the transport keeps nothing
    between exchanges that the context does not."""
    from pydrake.systems.analysis import InitializeParams, Simulator

    from cheetah3.hardware.can_leg_hardware import CanLegHardware
    from cheetah3.signals import MotorReplyVector

    rig = Rig(description, "context")

    def motors_answer(now):
        for channel, board in rig.boards.items():
            rig._service(board, channel, now)

    try:
        legs = CanLegHardware(rig.transport, rig.supervisor, TICK, device_step=motors_answer)
        context = legs.CreateDefaultContext()
        legs.GetInputPort("joint_torques").FixValue(context, np.zeros(12))
        legs.GetInputPort("imu").FixValue(context, np.array([1.0, 0, 0, 0, 0, 0, 0, 0, 0, 9.81]))
        simulator = Simulator(legs, context)
        simulator.AdvanceTo(3 * TICK)
        assert legs.supervisor_status(context).state == SupervisorState.RUNNING
        assert legs.can_counters(context)["received"] == 12 * 4 and np.all(legs.measurements(context).missed == 0)
        stale = context.Clone()
        # the MotorReplyVector group (the only one of its size)
        replies = next(
            stale.get_mutable_discrete_state(group)
            for group in range(stale.num_discrete_state_groups())
            if stale.get_discrete_state(group).size() == MotorReplyVector.size()
        )
        missed = replies.get_mutable_value()[MotorReplyVector.slice("missed")]
        missed[4] = rig.supervisor.limits.max_missed_replies
        simulator.AdvanceTo(4 * TICK)  # the tick at 3 TICK
        twin = Simulator(legs, stale)
        twin.Initialize(InitializeParams(suppress_initialization_events=True))
        twin.AdvanceTo(4 * TICK)
        assert legs.supervisor_status(context).state == SupervisorState.RUNNING
        status = legs.supervisor_status(stale)
        assert status.state == SupervisorState.DAMPING
        assert status.fault == "no reply from 1 motor(s): FL_hip (10 missed)"
        # both exchanges took every reply: the stale count is cleared by FL_hip's
        assert np.all(legs.measurements(stale).missed == 0)
        assert legs.can_counters(stale)["received"] == legs.can_counters(context)["received"] == 12 * 5
    finally:
        rig.close()


def test_replies_give_joint_measurements(rig):
    rig.tick()
    np.testing.assert_allclose(rig.measured.position, rig.start_positions, atol=4e-4)
    assert rig.counters["received"] == 12 and rig.counters["missed_replies"] == 0


def test_enable_sequence_sends_zero_gains_before_motor_mode(rig):
    rig.tick()
    assert all(not m.motor_mode for m in rig.motors.values())
    run_until_running(rig)
    for motor in rig.motors.values():
        assert motor.motor_mode
        # the stored command when motor mode began held the position with no gain: no kick
        assert motor.command.kp == 0.0 and abs(motor.torque(motor.last_command_time)) < 0.1


def test_running_limits_torque_including_the_motor_pd(rig, description):
    run_until_running(rig)
    q = rig.measured.position.copy()
    desired = JointCommands(q + 1.0, np.full(12, 100.0), np.full(12, 500.0), np.full(12, 5.0), np.full(12, 1000.0))
    commands = rig.tick(desired).commands
    pd = commands.kp * (commands.position - q) + commands.kd * (commands.velocity - 0.0)
    assert np.all(np.abs(commands.torque + pd) <= description.effort_limits + 1e-6)
    assert np.all(np.abs(commands.velocity) <= description.velocity_limits)


def test_soft_stop_pushes_back_inside_the_limits(rig, description):
    # the FR knee past its limit from the start (moved there, not a jump
    # between two replies, which the host would reject as implausible)
    rig.motors[2].position = description.joint_upper_limits[2] + 0.1
    run_until_running(rig)
    rig.tick()
    output = rig.tick(JointCommands.torque_only(np.full(12, 50.0), rig.measured.position))
    commands = output.commands
    assert commands.kp[2] == 0.0 and commands.velocity[2] == 0.0 and commands.torque[2] < 0.0  # the FR knee
    assert commands.torque[5] == pytest.approx(50.0)  # others untouched
    # a command that pushes the knee back inside harder than the soft stop stands
    inward = JointCommands.torque_only(np.full(12, -40.0), rig.measured.position)
    commands = rig.tick(inward).commands
    assert commands.torque[2] == pytest.approx(-40.0)


SAFETY_FIXTURES = Path(__file__).parent / "data" / "safety_fixtures.npz"


def test_the_core_limits_every_recorded_command_as_the_numpy_limiter_did(description):
    # 400 seeded cases of 12 joints across and past every limit, their inputs
    # recorded with the numpy limiter before the port (analysis/record_safety_fixtures.py)
    data = np.load(SAFETY_FIXTURES)
    supervisor = SafetySupervisor(SafetyLimits.from_model(description))
    fields = ("position", "velocity", "kp", "kd", "torque")
    for case in range(len(data["measured/position"])):
        desired = JointCommands(*(data[f"desired/{f}"][case] for f in fields))
        q, qd = data["measured/position"][case], data["measured/velocity"][case]
        measured = JointMeasurements(q, qd, np.zeros(12), np.zeros(12))
        limited = supervisor._limit(desired, measured)
        # a running tick's (its checks and the limit in one call of the core)
        stepped = supervisor.step(SupervisorStatus(SupervisorState.RUNNING), 0.0, desired, measured)
        assert stepped.state == SupervisorState.RUNNING and stepped.special is None
        for f in fields:
            np.testing.assert_allclose(getattr(limited, f), data[f"limited/{f}"][case], rtol=0, atol=1e-12)
            np.testing.assert_array_equal(getattr(stepped.commands, f), getattr(limited, f))


def test_the_running_frames_are_the_running_steps_commands_packed(description):
    """The running tick in one call of the core (running_frames: the
    checks, the limit and the packing) sends the bytes that step's command
    packs to, on the 400 recorded cases at several tilts, and none where
    step trips (a tilt beyond the limit, a stale or implausible motor, a
    non-finite command)."""
    data = np.load(SAFETY_FIXTURES)
    limits = SafetyLimits.from_model(description)
    supervisor = SafetySupervisor(limits)
    rig = Rig(description, "running_frames")
    packer = rig.transport.packer
    rig.close()
    fields = ("position", "velocity", "kp", "kd", "torque")
    running = SupervisorStatus(SupervisorState.RUNNING)
    tilts = [(0.0, 0.0), (0.3, -0.2), (0.0, limits.max_tilt + 0.05)]
    for case in range(len(data["measured/position"])):
        desired = JointCommands(*(data[f"desired/{f}"][case] for f in fields))
        if case % 50 == 7:
            desired.torque = desired.torque.copy()
            desired.torque[case % 12] = np.nan
        q, qd = data["measured/position"][case], data["measured/velocity"][case]
        missed = np.zeros(12, dtype=np.int64)
        implausible = np.zeros(12, dtype=np.int64)
        if case % 40 == 3:
            missed[case % 12] = limits.max_missed_replies
        if case % 40 == 5:
            implausible[case % 12] = 1
        measured = JointMeasurements(q, qd, np.zeros(12), np.zeros(12), missed, implausible)
        roll, pitch = tilts[case % len(tilts)]
        # the body's orientation of that roll and pitch, as the IMU gives it (w, x, y, z), not normalised
        quaternion = 1.7 * RollPitchYaw(roll, pitch, 0.3).ToQuaternion().wxyz()
        np.testing.assert_allclose(_core.imu_roll_pitch(quaternion), (roll, pitch), rtol=0, atol=1e-12)
        frames = supervisor.running_frames(running, desired, measured, quaternion, packer)
        stepped = supervisor.step(running, 0.0, desired, measured, _core.imu_roll_pitch(quaternion))
        if stepped.state != SupervisorState.RUNNING:
            assert frames is None, case
            continue
        c = stepped.commands
        assert frames == packer.pack(c.position, c.velocity, c.kp, c.kd, c.torque), case
    assert _core.imu_roll_pitch(np.array([0.1, 0.0, 0.0, 0.0])) == (0.0, 0.0)  # no rotation yet
    assert _core.imu_roll_pitch(np.array([np.nan, 0.0, 0.0, 1.0])) == (0.0, 0.0)


def test_the_safety_fixture_is_what_its_recorder_computes_and_a_move_is_named(capsys):
    """`make fixtures` re-records the limited commands on the recorded
    inputs: today nothing moves; a changed command is named with its change."""
    from analysis import record_safety_fixtures
    from analysis.record_core_fixtures import changes

    assert record_safety_fixtures.main(["--check"]) == 0
    assert capsys.readouterr().out.strip() == "nothing moved: the fixture is what the current code computes"
    fixture = dict(np.load(SAFETY_FIXTURES))
    outputs = record_safety_fixtures.limited_commands(fixture)
    outputs["limited/torque"][7, 3] += 0.5
    assert changes(fixture, outputs) == ["limited/torque: moved by up to 0.5 (0.0% of its entries, 0.2% of its rows)"]


def test_a_joint_at_its_soft_stop_leaves_the_others_commands_alone(description):
    # the FR knee past its soft stop is pushed back; the FL hip's
    # feed-forward beyond its torque limit, which its own PD brings back
    # inside, is not clipped for it
    limits = SafetyLimits.from_model(description)
    supervisor = SafetySupervisor(limits)
    q = description.standing_joint_positions(0.45)
    q[2] = limits.position_upper[2] + 0.1
    desired = JointCommands(q.copy(), np.zeros(12), np.full(12, 100.0), np.zeros(12), np.zeros(12))
    desired.position[4] = q[4] + 1.0  # PD: +100 N m
    desired.torque[4] = -(limits.torque[4] + 50.0)
    limited = supervisor._limit(desired, JointMeasurements(q, np.zeros(12), np.zeros(12), np.zeros(12)))
    assert limited.kp[2] == 0.0 and limited.torque[2] < 0.0
    assert limited.torque[4] == pytest.approx(desired.torque[4])  # feed-forward + PD = -(limit - 50) N m
    assert limited.kp[4] == 100.0


def _assert_safe(rig, caplog, text):
    assert rig.status.state == SupervisorState.DAMPING
    assert any(text in record.getMessage() for record in caplog.records if record.levelno >= logging.ERROR)
    for _ in range(1100):  # damping_duration, then exit motor mode
        output = rig.tick()
    assert output.state == SupervisorState.STOPPED
    assert all(not m.motor_mode for m in rig.motors.values())


def test_replies_queued_by_the_deadline_are_read_however_late(rig):
    # the deadline has passed before the first read (a slow host), but
    # every reply was waiting on its bus by then
    rig.tick(reply_window=-1.0)
    assert rig.counters["received"] == 12 and rig.counters["missed_replies"] == 0


def test_a_late_reply_does_not_lag_its_motor_from_then_on(rig):
    # the FL knee's reply (the last of its bus each round) misses its
    # deadline once, while the joint moves 5 mrad a round (a round takes
    # about a millisecond of the fake clock: within the motor's speed)
    positions = []
    for i in range(4):
        rig.motors[5].position = rig.start_positions[5] + 0.005 * i
        rig.delayed = {5} if i == 1 else set()
        rig.tick()
        positions.append(rig.measured.position[5] - rig.start_positions[5])
    # the missed round keeps the last measurement; the late reply is read
    # before the next round goes out, and that round's own reply is current
    np.testing.assert_allclose(positions, [0.0, 0.0, 0.01, 0.015], atol=5e-4)  # a quantisation step
    counters = rig.counters
    assert counters["missed_replies"] == 1 and counters["late_replies"] == 1


def test_a_babbling_bus_cannot_hold_the_reply_loop(virtual_rig):
    rig = virtual_rig
    channel = rig.layout.channels[0]
    rig.silent = {rig.layout.on_channel(channel)[0].joint}
    junk = can.Message(arbitration_id=HOST_ID, data=bytes([9, 0, 0, 0, 0, 0]), is_extended_id=False)
    for _ in range(200):
        rig.boards[channel].bus.send(junk)
    rig.tick(reply_window=-1.0)
    counters = rig.counters
    # before the round's frames go out, at most two frames per motor of the
    # bus read as late replies; past the deadline, at most one more pass per
    # motor (13 frames); its motors' replies queued behind count missed
    assert counters["unknown_ids"] == 2 * len(rig.layout.on_channel(channel)) + len(rig.layout.motors) + 1
    assert counters["missed_replies"] == 3 and counters["received"] == 9


def test_motor_that_stops_replying(rig, caplog):
    run_until_running(rig)
    rig.silent = {4}
    for _ in range(25):
        rig.tick()
    _assert_safe(rig, caplog, "no reply from 1 motor(s): FL_hip")
    assert rig.counters["missed_replies"] >= 20


def _datagram_sizes(bus) -> list[int]:
    """The sizes of the datagrams queued on a unix_datagram bus's socket, read off it."""
    raw = socket.socket(fileno=socket.dup(bus.fileno()))
    sizes = []
    try:
        while True:
            try:
                sizes.append(len(raw.recv(4096, socket.MSG_DONTWAIT)))
            except BlockingIOError:
                return sizes
    finally:
        raw.close()


def test_on_frame_sockets_a_bus_round_is_one_datagram_each_way(description):
    """The core sends a bus's frames of a round in one datagram (each of its
    boards woken once a round), and a board on the core answers them in
    one; the frames inside are SocketCAN's, as on a robot's bus."""
    with tempfile.TemporaryDirectory(prefix="c3-") as folder:
        rig = Rig(description, "leg", "unix_datagram", Path(folder))
        try:
            commands = JointCommands.torque_only(np.zeros(12), np.zeros(12))
            rig.transport.send(rig.bus_state, commands)
            for channel, board in rig.boards.items():
                assert _datagram_sizes(board.bus) == [16 * len(rig.layout.on_channel(channel))]
            rig.transport.send(rig.bus_state, commands)
            for board in rig.boards.values():
                assert board.service(0.0) == len(board.motors)
            for channel, bus in rig.host_buses.items():
                assert _datagram_sizes(bus) == [16 * len(rig.layout.on_channel(channel))]
        finally:
            rig.close()


def test_a_board_that_restarts_is_found_again_at_the_next_round(description):
    """On frame sockets the host reads a bus's nodes again only when its
    folder changes (or a peer refuses): a board whose process ends and
    starts again, a new socket in the folder, has its frames from the next
    round, and its motors' missed count goes back to 0."""
    with tempfile.TemporaryDirectory(prefix="c3-") as folder:
        rig = Rig(description, "leg", "unix_datagram", Path(folder))
        try:
            run_until_running(rig)
            channel = rig.layout.channels[1]
            joints = [m.joint for m in rig.layout.on_channel(channel)]
            board = rig.boards.pop(channel)
            board.bus.shutdown()  # its process ends: its socket file goes
            for _ in range(3):
                rig.tick()
            assert rig.measured.missed[joints].tolist() == [3] * len(joints)
            restarted = can.Bus(interface="unix_datagram", channel=str(Path(folder) / channel))
            rig.boards[channel] = MotorBoardEmulator(restarted, list(board.motors.values()))
            received = rig.counters["received"]
            rig.tick()
            assert rig.counters["received"] - received == 12
            assert rig.measured.missed.tolist() == [0] * 12
            assert rig.status.state == SupervisorState.RUNNING
        finally:
            rig.close()


def test_the_pipelined_exchange_uses_the_last_rounds_replies_and_still_fails_safe(rig, caplog):
    # MIT's SPIne exchange: a tick sends its frames and takes the replies to
    # the last round's, so the measurements are a round older and none is missed
    rig.tick(pipelined=True)
    rig.status = rig.supervisor.request_enable(rig.status)
    for _ in range(4):
        rig.tick(pipelined=True)
    assert rig.status.state == SupervisorState.RUNNING
    before = rig.measured.position.copy()
    rig.move(rig.joint_positions + 0.05)
    rig.tick(pipelined=True)  # the motors answered with the new positions: not taken yet
    np.testing.assert_allclose(rig.measured.position, before, atol=1e-3)
    rig.tick(pipelined=True)
    np.testing.assert_allclose(rig.measured.position, rig.joint_positions, atol=1e-3)
    assert rig.counters["missed_replies"] == 0 and rig.counters["late_replies"] == 0
    assert rig.bus_state.awaiting.all()  # every motor sent its frame: its reply awaited next tick
    rig.silent = {4}
    for _ in range(25):
        rig.tick(pipelined=True)
    _assert_safe(rig, caplog, "no reply from 1 motor(s): FL_hip")
    assert rig.counters["missed_replies"] >= 20


def test_dropped_replies_trip_only_when_stale(rig, caplog):
    run_until_running(rig)
    for i in range(40):
        rig.silent = {7} if i % 4 == 0 else set()  # every fourth reply lost
        rig.tick()
    assert rig.status.state == SupervisorState.RUNNING
    rig.silent = {7}
    for _ in range(25):
        rig.tick()
    _assert_safe(rig, caplog, "HR_hip")


def test_a_reply_no_motor_could_send_faults_that_motor(rig, caplog):
    """A position that jumps by more than the motor's fastest speed allows
    between two replies (a corrupt reply, or one its firmware overflowed)
    is not acted on: the measurement keeps the last good reply, and the
    supervisor damps the joints naming the motor."""
    run_until_running(rig)
    joint = 4
    before = rig.measured.position[joint]
    rig.motors[joint].position += 3.0  # rad at the motor, within one exchange
    rig.tick()
    assert rig.measured.position[joint] == before
    assert rig.counters["implausible_replies"] == 1
    rig.tick()
    _assert_safe(rig, caplog, "implausible reply from FL_hip")


# the largest jump (rad, at the motor) a reply may make within one exchange:
# 1.5 times the motor's top speed over the least reply interval the host
# allows (5 ms), and four steps of the position's quantisation
# (core/src/motor_bus_exchange.cpp)
PLAUSIBLE_JUMP = 1.5 * max(map(abs, MINI_CHEETAH_RANGES.velocity)) * 0.005 + 4 * MINI_CHEETAH_RANGES.resolution(
    "position"
)


@pytest.mark.parametrize("factor, implausible", [(0.5, False), (2.0, True)])
def test_a_reply_is_implausible_from_twice_the_motors_fastest_jump(virtual_rig, caplog, factor, implausible):
    """Half the fastest jump a motor can make between two replies is taken
    as it is; twice it is not taken, and the supervisor damps the joints."""
    rig = virtual_rig
    assert PLAUSIBLE_JUMP == pytest.approx(0.489, abs=0.002)
    run_until_running(rig)
    joint = 4
    before = rig.measured.position[joint]
    rig.motors[joint].position += factor * PLAUSIBLE_JUMP
    rig.tick()
    assert rig.counters["implausible_replies"] == int(implausible)
    if implausible:
        assert rig.measured.position[joint] == before
        rig.tick()
        _assert_safe(rig, caplog, "implausible reply from FL_hip")
    else:
        motor = next(m for m in rig.layout.motors if m.joint == joint)
        jump = motor.direction * (rig.measured.position[joint] - before)
        assert jump == pytest.approx(factor * PLAUSIBLE_JUMP / motor.transmission, abs=1e-3)
        rig.tick()
        assert rig.status.state == SupervisorState.RUNNING


def _start_check(description, joint: int, past: float):
    """The supervisor's status after the enable request with `joint` read
    `past` rad beyond its upper limit (past < 0: below its lower limit by
    -past), every other joint standing, every motor fresh."""
    supervisor = SafetySupervisor(SafetyLimits.from_model(description))
    position = description.standing_joint_positions(0.45)
    if past > 0:
        position[joint] = description.joint_upper_limits[joint] + past
    else:
        position[joint] = description.joint_lower_limits[joint] + past
    measured = JointMeasurements(position, np.zeros(12), np.zeros(12), np.zeros(12))
    status = supervisor.request_enable(SupervisorStatus())
    return supervisor.step(status, 0.001, JointCommands.torque_only(np.zeros(12), position), measured).status


@pytest.mark.parametrize("joint", [0, 2, 10])
@pytest.mark.parametrize("side", [1.0, -1.0])
def test_the_start_check_enables_a_joint_0_2_rad_outside_its_range_and_not_0_4(description, caplog, joint, side):
    """A robot folded against its stops reads a little past them (0.2 rad:
    it enables); 0.4 rad past is a motor mounted or zeroed wrongly: no motor
    mode, one line naming the joint."""
    assert _start_check(description, joint, 0.2 * side).state == SupervisorState.ENABLING
    status = _start_check(description, joint, 0.4 * side)
    assert status.state == SupervisorState.STOPPED
    assert status.fault.startswith(f"{JOINT_NAMES[joint]} reads") and "outside its range" in status.fault


def test_corrupt_frame_and_unknown_id_are_logged_and_ignored(rig, caplog):
    run_until_running(rig)
    board = rig.boards[rig.layout.channels[0]]
    board.bus.send(can.Message(arbitration_id=HOST_ID, data=bytes([1, 2, 3]), is_extended_id=False))
    board.bus.send(can.Message(arbitration_id=HOST_ID, data=bytes([9, 0, 0, 0, 0, 0]), is_extended_id=False))
    rig.tick()
    counters = rig.counters
    assert counters["corrupt_frames"] == 1 and counters["unknown_ids"] == 1
    assert rig.status.state == SupervisorState.RUNNING
    messages = [record.getMessage() for record in caplog.records]
    assert any("corrupt reply" in m for m in messages) and any("unknown motor id 9" in m for m in messages)


def test_bus_error_on_send(rig, caplog):
    run_until_running(rig)
    channel = rig.layout.channels[1]
    broken = rig.host_buses[channel]

    if isinstance(broken, UnixDatagramBus):
        # the bus's motor board no longer takes frames: the core's sends to it fail (EPIPE)
        rig.boards[channel].bus._socket.shutdown(socket.SHUT_RD)
    else:

        def failing_send(message, timeout=None):
            raise can.CanOperationError("Transmit buffer full")

        broken.send = failing_send
    for _ in range(25):
        rig.tick()
    assert rig.counters["send_errors"] > 0
    assert any("CAN send failed" in record.getMessage() for record in caplog.records)
    assert rig.status.state in (SupervisorState.DAMPING, SupervisorState.STOPPED)
    assert "no reply from" in rig.status.fault and "FR_" in rig.status.fault


def test_estop(rig, caplog):
    run_until_running(rig)
    rig.tick(estop=True)
    _assert_safe(rig, caplog, "e-stop pressed")


def test_orientation_beyond_the_limit(rig, caplog):
    run_until_running(rig)
    rig.tick(roll_pitch=(0.1, 0.9))
    _assert_safe(rig, caplog, "body tilted")


def test_non_finite_command(rig, caplog):
    run_until_running(rig)
    bad = JointCommands.torque_only(np.full(12, np.nan), rig.measured.position)
    rig.tick(bad)
    _assert_safe(rig, caplog, "non-finite command")


def test_emulated_motor_firmware_behaviour():
    from cheetah3.hardware.motor_protocol import CHEETAH3_RANGES, EXIT_MOTOR_MODE, ZERO_POSITION

    motor = EmulatedMotor(1, CHEETAH3_RANGES)
    motor.position = 0.3
    command = pack_command(MotorCommand(position=0.5, kp=100.0), CHEETAH3_RANGES)
    motor.receive(command, 0.0)
    assert motor.torque(0.0) == 0.0  # menu mode: stored, not applied
    motor.receive(ZERO_POSITION, 0.001)
    assert motor.zero_offset == pytest.approx(0.3)
    motor.receive(ENTER_MOTOR_MODE, 0.002)
    motor.receive(command, 0.003)
    assert motor.torque(0.004) == pytest.approx(100.0 * 0.5, abs=0.2)  # position is now 0 after zeroing
    motor.receive(ZERO_POSITION, 0.005)  # ignored in motor mode
    assert motor.zero_offset == pytest.approx(0.3)
    assert motor.torque(0.003 + 0.030) == 0.0  # the 25 ms watchdog went limp
    motor.receive(EXIT_MOTOR_MODE, 0.04)
    assert not motor.motor_mode and motor.command == MotorCommand()


@pytest.mark.realtime
@pytest.mark.parametrize(
    "name, physics", [("hardware_trot", "drake"), ("hardware_mini_cheetah", "drake"), ("hardware_trot", "mujoco")]
)
def test_emulated_robot_trots_through_the_can_codec(name, physics):
    from cheetah3.diagrams import SCENARIOS_DIR
    from cheetah3.diagrams.metrics import compute_metrics
    from cheetah3.diagrams.runner import build_diagram, run_diagram
    from cheetah3.diagrams.scenario import load_scenario

    scenario = load_scenario(SCENARIOS_DIR / f"{name}.yaml")
    scenario.duration = 4.5
    scenario.physics = physics  # the emulated motors' robot on either engine
    rig = build_diagram(scenario, hardware=True, emulate=True)
    assert rig.station.rig.physics == physics
    run = run_diagram(rig)
    timing = run.loop_timing
    metrics = compute_metrics(scenario, run)
    assert not metrics["fell"]
    # the run ends in the orderly damped stop: no fault, the motors out of motor mode
    assert (
        run.hardware["supervisor_state"] == SupervisorState.STOPPED.value and run.hardware["supervisor_fault"] is None
    )
    assert not any(motor.motor_mode for board in rig.station.rig.boards for motor in board.motors.values())
    assert metrics["segments"][-1]["mean_vx"] == pytest.approx(0.5, rel=0.2)
    assert metrics["final_position"][0] > 0.6
    counters = run.hardware["can_counters"]  # from the run's last context
    # a reply can miss its 0.6 ms window when the host is loaded; it is read
    # at the next exchange, and the supervisor only trips after 10 in a row
    assert counters["received"] >= 0.99 * counters["sent"]
    # paced in real time (the simulator's pacing is soft: after a stall it
    # runs the ticks it owes back to back, so single periods say little)
    assert timing.ticks > 0.9 * scenario.duration / scenario.controller.leg_control_period
    assert run.wall_time > 0.95 * run.duration
    # the MPC planned beside the loop, every plan accounted for (one may be in flight at the end)
    planner = run.mpc_totals["planner"]
    assert planner["requested"] - 1 <= planner["delivered"] + planner["dropped"] <= planner["requested"]
    if name == "hardware_trot":
        # a 1 ms solve every 32 ms: every plan delivered, within its first step
        assert planner["dropped"] == 0 and planner["late"] <= 0.05 * planner["delivered"]
    else:
        # the Mini Cheetah's standing solves (20 steps of four feet) take longer than its 13 ms step: the
        # planner skips to the newest request there, and keeps up once it trots
        assert planner["delivered"] >= 0.6 * planner["requested"]
    if name == "hardware_mini_cheetah":
        # the knee's motor turns 1.555 times its joint, within the Mini Cheetah motors' ranges
        layout = rig.station.rig.layout
        knees = [m for m in layout.motors if m.can_id == 3]
        assert all(m.transmission == 1.555 and m.ranges.torque == (-18.0, 18.0) for m in knees)


def test_hardware_command_needs_an_imu_port_or_emulation(tmp_path, capsys):
    from cheetah3.diagrams import SCENARIOS_DIR
    from cheetah3.diagrams.cli import main

    assert main(["hardware", str(SCENARIOS_DIR / "hardware_trot.yaml"), "--out", str(tmp_path)]) == 2
    error = capsys.readouterr().err.strip()
    assert error == "cheetah3: error: hardware.imu_port: a real robot needs an IMU; set it, or run with --emulate"


def test_hardware_command_names_a_planner_that_gives_no_first_plan_in_one_line(tmp_path, capsys, monkeypatch):
    """The MPC's planner process starts but never plans: the run's loop does
    not start, and the command says why in one line (exit 1), not a
    traceback."""
    from cheetah3.controller import asynchronous_mpc
    from cheetah3.diagrams import SCENARIOS_DIR
    from cheetah3.diagrams.cli import main
    from cheetah3.mpc.planner_process import PlannerProcess

    monkeypatch.setattr(asynchronous_mpc, "FIRST_PLAN_TIMEOUT", 0.2)
    monkeypatch.setattr(PlannerProcess, "arrived", lambda self, timeout=0.0: [])
    arguments = ["hardware", str(SCENARIOS_DIR / "hardware_trot.yaml"), "--emulate", "--out", str(tmp_path)]
    assert main(arguments) == 1
    error = capsys.readouterr().err.strip().splitlines()
    assert error[-1] == "cheetah3: error: the MPC planner process gave no first plan within 0 s"


def test_hardware_command_names_the_bus_it_cannot_open(tmp_path, capsys):
    from cheetah3.diagrams.cli import main

    blocker = tmp_path / "not_a_folder"
    blocker.write_text("")
    scenario = tmp_path / "robot.yaml"
    hardware = f"{{interface: unix_datagram, channel_prefix: '{blocker}/can', imu_port: /dev/null}}"
    scenario.write_text(f"hardware: {hardware}\n")
    assert main(["hardware", str(scenario), "--out", str(tmp_path / "out")]) == 2
    error = capsys.readouterr().err.strip().splitlines()
    assert len(error) == 1
    assert error[0].startswith(f"cheetah3: error: hardware: cannot open CAN channel '{blocker}/can_")


@pytest.mark.closed_loop
def test_ctrl_c_on_hardware_damps_then_leaves_motor_mode():
    from cheetah3.diagrams import SCENARIOS_DIR
    from cheetah3.diagrams.runner import build_diagram, run_diagram
    from cheetah3.diagrams.scenario import load_scenario

    scenario = load_scenario(SCENARIOS_DIR / "hardware_trot.yaml")
    rig = build_diagram(scenario, hardware=True, emulate=True)
    rig.station.legs.supervisor.limits.damping_duration = 0.2

    def interrupt(t, duration, timing, status):
        if t >= 0.5:
            raise KeyboardInterrupt

    run = run_diagram(rig, progress=interrupt)
    assert run.interrupted and run.duration < 1.0
    assert run.hardware["supervisor_state"] == SupervisorState.STOPPED.value
    assert "Ctrl-C" in run.hardware["supervisor_fault"]
    motors = [motor for board in rig.station.rig.boards for motor in board.motors.values()]
    assert len(motors) == 12 and not any(motor.motor_mode for motor in motors)


@pytest.mark.closed_loop
def test_a_board_that_goes_silent_trips_the_pipelined_round_made_in_one_call():
    """The pipelined exchange's running ticks in one call of the core: when
    a board stops answering mid-trot, the round that finds a motor past its
    missed replies is not sent, and the tick goes on step by step: the
    supervisor names the board's motors and damps to a stop."""
    from cheetah3.diagrams import SCENARIOS_DIR
    from cheetah3.diagrams.runner import build_diagram, run_diagram
    from cheetah3.diagrams.scenario import load_scenario

    scenario = load_scenario(SCENARIOS_DIR / "hardware_trot.yaml")
    scenario.hardware.exchange = "pipelined"
    scenario.controller.mpc.planner = "in_loop"
    rig = build_diagram(scenario, hardware=True, emulate=True)
    legs = rig.station.legs
    legs.supervisor.limits.damping_duration = 0.2
    board = rig.station.rig.boards[0]
    silenced_at = 1.5  # s: trotting in place

    def silent(now, timeout=0.0):  # reads its frames, answers none
        while board.bus.recv(0.0) is not None:
            pass
        return 0

    def progress(t, duration, timing, status):
        if t >= silenced_at:
            board.service = silent

    outcomes = []
    one_call = legs.transport.run_pipelined_round

    def counted(*arguments):
        report = one_call(*arguments)
        outcomes.append(report.outcome)
        return report

    legs.transport.run_pipelined_round = counted
    run = run_diagram(rig, progress=progress)
    assert run.hardware["supervisor_state"] == SupervisorState.STOPPED.value
    fault = run.hardware["supervisor_fault"]
    layout = rig.station.rig.layout
    silent_joints = [JOINT_NAMES[m.joint] for m in layout.on_channel(layout.channels[0])]
    assert fault.startswith("no reply from 3 motor(s): ") and all(name in fault for name in silent_joints)
    # the rounds ran in one call until one found the fault (2: a check faulted), then the damped stop
    assert outcomes.count(0) > 0.8 * silenced_at / scenario.controller.leg_control_period
    assert outcomes[-1] == 2 and 2 not in outcomes[:-1]
    assert silenced_at < run.duration < silenced_at + 0.25 + 0.3
    answering = [motor for other in rig.station.rig.boards[1:] for motor in other.motors.values()]
    assert len(answering) == 9 and not any(motor.motor_mode for motor in answering)  # they left motor mode


def test_an_imu_that_stops_mid_trot_trips_the_supervisor_to_a_damped_stop():
    """An IMU whose reads fail from mid-trot on (the VectorNav driver's do
    once it has sent no good packet for 25 ms): the loop does not walk on the
    held sample; the supervisor names the IMU and the time its reads began
    to fail, and damps to a stop."""
    from cheetah3.diagrams import SCENARIOS_DIR
    from cheetah3.diagrams.runner import build_diagram, run_diagram
    from cheetah3.diagrams.scenario import load_scenario

    scenario = load_scenario(SCENARIOS_DIR / "hardware_trot.yaml")
    scenario.hardware.exchange = "pipelined"
    scenario.controller.mpc.planner = "in_loop"
    rig = build_diagram(scenario, hardware=True, emulate=True)
    rig.station.legs.supervisor.limits.damping_duration = 0.2
    imu = rig.station.imu
    read = imu._read
    stopped_at = 1.5  # s: trotting in place
    stopped = []

    def stopping_imu():
        if stopped:
            raise TimeoutError("VectorNav IMU: no good packet (last 30 ms ago; 0 CRC errors)")
        return read()

    def progress(t, duration, timing, status):
        if t >= stopped_at:
            stopped.append(t)

    imu._read = stopping_imu
    run = run_diagram(rig, progress=progress)
    assert run.hardware["supervisor_state"] == SupervisorState.STOPPED.value
    fault = run.hardware["supervisor_fault"]
    lost_since = float(fault.removeprefix("IMU: no sample since ").removesuffix(" s"))
    assert fault.startswith("IMU: no sample since ") and stopped_at <= lost_since < stopped_at + 0.01
    assert stopped_at < run.duration < stopped_at + 0.25 + 0.3


def test_the_wiring_check_reads_every_motor_and_the_imu_in_emulation(capsys):
    from cheetah3.diagrams import SCENARIOS_DIR
    from cheetah3.diagrams.cli import main

    assert main(["hardware", str(SCENARIOS_DIR / "hardware_stand_up.yaml"), "--check", "--emulate"]) == 0
    lines = capsys.readouterr().out.strip().splitlines()
    motors = [line for line in lines if "replies, position" in line]
    assert len(motors) == 12 and all("20/20 replies" in line and "OUTSIDE" not in line for line in motors)
    # lying folded: the knees read near their upper limit
    assert all("+2.700 rad" in line for line in motors if "knee" in line)
    assert lines[-1].startswith("wiring check passed: 12 of 12 motors answered")


def test_the_wiring_check_names_the_motors_that_do_not_answer(tmp_path, capsys):
    from cheetah3.diagrams.cli import main
    from cheetah3.hardware.vectornav_emulator import EmulatedVectorNav

    imu = EmulatedVectorNav(tmp_path / "imu")
    streaming = threading.Event()

    def stream():  # the VectorNav streams whether or not anyone listens
        while not streaming.wait(0.005):
            imu.send(np.array([1.0, 0, 0, 0, 0, 0, 0, 0, 0, 9.81]))

    streamer = threading.Thread(target=stream)
    streamer.start()
    try:
        scenario = tmp_path / "robot.yaml"
        hardware = f"{{interface: unix_datagram, channel_prefix: '{tmp_path}/can', imu_port: '{tmp_path}/imu'}}"
        scenario.write_text(f"hardware: {hardware}\n")
        assert main(["hardware", str(scenario), "--check"]) == 1
    finally:
        streaming.set()
        streamer.join()
        imu.close()
    lines = capsys.readouterr().out.strip().splitlines()
    assert sum(line.endswith(": no reply") for line in lines) == 12
    assert any(line.startswith("  IMU: ") and "specific force 9.81" in line for line in lines)
    assert lines[-1].startswith(f"wiring check FAILED: no reply from FR_abad ({tmp_path}/can_FR id 1)")


def test_a_hardware_run_needs_an_output_folder(capsys):
    from cheetah3.diagrams import SCENARIOS_DIR
    from cheetah3.diagrams.cli import main

    assert main(["hardware", str(SCENARIOS_DIR / "hardware_trot.yaml"), "--emulate"]) == 2
    assert "--out is needed" in capsys.readouterr().err


def test_zeroing_sets_every_motor_to_the_calibration_posture_in_menu_mode(capsys):
    from cheetah3.diagrams import SCENARIOS_DIR
    from cheetah3.diagrams.cli import main

    assert main(["hardware", str(SCENARIOS_DIR / "hardware_stand_up.yaml"), "--zero", "--emulate"]) == 0
    lines = capsys.readouterr().out.strip().splitlines()
    zeroed = [line for line in lines if "calibration posture" in line and "->" in line]
    assert len(zeroed) == 12
    # lying folded before, the calibration posture (all joints 0 with the default layout) after
    assert all(line.split("->")[1].strip().startswith(("+0.000", "-0.000")) for line in zeroed)
    assert any("+2.700 ->" in line for line in zeroed if "knee" in line)
    assert lines[-1] == "zeroing done: 12 motors read the calibration posture; nothing was enabled"


def _mini_cheetah_layouts():
    from cheetah3.diagrams import SCENARIOS_DIR
    from cheetah3.diagrams.hardware_buses import motor_layout
    from cheetah3.diagrams.scenario import load_scenario

    scenario = load_scenario(SCENARIOS_DIR / "hardware_mini_cheetah.yaml")
    mixed = motor_layout(scenario)
    scenario.hardware.directions, scenario.hardware.offsets = [], []
    return scenario.robot_description(), mixed, motor_layout(scenario)


def _joint_space_run(rig, steps=60):
    """Moves the joints along a smooth path under a PD plus feed-forward
    command; the host's measurements and the torques the motors apply, at
    the joints, every tick."""
    run_until_running(rig)
    records = []
    for k in range(steps):
        phase = 2 * np.pi * k / steps
        rig.move(
            rig.start_positions + 0.02 * np.sin(phase + np.arange(12)),
            2.0 * np.cos(phase + np.arange(12)) / steps * np.pi,
        )
        desired = JointCommands(
            position=rig.start_positions + 0.03 * np.cos(phase + np.arange(12)),
            velocity=np.full(12, 0.4),
            kp=np.full(12, 20.0),
            kd=np.full(12, 0.5),
            torque=3.0 * np.sin(phase - np.arange(12)),
        )
        rig.tick(desired)
        m = rig.measured
        records.append((m.position.copy(), m.velocity.copy(), m.torque.copy(), rig.applied_joint_torques(rig.clock.t)))
    return [np.array(column) for column in zip(*records)]


def test_the_mini_cheetahs_mixed_motor_layout_is_the_same_robot_in_joint_space():
    """MIT's signs and offsets (hardware_mini_cheetah.yaml) against every
    motor +1 with no offset: the same joint positions, velocities and
    measured torques, and the same torques applied at the joints, to the
    codec's resolution (one layout's motor angles are another's plus an
    offset, so they quantise apart by up to a step)."""
    description, mixed, positive = _mini_cheetah_layouts()
    assert set(mixed.directions()) == {-1.0, 1.0} and np.abs(mixed.offsets()).max() > 4.0
    runs = []
    for layout in (mixed, positive):
        rig = Rig(description, "leg", layout=layout)
        try:
            runs.append(_joint_space_run(rig))
        finally:
            rig.close()
    (q1, v1, tau1, applied1), (q2, v2, tau2, applied2) = runs
    ranges = MINI_CHEETAH_RANGES
    np.testing.assert_allclose(q1, q2, atol=2 * ranges.resolution("position"))
    np.testing.assert_allclose(v1, v2, atol=2 * ranges.resolution("velocity"))
    # measured torque at the joint: the motor's times the knee's belt; two
    # steps of the motor's torque quantisation, and the PD on the quantised
    # angles (kp 20 N m / rad at the joint)
    atol = 2 * 1.555 * ranges.resolution("torque") + 20.0 * 4 * ranges.resolution("position")
    np.testing.assert_allclose(tau1, tau2, atol=atol)
    np.testing.assert_allclose(applied1, applied2, atol=atol)
    assert np.abs(applied1).max() > 1.0  # the motors did push


def test_a_motor_mounted_the_other_way_round_is_caught_before_motor_mode(caplog):
    """The host believes the FR knee turns +1 where it turns -1: the knee
    reads on the wrong side of its range, and the supervisor does not enable."""
    description, mixed, _ = _mini_cheetah_layouts()
    wrong = list(mixed.motors)
    knee = wrong[2]
    wrong[2] = dataclasses.replace(knee, direction=-knee.direction)
    rig = Rig(description, "leg", layout=type(mixed)(tuple(wrong)), motor_layout=mixed)
    try:
        rig.tick()  # the motors answer with their positions
        rig.status = SafetySupervisor.request_enable(rig.status)
        for _ in range(5):
            rig.tick()
        assert rig.status.state in (SupervisorState.DAMPING, SupervisorState.STOPPED)
        assert not any(motor.motor_mode for motor in rig.motors.values())
        messages = [r.getMessage() for r in caplog.records if r.levelno >= logging.ERROR]
        assert any("FR_knee reads" in m and "direction" in m for m in messages), messages
    finally:
        rig.close()
