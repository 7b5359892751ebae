"""OperatorCommandSource: the operator's commands from a time schedule."""

import bisect
import dataclasses

import numpy as np
from pydrake.systems.framework import Diagram, DiagramBuilder
from pydrake.systems.primitives import TrajectorySource
from pydrake.trajectories import PiecewisePolynomial

from cheetah3.gait.gait_table import GAITS, GaitTable, gait_by_name
from cheetah3.hardware.operator_modes import MODES, OperatorMode, mode_by_name


@dataclasses.dataclass
class CommandSegment:
    """From `time` (s) on, walk with `gait` at (vx, vy) in the body heading
    frame (m/s), turn at `yaw_rate` (rad/s), and hold the body origin
    `body_height` (m) above the ground; None holds the gait table's body
    height, or the robot's nominal one where the table names none."""

    time: float = 0.0
    gait: str = "stand"
    vx: float = 0.0
    vy: float = 0.0
    yaw_rate: float = 0.0
    body_height: float | None = None
    mode: str | None = None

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

    acceleration: float = 2.0
    yaw_acceleration: float = 4.0
    height_rate: float = 0.2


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


class OperatorCommandSource(Diagram):
    """The operator: a schedule of command segments, played back in time by
    two of Drake's TrajectorySources (piecewise linear command, piecewise
    constant gait), so that no Python runs when they are read.

    Output ports:
      command (4): vx, vy (m/s, body heading frame), yaw_rate (rad/s),
        body_height (m); rate-limited between segments.
      gait_index (1): index of the current segment's gait in `gaits`, the
        gait tables this schedule uses (in order of first use).
      mode_request (1): index in operator_modes.MODES of the mode asked for.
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
        self._segment_time_list = times
        self._segment_gait_indices = [names.index(segment.gait) for segment in schedule]
        self.modes = scheduled_modes(schedule)
        first = schedule[0].commanded_body_height(nominal_body_height, gaits)
        height = first if initial_body_height is None else initial_body_height
        self._profile_times, self._profile_values = command_profile(
            schedule, limits or CommandRateLimits(), height, nominal_body_height, gaits
        )
        self._profile_time_list = self._profile_times.tolist()
        builder = DiagramBuilder()
        command = builder.AddNamedSystem("command", TrajectorySource(self._command_trajectory()))
        gait = builder.AddNamedSystem("gait_index", TrajectorySource(self._step_trajectory(self._segment_gait_indices)))
        mode_indices = [MODES.index(mode) for mode in self.modes]
        mode = builder.AddNamedSystem("mode_request", TrajectorySource(self._step_trajectory(mode_indices)))
        builder.ExportOutput(command.get_output_port(), "command")
        builder.ExportOutput(gait.get_output_port(), "gait_index")
        builder.ExportOutput(mode.get_output_port(), "mode_request")
        builder.BuildInto(self)

    def _command_trajectory(self) -> PiecewisePolynomial:
        times, values = self._profile_times, self._profile_values
        if len(times) == 1:  # one breakpoint: the command holds
            times, values = np.array([times[0], times[0] + 1.0]), np.vstack([values, values])
        return PiecewisePolynomial.FirstOrderHold(times, values.T)

    def _step_trajectory(self, segment_values: list[int]) -> PiecewisePolynomial:
        """The segments' values (gait or mode indices), piecewise constant."""
        # the last of the segments that share a time is the one in force
        starts: dict[float, int] = {}
        for time, index in zip(self._segment_time_list, segment_values):
            starts[time] = index
        times = np.array(sorted(starts))
        indices = np.array([[float(starts[t]) for t in times]])
        times, indices = np.append(times, times[-1] + 1.0), np.append(indices, indices[:, -1:], axis=1)
        return PiecewisePolynomial.ZeroOrderHold(times, indices)

    def command_at(self, t: float) -> np.ndarray:
        """The (vx, vy, yaw_rate, body_height) command at time t."""
        times, values = self._profile_times, self._profile_values
        i = bisect.bisect_right(self._profile_time_list, t)
        if i == 0:
            return values[0].copy()
        if i == len(times):
            return values[-1].copy()
        fraction = (t - times[i - 1]) / (times[i] - times[i - 1])
        return values[i - 1] + fraction * (values[i] - values[i - 1])

    def gait_index_at(self, t: float) -> int:
        """Index in `gaits` of the gait of the segment active at time t."""
        segment = max(bisect.bisect_right(self._segment_time_list, t) - 1, 0)
        return self._segment_gait_indices[segment]

    def gait_at(self, t: float) -> GaitTable:
        """The gait table of the segment active at time t."""
        return self.gaits[self.gait_index_at(t)]
