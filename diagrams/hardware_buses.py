"""The hardware a scenario's `hardware` section names: the motor layout
(which CAN channel and motor id drives each joint, with its direction, offset
and transmission) and the python-can buses it opens. The hardware station
(diagrams.hardware_station) is built from them.
"""

from cheetah3.diagrams.scenario import Scenario
from cheetah3.hardware.motor_layout import MotorAssignment, MotorLayout
from cheetah3.hardware.motor_protocol import CHEETAH3_RANGES, MINI_CHEETAH_RANGES
from cheetah3.robot.robot_description import LEG_NAMES, NUM_JOINTS

RANGES = {"cheetah3": CHEETAH3_RANGES, "mini_cheetah": MINI_CHEETAH_RANGES}


def motor_layout(scenario: Scenario) -> MotorLayout:
    settings = scenario.hardware
    ranges = RANGES[settings.ranges]
    channels = settings.channels or [f"{settings.channel_prefix}_{leg}" for leg in LEG_NAMES]
    directions = settings.directions or [1.0] * NUM_JOINTS
    offsets = settings.offsets or [0.0] * NUM_JOINTS
    motors = [
        MotorAssignment(
            channels[leg],
            joint + 1,
            3 * leg + joint,
            direction=float(directions[3 * leg + joint]),
            offset=float(offsets[3 * leg + joint]),
            ranges=ranges,
            transmission=float(settings.transmissions[joint]),
        )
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
    import can  # python-can: imported where a bus is opened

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
