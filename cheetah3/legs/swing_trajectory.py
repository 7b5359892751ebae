"""The swing-foot trajectory: a cubic blend 3 s^2 - 2 s^3 from lift-off to
touchdown in x and y, and in z two such blends, up to the apex height at
mid-swing and down to the target. Zero velocity at both ends."""

from __future__ import annotations

import numpy as np


def _blend(s: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """b(s) = 3 s^2 - 2 s^3 and its first two derivatives."""
    return 3 * s**2 - 2 * s**3, 6 * s * (1 - s), 6 - 12 * s


def swing_trajectory(
    start: np.ndarray, target: np.ndarray, height: float | np.ndarray, phase: np.ndarray, duration: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Position, velocity and acceleration (each (n, 3)) of n swing feet.

    Args:
      start, target: (n, 3) lift-off and touchdown points (m).
      height: apex height above the higher of the two end points (m).
      phase: (n,) progress through the swing in [0, 1].
      duration: (n,) swing duration (s).
    """
    start, target = np.atleast_2d(start), np.atleast_2d(target)
    phase = np.minimum(np.maximum(np.asarray(phase, dtype=float), 0.0), 1.0)
    duration = np.maximum(np.asarray(duration, dtype=float), 1e-6)
    b, db, ddb = _blend(phase)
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
