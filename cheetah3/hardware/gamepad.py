"""A gamepad on Linux's evdev interface (/dev/input/eventN), read without
blocking, and the operator's layout of its sticks and buttons.

The layout is the usual one of the Xbox pad and of Logitech's F310 / F710 in
their X mode (the kernel's xpad and evdev codes):

  left stick      forward / sideways speed (vx, vy)
  right stick     yaw rate (left stick left and right stick left: +vy, +yaw)
  LB (held)       the dead-man: with it released the commanded speeds are zero
  A B X Y         gaits: stand, trot, bound, gallop
  START           stand up (from lying) or, once up, walk (locomotion)
  BACK            lie down
  the guide button   the damped stop

Each event is the kernel's struct input_event (24 bytes on 64-bit Linux:
time as two longs, type u16, code u16, value s32). The axes' ranges come from
the device (EVIOCGABS) where it answers, else from the layout's defaults.
A device that goes away (unplugged, out of range) reads as released: the
dead-man is let go, with one log line.
"""

from __future__ import annotations

import dataclasses
import errno
import fcntl
import logging
import os
import struct

import numpy as np

LOGGER = logging.getLogger("cheetah3.gamepad")

EVENT = struct.Struct("llHHi")  # struct input_event
EV_KEY, EV_ABS = 0x01, 0x03
ABS_X, ABS_Y, ABS_RX, ABS_RY = 0x00, 0x01, 0x03, 0x04
BTN_SOUTH, BTN_EAST, BTN_NORTH, BTN_WEST = 0x130, 0x131, 0x133, 0x134  # A, B, X, Y
BTN_TL, BTN_TR, BTN_SELECT, BTN_START, BTN_MODE = 0x136, 0x137, 0x13A, 0x13B, 0x13C
_ABSINFO = struct.Struct("6i")  # struct input_absinfo: value, minimum, maximum, fuzz, flat, resolution


def _eviocgabs(axis: int) -> int:
    """The ioctl request EVIOCGABS(axis): _IOR('E', 0x40 + axis, struct input_absinfo)."""
    return (2 << 30) | (_ABSINFO.size << 16) | (ord("E") << 8) | (0x40 + axis)


@dataclasses.dataclass
class GamepadLayout:
    """Which axis and button does what (evdev codes), the speeds a full
    stick asks for, the stick's dead zone (fraction of its travel), and the
    axis range assumed where the device does not say."""

    forward_axis: int = ABS_Y  # up is negative
    sideways_axis: int = ABS_X  # left is negative
    yaw_axis: int = ABS_RX  # left is negative
    deadman_button: int = BTN_TL
    gait_buttons: dict[int, str] = dataclasses.field(
        default_factory=lambda: {BTN_SOUTH: "stand", BTN_EAST: "trot", BTN_NORTH: "bound", BTN_WEST: "gallop"}
    )
    stand_up_button: int = BTN_START
    lie_down_button: int = BTN_SELECT
    damped_stop_button: int = BTN_MODE
    max_vx: float = 1.5  # m/s
    max_vy: float = 0.5  # m/s
    max_yaw_rate: float = 1.5  # rad/s
    dead_zone: float = 0.08
    axis_range: tuple[int, int] = (-32768, 32767)


@dataclasses.dataclass
class GamepadEvent:
    """One evdev event: time (s), type, code, value."""

    time: float
    type: int
    code: int
    value: int

    def pack(self) -> bytes:
        seconds = int(self.time)
        return EVENT.pack(seconds, int(round((self.time - seconds) * 1e6)), self.type, self.code, self.value)


@dataclasses.dataclass
class GamepadState:
    """The pad as the events have left it: each axis in [-1, 1] (after the
    dead zone), the buttons held, and the buttons pressed since the last
    `take_presses()`."""

    axes: dict[int, float] = dataclasses.field(default_factory=dict)
    held: set[int] = dataclasses.field(default_factory=set)
    pressed: list[int] = dataclasses.field(default_factory=list)

    def take_presses(self) -> list[int]:
        presses, self.pressed = self.pressed, []
        return presses


class GamepadReader:
    """Applies events to a GamepadState. `ranges` (axis -> (min, max)) from
    the device, where known."""

    def __init__(self, layout: GamepadLayout, ranges: dict[int, tuple[int, int]] | None = None):
        self.layout = layout
        self.state = GamepadState()
        self._ranges = dict(ranges or {})

    def apply(self, event: GamepadEvent) -> None:
        if event.type == EV_ABS:
            low, high = self._ranges.get(event.code, self.layout.axis_range)
            middle, half = (high + low) / 2.0, (high - low) / 2.0
            value = float(np.clip((event.value - middle) / half, -1.0, 1.0)) if half > 0 else 0.0
            zone = self.layout.dead_zone
            value = 0.0 if abs(value) < zone else np.sign(value) * (abs(value) - zone) / (1.0 - zone)
            self.state.axes[event.code] = value
        elif event.type == EV_KEY:
            if event.value:
                if event.code not in self.state.held:
                    self.state.pressed.append(event.code)
                self.state.held.add(event.code)
            else:
                self.state.held.discard(event.code)

    def release_all(self) -> None:
        """What a pad that went away reads as: nothing held, sticks centred."""
        self.state = GamepadState()


def decode_events(data: bytes) -> list[GamepadEvent]:
    """The events in whole struct input_event records of `data`."""
    events = []
    for offset in range(0, len(data) - len(data) % EVENT.size, EVENT.size):
        seconds, microseconds, kind, code, value = EVENT.unpack_from(data, offset)
        events.append(GamepadEvent(seconds + microseconds * 1e-6, kind, code, value))
    return events


class EvdevGamepad:
    """A gamepad's event device, read without blocking: `poll(now)` applies
    every event waiting and returns the reader's state."""

    def __init__(self, path: str, layout: GamepadLayout | None = None):
        self.path = path
        layout = GamepadLayout() if layout is None else layout
        try:
            self._descriptor = os.open(path, os.O_RDONLY | os.O_NONBLOCK)
        except OSError as error:
            raise OSError(f"gamepad: cannot open {path}: {error.strerror}") from error
        ranges = {}
        for axis in (layout.forward_axis, layout.sideways_axis, layout.yaw_axis):
            buffer = bytearray(_ABSINFO.size)
            try:
                fcntl.ioctl(self._descriptor, _eviocgabs(axis), buffer)
                _, low, high, *_ = _ABSINFO.unpack(buffer)
                ranges[axis] = (low, high)
            except OSError:
                pass  # not an evdev device that answers (a pipe in tests): the layout's range
        self.reader = GamepadReader(layout, ranges)
        self._partial = b""
        self.lost = False

    def poll(self, now: float) -> GamepadState:
        if self.lost:
            return self.reader.state
        while True:
            try:
                data = os.read(self._descriptor, 64 * EVENT.size)
            except BlockingIOError:
                break
            except OSError as error:
                if error.errno in (errno.ENODEV, errno.EIO):
                    self._lose(f"{error.strerror}")
                    break
                raise
            if not data:  # the writer closed (a pipe): nothing more will come
                break
            data = self._partial + data
            whole = len(data) - len(data) % EVENT.size
            self._partial = data[whole:]
            for event in decode_events(data[:whole]):
                self.reader.apply(event)
        return self.reader.state

    def _lose(self, reason: str) -> None:
        self.lost = True
        self.reader.release_all()
        LOGGER.error("gamepad %s lost (%s): the dead-man is released", self.path, reason)

    def close(self) -> None:
        os.close(self._descriptor)


class RecordedGamepad:
    """Recorded events played back by time (the events' own times, s from
    the run's start): `poll(now)` applies those up to `now`."""

    def __init__(self, events: list[GamepadEvent], layout: GamepadLayout | None = None):
        self.reader = GamepadReader(GamepadLayout() if layout is None else layout)
        self._events = sorted(events, key=lambda event: event.time)
        self._next = 0

    def poll(self, now: float) -> GamepadState:
        while self._next < len(self._events) and self._events[self._next].time <= now + 1e-9:
            self.reader.apply(self._events[self._next])
            self._next += 1
        return self.reader.state


__all__ = [
    "GamepadLayout",
    "GamepadEvent",
    "GamepadState",
    "GamepadReader",
    "EvdevGamepad",
    "RecordedGamepad",
    "decode_events",
]
