"""The swing-foot trajectory, computed by the compiled core
(cheetah3._core.swing_trajectory; the per-tick LegController calls it there).

In x and y the foot moves from lift-off to touchdown on a trapezoidal speed
profile within the first `horizontal_fraction` of the swing: its speed ramps
up at a constant acceleration for the first `ramp_fraction` of that time,
holds, and ramps down over the last `ramp_fraction`. In z two cubic blends
3 s^2 - 2 s^3 take it up to the apex height at mid-swing and down to the
target. Zero velocity at both ends: the foot lands at rest on the ground, and
with a horizontal fraction under 1 it comes down over its foothold instead of
striking the ground still moving forward when it lags its height (a 3 m/s
gallop, hips at their speed limit, bounced feet off the ground that way and
missed whole stances).

For a travel D in a time T, the ramp fraction r gives a peak speed
D / ((1 - r) T) and a peak acceleration D / (r (1 - r) T^2): with r = 0.25,
1.33 D / T and 5.3 D / T^2, against 1.5 D / T and 6 D / T^2 for a cubic
blend. The peak speed is what the hips must reach in a fast gallop: with
30 rad/s legs at 5 m/s (and 45 rad/s swing gains) they peaked at
29-30 rad/s on the cubic blend and 21 rad/s on the trapezoid (r = 0.25)."""

from __future__ import annotations

import numpy as np

from cheetah3 import _core
from cheetah3.controller_config import SwingConfig


def swing_trajectory(
    start: np.ndarray,
    target: np.ndarray,
    height: float | np.ndarray,
    phase: np.ndarray,
    duration: np.ndarray,
    horizontal_fraction: float | np.ndarray = 1.0,
    ramp_fraction: float = SwingConfig.horizontal_ramp_fraction,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Position, velocity and acceleration (each (n, 3)) of n swing feet.

    Args:
      start, target: (n, 3) lift-off and touchdown points (m).
      height: apex height above the higher of the two end points (m).
      phase: (n,) progress through the swing in [0, 1].
      duration: (n,) swing duration (s).
      horizontal_fraction: the part of the swing, in (0, 1], in which x and
        y reach the target (one value, or one per foot).
      ramp_fraction: the part of that time, in (0, 0.5], over which the
        horizontal speed ramps up, and again down at the end.
    """
    start, target = np.atleast_2d(start).astype(float), np.atleast_2d(target).astype(float)
    n = len(start)
    columns = [
        np.broadcast_to(np.asarray(v, dtype=float), (n,)) for v in (height, phase, duration, horizontal_fraction)
    ]
    rows = np.array(
        [
            _core.swing_trajectory(start[i], target[i], h, p, d, f, ramp_fraction)
            for i, (h, p, d, f) in enumerate(zip(*columns))
        ]
    )
    return rows[:, 0], rows[:, 1], rows[:, 2]
