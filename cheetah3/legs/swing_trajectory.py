"""The swing-foot trajectory. In x and y the foot moves from lift-off to
touchdown on a trapezoidal speed profile within the first
`horizontal_fraction` of the swing: its speed ramps up at a constant
acceleration for the first `ramp_fraction` of that time, holds, and ramps
down over the last `ramp_fraction`. In z two cubic blends 3 s^2 - 2 s^3 take
it up to the apex height at mid-swing and down to the target. Zero velocity
at both ends: the foot lands at rest on the ground, and with a horizontal
fraction under 1 it comes down over its foothold instead of striking the
ground still moving forward when it lags its height (a 3 m/s gallop, hips
at their speed limit, bounced feet off the ground that way and missed whole
stances).

For a travel D in a time T, the ramp fraction r gives a peak speed
D / ((1 - r) T) and a peak acceleration D / (r (1 - r) T^2): with r = 0.25,
1.33 D / T and 5.3 D / T^2, against 1.5 D / T and 6 D / T^2 for a cubic
blend. The peak speed is what the hips must reach in a fast gallop: with
30 rad/s legs at 5 m/s (and 45 rad/s swing gains) they peaked at
29-30 rad/s on the cubic blend and 21 rad/s on the trapezoid (r = 0.25)."""

from __future__ import annotations

import numpy as np

from cheetah3.controller_config import SwingConfig


def _blend(s: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """b(s) = 3 s^2 - 2 s^3 and its first two derivatives."""
    return 3 * s**2 - 2 * s**3, 6 * s * (1 - s), 6 - 12 * s


def _trapezoid(s: np.ndarray, ramp_fraction: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Travel b(s) from 0 to 1 on a trapezoidal speed profile that ramps up
    over [0, r] and down over [1 - r, 1] (r = ramp_fraction in (0, 0.5]),
    and its first two derivatives: the cruise line peak (s - r / 2) less
    what the two ramps, each parabolic, take off it."""
    r = ramp_fraction
    peak = 1.0 / (1.0 - r)
    early = np.maximum(r - s, 0.0) / r  # 1 -> 0 over the ramp up, 0 after
    late = np.maximum(s - (1.0 - r), 0.0) / r  # 0 -> 1 over the ramp down
    b = peak * (s - r / 2 + r * (early**2 - late**2) / 2)
    db = peak * (1.0 - early - late)
    ddb = peak / r * ((early > 0).astype(float) - (late > 0))
    return b, db, ddb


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
    start, target = np.atleast_2d(start), np.atleast_2d(target)
    phase = np.minimum(np.maximum(np.asarray(phase, dtype=float), 0.0), 1.0)
    duration = np.maximum(np.asarray(duration, dtype=float), 1e-6)
    moving = phase < horizontal_fraction
    b, db, ddb = _trapezoid(np.minimum(phase / horizontal_fraction, 1.0), ramp_fraction)
    db = np.where(moving, db / horizontal_fraction, 0.0)
    ddb = np.where(moving, ddb / horizontal_fraction**2, 0.0)
    delta = target - start
    position = start + delta * b[:, None]
    velocity = delta * (db / duration)[:, None]
    acceleration = delta * (ddb / duration**2)[:, None]

    apex = np.maximum(start[:, 2], target[:, 2]) + height
    rising = phase < 0.5
    s = np.where(rising, 2 * phase, 2 * phase - 1)
    bz, dbz, ddbz = _blend(s)
    z_from = np.where(rising, start[:, 2], apex)
    z_to = np.where(rising, apex, target[:, 2])
    position[:, 2] = z_from + (z_to - z_from) * bz
    velocity[:, 2] = (z_to - z_from) * dbz * 2 / duration
    acceleration[:, 2] = (z_to - z_from) * ddbz * 4 / duration**2
    return position, velocity, acceleration
