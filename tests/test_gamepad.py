"""The gamepad: evdev records, the layout's sticks and buttons, the device
read without blocking, and the robot driven by recorded events."""

import os

import numpy as np
import pytest

from cheetah3.gait.gait_table import gait_by_name
from cheetah3.hardware.gamepad import (
    ABS_RX,
    ABS_X,
    ABS_Y,
    BTN_EAST,
    BTN_MODE,
    BTN_SELECT,
    BTN_START,
    BTN_TL,
    EV_ABS,
    EV_KEY,
    EvdevGamepad,
    GamepadEvent,
    GamepadLayout,
    GamepadReader,
    RecordedGamepad,
    decode_events,
)
from cheetah3.hardware.gamepad_command import GamepadCommandSource
from cheetah3.operator_mode import OperatorMode
from cheetah3.robot.robot_state import LINEAR_VELOCITY
from cheetah3.signals import GaitTimingVector


def key(t, code, down=True):
    return GamepadEvent(t, EV_KEY, code, 1 if down else 0)


def axis(t, code, value):
    return GamepadEvent(t, EV_ABS, code, value)


def test_events_survive_the_kernels_record_layout():
    events = [key(1.25, BTN_TL), axis(1.5, ABS_Y, -32768), key(2.0, BTN_TL, down=False)]
    data = b"".join(event.pack() for event in events)
    assert len(data) == 3 * 24
    decoded = decode_events(data + b"\x00" * 5)  # a partial record is left alone
    assert [(e.type, e.code, e.value) for e in decoded] == [(e.type, e.code, e.value) for e in events]
    assert [e.time for e in decoded] == pytest.approx([1.25, 1.5, 2.0])


def test_sticks_are_scaled_past_their_dead_zone_and_presses_are_counted_once():
    reader = GamepadReader(GamepadLayout(dead_zone=0.1))
    reader.apply(axis(0.0, ABS_Y, -32768))
    reader.apply(axis(0.0, ABS_X, 1000))  # inside the dead zone
    assert reader.state.axes[ABS_Y] == pytest.approx(-1.0, abs=1e-4)
    assert reader.state.axes[ABS_X] == 0.0
    reader.apply(axis(0.0, ABS_RX, 16384))
    assert reader.state.axes[ABS_RX] == pytest.approx((0.5 - 0.1) / 0.9, abs=1e-3)
    for _ in range(3):  # held: autorepeat reports it again
        reader.apply(key(0.0, BTN_EAST))
    assert reader.state.take_presses() == [BTN_EAST] and BTN_EAST in reader.state.held
    reader.apply(key(0.0, BTN_EAST, down=False))
    assert reader.state.take_presses() == [] and BTN_EAST not in reader.state.held


def test_the_event_device_is_read_without_blocking(tmp_path):
    path = tmp_path / "event0"
    os.mkfifo(path)
    pad = EvdevGamepad(str(path))  # opened non-blocking: no writer needed yet
    writer = os.open(path, os.O_WRONLY)
    try:
        assert pad.poll(0.0).held == set()
        record = key(0.0, BTN_TL).pack() + axis(0.0, ABS_Y, -16384).pack()
        os.write(writer, record[:30])  # a record cut across two reads
        state = pad.poll(0.1)
        assert BTN_TL in state.held and ABS_Y not in state.axes
        os.write(writer, record[30:])
        assert pad.poll(0.2).axes[ABS_Y] < -0.4
    finally:
        os.close(writer)
        pad.close()


def test_a_gamepad_that_cannot_be_opened_is_one_clear_error(tmp_path):
    with pytest.raises(OSError, match=f"gamepad: cannot open {tmp_path}/missing: No such file"):
        EvdevGamepad(str(tmp_path / "missing"))


def test_the_buttons_walk_the_operator_modes():
    source = GamepadCommandSource(RecordedGamepad([]), 0.45, initial_mode=OperatorMode.PASSIVE)
    mode = OperatorMode.PASSIVE
    sequence = []
    for button in (BTN_START, BTN_START, BTN_START, BTN_SELECT, BTN_START, BTN_MODE, BTN_START):
        mode = source._mode_after(mode, button)
        sequence.append(mode)
    assert sequence == [
        OperatorMode.STAND_UP,
        OperatorMode.LOCOMOTION,
        OperatorMode.LOCOMOTION,
        OperatorMode.LIE_DOWN,
        OperatorMode.STAND_UP,
        OperatorMode.DAMPED_STOP,
        OperatorMode.DAMPED_STOP,
    ]


@pytest.mark.closed_loop
def test_recorded_events_drive_the_robot_and_the_deadman_stops_it():
    """In simulation, on the estimator: the dead-man held, B for the trot,
    the left stick half forward, then the dead-man let go."""
    from cheetah3.diagrams import SCENARIOS_DIR
    from cheetah3.diagrams.runner import build_diagram, run_diagram
    from cheetah3.diagrams.scenario import load_scenario

    events = [
        axis(1.4, ABS_Y, -16384),  # the stick alone does nothing without the dead-man
        key(1.5, BTN_EAST),  # nor a gait button
        key(1.8, BTN_EAST, down=False),
        axis(1.9, ABS_Y, 0),
        key(2.0, BTN_TL),
        key(2.2, BTN_EAST),
        key(2.3, BTN_EAST, down=False),
        axis(3.0, ABS_Y, -16384),
        key(6.0, BTN_TL, down=False),
    ]
    scenario = load_scenario(SCENARIOS_DIR / "trot.yaml")
    scenario.duration = 7.5
    pad = RecordedGamepad(events)
    operator = GamepadCommandSource(pad, scenario.nominal_body_height, scenario.command_limits)
    run = run_diagram(build_diagram(scenario, operator=operator))
    assert not run.fell
    times, velocities = run.times, run.robot_states[:, LINEAR_VELOCITY]
    trot = gait_by_name("trot")
    # the gait clock's timing in force: the trot's duty factors once it runs
    duty_factors = run.signals["gait_timing"][:, GaitTimingVector.slice("duty_factors")]
    trotting = np.all(duty_factors == trot.duty_factors, axis=1)
    assert not np.any(trotting[times < 2.1]) and np.all(trotting[times > 3.0])
    expected = (0.5 - 0.08) / 0.92 * GamepadLayout().max_vx
    assert np.abs(velocities[(times > 1.0) & (times < 2.0), 0]).max() < 0.1
    assert velocities[(times > 4.5) & (times < 6.0), 0].mean() == pytest.approx(expected, rel=0.15)
    assert np.abs(velocities[times > 7.0, 0]).mean() < 0.1
