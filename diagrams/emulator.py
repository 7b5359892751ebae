"""The emulated robot in its own process (`cheetah3 emulate SCENARIO`), for
`cheetah3 hardware SCENARIO` to run on as on a robot.

It serves the emulated motor boards of diagrams.emulated_robot on the buses
the scenario's hardware section names (`interface` and `channels`: on one
machine the `unix_datagram` interface, whose channels are folders), and an
emulated VectorNav on a pseudo-terminal linked at `hardware.imu_port`. The
host then uses its real transport, IMU driver and pacing, in another
process, and nothing but those buses and that port joins the two.

The emulated world moves in lock step with the host: it advances one
control period once every motor has had its frame of the round (or, should
a frame be lost, once the round's first frame is 1.5 periods old), and
stands still while no frames come. A host that ran late and sent its next
tick's frames before the emulator had read the last tick's has them
answered together, and the world advances one period for each of those
ticks (under the newest command), up to MAX_PERIODS_A_ROUND, so that its
clock keeps the host's tick count through a late tick (`caught_up` counts
those periods); the ticks of a longer backlog beyond them are merged
(`merged`), so that an emulator behind the host answers the next round at
once instead of spending it on physics (on Drake at 500 Hz, catching up a
start-up backlog of ten periods in one round kept the motors silent for
21 ms, and the host's supervisor stopped on their missed replies). The IMU
sends a packet after every advance, and every 5 ms while the world stands
still (the VectorNav streams whether or not anyone listens).

Once per emulated second it prints one status line with the ground truth
(body position, roll and pitch, whether it has fallen), which a test or an
operator reads; SIGTERM or Ctrl-C ends it cleanly (the buses' sockets and
the IMU link removed).
"""

from __future__ import annotations

import dataclasses
import gc
import math
import select
import signal
import sys
import time
from collections.abc import Callable

import can

from cheetah3.controller.operator_command import scheduled_modes
from cheetah3.diagrams.emulated_robot import EmulatedRobot
from cheetah3.diagrams.hardware_buses import motor_layout
from cheetah3.diagrams.hardware_station import make_emulated_robot
from cheetah3.diagrams.scenario import Scenario
from cheetah3.diagrams.simulated_robot import has_fallen
from cheetah3.hardware.vectornav_emulator import EmulatedVectorNav
from cheetah3.robot.robot_state import POSITION, QUATERNION, roll_pitch_yaw, rotation_from_quaternion

IDLE_IMU_PERIOD = 0.005  # s between IMU packets while the world stands still
# the most control periods a round advances: its own and one late tick's
MAX_PERIODS_A_ROUND = 2


@dataclasses.dataclass
class EmulatorCounters:
    """Rounds advanced (control periods: one per host tick but the merged
    ones), those advanced with a frame missing, the periods caught up (of
    host ticks whose frames came in a round with an earlier tick's), the
    host ticks merged into a round without a period of their own (a backlog
    beyond MAX_PERIODS_A_ROUND), and frames answered."""

    rounds: int = 0
    incomplete_rounds: int = 0
    caught_up: int = 0
    merged: int = 0
    frames: int = 0
    # over the rounds since the last status line: the longest answer (first
    # frame of the round to its last reply) and the longest advance, s
    longest_answer: float = 0.0
    longest_advance: float = 0.0


def status_line(rig: EmulatedRobot, counters: EmulatorCounters) -> str:
    """One line of ground truth, as the emulator prints it."""
    state = rig.robot_state()
    roll, pitch, _ = roll_pitch_yaw(rotation_from_quaternion(state[QUATERNION]))
    x, y, z = state[POSITION]
    return (
        f"emulator: t {rig.time:.2f} s, body x {x:+.3f} y {y:+.3f} z {z:.3f} m, "
        f"roll {math.degrees(roll):+.1f} pitch {math.degrees(pitch):+.1f} deg, "
        f"fallen {'yes' if has_fallen(state, rig.description.nominal_body_height) else 'no'}, "
        f"rounds {counters.rounds}, "
        f"incomplete {counters.incomplete_rounds}, caught up {counters.caught_up}, merged {counters.merged}, "
        f"longest answer {counters.longest_answer * 1e3:.2f} ms, "
        f"longest advance {counters.longest_advance * 1e3:.2f} ms"
    )


def advance_round(rig: EmulatedRobot, counters: EmulatorCounters, complete: bool) -> None:
    """Advances the world at the end of a round: one control period for each
    host tick whose frames came in it, up to MAX_PERIODS_A_ROUND (one at
    least: a round that ended with a frame missing), counted in `counters`."""
    ticks = max(1, rig.rounds_commanded())
    periods = min(ticks, MAX_PERIODS_A_ROUND)
    rig.advance(periods)
    counters.rounds += periods
    counters.caught_up += periods - 1
    counters.merged += ticks - periods
    counters.incomplete_rounds += 0 if complete else 1


def serve(
    scenario: Scenario,
    should_stop: Callable[[], bool] = lambda: False,
    report: Callable[[str], None] = print,
    meshcat=None,
) -> EmulatorCounters:
    """Serves the emulated robot of `scenario` until `should_stop()`,
    drawing it in `meshcat` if given."""
    settings = scenario.hardware
    if not settings.imu_port:
        raise ValueError("hardware.imu_port: the emulator serves its IMU there, and none is set")
    description = scenario.robot_description()
    layout = motor_layout(scenario)
    period = scenario.controller.leg_control_period
    buses = {}
    imu = None
    counters = EmulatorCounters()
    try:
        for channel in layout.channels:
            buses[channel] = can.Bus(interface=settings.interface, channel=channel)
        rig = make_emulated_robot(scenario, description, layout, buses, scheduled_modes(scenario.commands)[0], meshcat)
        imu = EmulatedVectorNav(settings.imu_port)
        imu.send(rig.imu_sample())
        report(
            f"emulator: ready: {len(layout.motors)} motors on {settings.interface} "
            f"{', '.join(layout.channels)}; IMU at {settings.imu_port} ({imu.port})"
        )
        descriptors = [bus.fileno() for bus in buses.values()]
        gc.collect()
        gc.freeze()  # set-up objects out of the collector's reach: no pauses to scan them mid-round
        round_started = None  # wall time of the first frame of the round not yet advanced
        last_imu = time.monotonic()
        next_report = 1.0
        while not should_stop():
            select.select(descriptors, [], [], IDLE_IMU_PERIOD)
            counters.frames += rig.answer_frames()
            now = time.monotonic()
            if rig.any_motor_commanded() and round_started is None:
                round_started = now
            complete = rig.every_motor_commanded()
            if complete or (round_started is not None and now - round_started > 1.5 * period):
                counters.longest_answer = max(counters.longest_answer, now - round_started)
                advance_round(rig, counters, complete)
                counters.longest_advance = max(counters.longest_advance, time.monotonic() - now)
                round_started = None
                imu.send(rig.imu_sample())
                last_imu = now
                if rig.time >= next_report - 1e-9:
                    report(status_line(rig, counters))
                    counters.longest_answer = counters.longest_advance = 0.0
                    next_report += 1.0
            elif now - last_imu >= IDLE_IMU_PERIOD:
                imu.send(rig.imu_sample())
                last_imu = now
    finally:
        for bus in buses.values():
            bus.shutdown()
        if imu is not None:
            imu.close()
    return counters


def run_emulator(scenario: Scenario, meshcat=None) -> int:
    """`cheetah3 emulate`: serves until SIGTERM or Ctrl-C; exit status 0."""
    stop = {"requested": False}

    def request_stop(_signal, _frame):
        stop["requested"] = True

    signal.signal(signal.SIGTERM, request_stop)

    def report(line: str) -> None:
        print(line, flush=True)

    try:
        counters = serve(scenario, lambda: stop["requested"], report, meshcat)
    except KeyboardInterrupt:
        return 0
    print(
        f"emulator: stopped after {counters.rounds} rounds ({counters.incomplete_rounds} with a frame missing, "
        f"{counters.caught_up} caught up, {counters.merged} merged)",
        file=sys.stderr,
    )
    return 0


__all__ = ["serve", "run_emulator", "status_line", "advance_round", "EmulatorCounters"]
