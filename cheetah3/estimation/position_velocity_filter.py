"""The linear Kalman filter for body position and velocity of the MIT
reference implementation (MIT Cheetah-Software's
`LinearKFPositionVelocityEstimator`), without
its flat-ground pseudo-measurement, so that feet may stand on steps.

State (18, FilterStateVector of cheetah3.signals.layouts, as in the core):
body position p, body velocity v (world), and the four foot positions
(world). Process: p += v dt, v += a dt with a the IMU acceleration
in world coordinates (gravity removed); feet constant. Measurements per leg
(from leg kinematics and the IMU's orientation): p - p_foot = -R p_rel, and
v = -(omega x R p_rel + R J qdot) for a foot that does not move. A foot's
measurements are trusted according to its contact phase: in swing, or near
touchdown and lift-off, its process and velocity noises grow by
(1 + suspicion (1 - trust)) and its velocity measurement blends towards the
current estimate. A stance foot whose kinematic velocity disagrees with the
other stance feet by more than about slip_speed is slipping (off a stair
edge, on debris) and loses its trust the same way.

The filter is computed by the compiled core (cheetah3._core); the state
estimator calls it there each tick, this module is its Python face.
"""

import numpy as np

from cheetah3 import _core
from cheetah3.core_structs import core_struct
from cheetah3.estimation.estimation_config import FilterNoise
from cheetah3.signals import FilterStateVector
from cheetah3.signals.layouts import FILTER_STATE

NUM_FEET = 4
STATE_SIZE = FILTER_STATE.size()


def contact_trust(contact: np.ndarray, phase: np.ndarray, window: float) -> np.ndarray:
    """(4,) trust in each foot's kinematics: 0 in swing, rising over the
    first `window` of stance and falling over the last, 1 in between."""
    return _core.contact_trust(np.asarray(contact, dtype=float), np.asarray(phase, dtype=float), window)


def slip_trust(trust: np.ndarray, body_velocities: np.ndarray, slip_speed: float) -> np.ndarray:
    """`trust` (4,) lowered for the feet whose implied body velocity (4, 3,
    world) is far from the trusted feet's median (a slipping foot):
    trust / (1 + (d / slip_speed)^4) for a disagreement d (m/s)."""
    return _core.slip_trust(np.asarray(trust, dtype=float), np.asarray(body_velocities, dtype=float), slip_speed)


class PositionVelocityFilter:
    """`initial` and `step` map (x, P) to (x, P), so the caller keeps the
    filter state (in a Drake context)."""

    def __init__(self, dt: float, noise: FilterNoise | None = None):
        self.dt = dt
        self.noise = noise or FilterNoise()
        self.core = _core.PositionVelocityFilter(dt, core_struct(self.noise))

    @staticmethod
    def initial(
        position: np.ndarray, foot_positions: np.ndarray, velocity: np.ndarray | None = None
    ) -> tuple[np.ndarray, np.ndarray]:
        """(x, P) for a known pose (feet (4, 3) world), at rest unless given."""
        x = FilterStateVector.of(
            position=position,
            velocity=np.zeros(3) if velocity is None else velocity,
            feet=np.asarray(foot_positions).ravel(),
        )
        return x.value(), np.eye(STATE_SIZE) * 1e-4

    def step(
        self,
        x: np.ndarray,
        P: np.ndarray,
        acceleration_world: np.ndarray,
        feet_relative_world: np.ndarray,
        feet_velocity_world: np.ndarray,
        trust: np.ndarray,
    ) -> tuple[np.ndarray, np.ndarray]:
        """One predict + update; returns the new (x, P).

        Args:
          acceleration_world: body acceleration, gravity removed (m/s^2).
          feet_relative_world: (4, 3) R p_rel, foot minus body, world axes.
          feet_velocity_world: (4, 3) foot velocity relative to the body,
            world axes (omega x R p_rel + R J qdot).
          trust: (4,) in [0, 1].
        """
        values = (x, P, acceleration_world, feet_relative_world, feet_velocity_world, trust)
        return self.core.step(*(np.asarray(value, dtype=float) for value in values))
