"""The swing-foot trajectory: a cubic blend 3 s^2 - 2 s^3 from lift-off to
touchdown in x and y, done within the first `horizontal_fraction` of the
swing, and in z two such blends, up to the apex height at mid-swing and down
to the target. Zero velocity at both ends: the foot lands at rest on the
ground, and with a horizontal fraction under 1 it comes down over its
foothold instead of striking the ground still moving forward when it lags
its height (a 3 m/s gallop, hips at their speed limit, bounced feet off the
ground that way and missed whole stances)."""

from __future__ import annotations

import numpy as np


def _blend(s: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """b(s) = 3 s^2 - 2 s^3 and its first two derivatives."""
    return 3 * s**2 - 2 * s**3, 6 * s * (1 - s), 6 - 12 * s


def swing_trajectory(
    start: np.ndarray,
    target: np.ndarray,
    height: float | np.ndarray,
    phase: np.ndarray,
    duration: np.ndarray,
    horizontal_fraction: float = 1.0,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Position, velocity and acceleration (each (n, 3)) of n swing feet.

    Args:
      start, target: (n, 3) lift-off and touchdown points (m).
      height: apex height above the higher of the two end points (m).
      phase: (n,) progress through the swing in [0, 1].
      duration: (n,) swing duration (s).
      horizontal_fraction: the part of the swing, in (0, 1], in which x and
        y reach the target.
    """
    start, target = np.atleast_2d(start), np.atleast_2d(target)
    phase = np.minimum(np.maximum(np.asarray(phase, dtype=float), 0.0), 1.0)
    duration = np.maximum(np.asarray(duration, dtype=float), 1e-6)
    moving = phase < horizontal_fraction
    b, db, ddb = _blend(np.minimum(phase / horizontal_fraction, 1.0))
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
