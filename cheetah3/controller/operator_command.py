"""OperatorCommandSource: the operator's commands from a time schedule."""

import bisect
import dataclasses

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import Diagram, DiagramBuilder, LeafSystem
from pydrake.systems.primitives import TrajectorySource
from pydrake.trajectories import PiecewisePolynomial

from cheetah3.config_fields import setting
from cheetah3.gait.gait_table import GAITS, GaitTable, gait_by_name
from cheetah3.operator_mode import OperatorMode, mode_by_name
from cheetah3.witness_functions import WithoutWitnessFunctions

# commands beyond these are beyond what the model can do in any gait (the
# envelope's fastest: 6 m/s gallop with fast legs; 200 deg/s trot turns)
MAX_SPEED = 8.0  # m/s
MAX_YAW_RATE = 6.0  # rad/s
OPERATOR_MODE_NAMES = tuple(mode.value for mode in OperatorMode)


@dataclasses.dataclass
class CommandSegment:
    """From `time` (s) on, walk with `gait` at (vx, vy) in the body heading
    frame (m/s), turn at `yaw_rate` (rad/s), and hold the body origin
    `body_height` (m) above the ground; None holds the gait table's body
    height, or the robot's nominal one where the table names none (the
    range a body height may lie in is the robot's: the scenario checks it).
    Speeds beyond MAX_SPEED and MAX_YAW_RATE are beyond any gait's reach.
    mode: the operator mode asked for (OPERATOR_MODE_NAMES), None for none."""

    time: float = setting(0.0, unit="s")
    gait: str = "stand"  # one of the robot's gait tables (the scenario checks it)
    vx: float = setting(0.0, unit="m/s", minimum=-MAX_SPEED, maximum=MAX_SPEED)
    vy: float = setting(0.0, unit="m/s", minimum=-MAX_SPEED, maximum=MAX_SPEED)
    yaw_rate: float = setting(0.0, unit="rad/s", minimum=-MAX_YAW_RATE, maximum=MAX_YAW_RATE)
    body_height: float | None = setting(None, unit="m", above=0.0)
    mode: str | None = setting(None, choices=OPERATOR_MODE_NAMES, noun="operator mode")

    def commanded_body_height(self, nominal_body_height: float, gaits: dict[str, GaitTable] = GAITS) -> float:
        """The body height this segment holds (m) on a robot that stands at
        `nominal_body_height`, with the gait tables `gaits` (the robot's)."""
        if self.body_height is not None:
            return self.body_height
        gait_height = gait_by_name(self.gait, gaits).body_height
        return nominal_body_height if gait_height is None else gait_height


@dataclasses.dataclass
class CommandRateLimits:
    """How fast a new command is reached: linear acceleration (m/s^2), yaw
    acceleration (rad/s^2) and height rate (m/s)."""

    acceleration: float = setting(2.0, unit="m/s^2", above=0.0)
    yaw_acceleration: float = setting(4.0, unit="rad/s^2", above=0.0)
    height_rate: float = setting(0.2, unit="m/s", above=0.0)


def command_profile(
    schedule: list[CommandSegment],
    limits: CommandRateLimits,
    initial_body_height: float,
    nominal_body_height: float,
    gaits: dict[str, GaitTable] = GAITS,
) -> tuple[np.ndarray, np.ndarray]:
    """Breakpoint times (m,) and values (m, 4) of the rate-limited command
    (vx, vy, yaw_rate, body_height), linear between breakpoints.

    Each segment's values are approached from the previous ones at the rate
    limits, starting at the segment's time; the body starts at rest at
    `initial_body_height` (segments that name no height hold
    `nominal_body_height`, the robot's)."""
    rates = np.array([limits.acceleration, limits.acceleration, limits.yaw_acceleration, limits.height_rate])
    value = np.array([0.0, 0.0, 0.0, initial_body_height])
    times, values = [0.0], [value.copy()]
    for index, segment in enumerate(schedule):
        target = np.array(
            [segment.vx, segment.vy, segment.yaw_rate, segment.commanded_body_height(nominal_body_height, gaits)]
        )
        start = max(segment.time, times[-1])
        end_of_segment = schedule[index + 1].time if index + 1 < len(schedule) else np.inf
        ramp = float(np.max(np.abs(target - value) / rates))
        if start > times[-1]:
            times.append(start)
            values.append(value.copy())
        reach = min(start + ramp, end_of_segment)
        fraction = 1.0 if ramp == 0 else (reach - start) / ramp
        value = value + (target - value) * fraction
        if reach > times[-1]:
            times.append(reach)
            values.append(value.copy())
        else:
            values[-1] = value.copy()
    return np.array(times), np.array(values)


def scheduled_modes(schedule: list[CommandSegment]) -> list[OperatorMode]:
    """The operator mode of each segment: its own, else the previous one's;
    locomotion before any segment names one."""
    modes, mode = [], OperatorMode.LOCOMOTION
    for segment in schedule:
        if segment.mode is not None:
            mode = mode_by_name(segment.mode)
        modes.append(mode)
    return modes


class ScheduledChoices(WithoutWitnessFunctions, LeafSystem):
    """The gait and the operator mode of the schedule's segment in force, as
    abstract values.

    Output ports:
      gait_index (abstract int): index in the schedule's gaits.
      mode_request (abstract OperatorMode).
    """

    def __init__(self, segment_times: list[float], gait_indices: list[int], modes: list[OperatorMode]):
        super().__init__()
        # the last of the segments that share a time is the one in force
        self._times = list(segment_times)
        self._gait_indices, self._modes = list(gait_indices), list(modes)
        self.DeclareAbstractOutputPort(
            "gait_index", lambda: AbstractValue.Make(0), self._calc_gait_index, {self.time_ticket()}
        )
        self.DeclareAbstractOutputPort(
            "mode_request", lambda: AbstractValue.Make(OperatorMode.LOCOMOTION), self._calc_mode, {self.time_ticket()}
        )

    def _segment(self, context) -> int:
        return max(bisect.bisect_right(self._times, context.get_time()) - 1, 0)

    def _calc_gait_index(self, context, output):
        output.set_value(self._gait_indices[self._segment(context)])

    def _calc_mode(self, context, output):
        output.set_value(self._modes[self._segment(context)])


class OperatorCommandSource(Diagram):
    """The operator: a schedule of command segments, played back in time:
    the piecewise-linear command by Drake's TrajectorySource (no Python runs
    when it is read), the gait and mode of each segment by ScheduledChoices.

    Output ports:
      command (OperatorCommandVector): rate-limited between segments.
      gait_index (abstract int): index of the current segment's gait in
        `gaits`, the gait tables this schedule uses (in order of first use).
      mode_request (abstract OperatorMode): the mode asked for.
    """

    def __init__(
        self,
        schedule: list[CommandSegment],
        nominal_body_height: float,
        limits: CommandRateLimits | None = None,
        initial_body_height: float | None = None,
        gaits: dict[str, GaitTable] = GAITS,
    ):
        """`gaits`: the robot's gait tables by name (default: the Cheetah 3's)."""
        super().__init__()
        if not schedule:
            raise ValueError("commands: the schedule needs at least one segment")
        times = [segment.time for segment in schedule]
        if any(later < earlier for earlier, later in zip(times, times[1:])):
            raise ValueError(f"commands: segment times must be in increasing order, got {times}")
        names = list(dict.fromkeys(segment.gait for segment in schedule))
        self.gaits: list[GaitTable] = [gait_by_name(name, gaits) for name in names]
        first = schedule[0].commanded_body_height(nominal_body_height, gaits)
        height = first if initial_body_height is None else initial_body_height
        profile_times, profile_values = command_profile(
            schedule, limits or CommandRateLimits(), height, nominal_body_height, gaits
        )
        builder = DiagramBuilder()
        command = builder.AddNamedSystem(
            "command", TrajectorySource(_command_trajectory(profile_times, profile_values))
        )
        choices = builder.AddNamedSystem(
            "choices",
            ScheduledChoices(times, [names.index(segment.gait) for segment in schedule], scheduled_modes(schedule)),
        )
        builder.ExportOutput(command.get_output_port(), "command")
        builder.ExportOutput(choices.GetOutputPort("gait_index"), "gait_index")
        builder.ExportOutput(choices.GetOutputPort("mode_request"), "mode_request")
        builder.BuildInto(self)


def _command_trajectory(times: np.ndarray, values: np.ndarray) -> PiecewisePolynomial:
    if len(times) == 1:  # one breakpoint: the command holds
        times, values = np.array([times[0], times[0] + 1.0]), np.vstack([values, values])
    return PiecewisePolynomial.FirstOrderHold(times, values.T)
