"""The linear Kalman filter for body position and velocity of the MIT
reference implementation (cheetah-software-notes.md, section 6.2), without
its flat-ground pseudo-measurement, so that feet may stand on steps.

State (18): body position p, body velocity v (world), and the four foot
positions (world). Process: p += v dt, v += a dt with a the IMU acceleration
in world coordinates (gravity removed); feet constant. Measurements per leg
(from leg kinematics and the IMU's orientation): p - p_foot = -R p_rel, and
v = -(omega x R p_rel + R J qdot) for a foot that does not move. A foot's
measurements are trusted according to its contact phase: in swing, or near
touchdown and lift-off, its process and velocity noises grow by
(1 + suspicion (1 - trust)) and its velocity measurement blends towards the
current estimate. A stance foot whose kinematic velocity disagrees with the
other stance feet by more than about slip_speed is slipping (off a stair
edge, on debris) and loses its trust the same way.
"""

import dataclasses

import numpy as np

NUM_FEET = 4
STATE_SIZE = 6 + 3 * NUM_FEET


@dataclasses.dataclass
class FilterNoise:
    """Noise settings (the MIT defaults): process noise scales for position,
    velocity and feet; measurement noises of foot position and velocity;
    trust window (fraction of a stance at each end with reduced trust) and
    the suspicion factor."""

    process_position: float = 0.02
    process_velocity: float = 0.02
    process_foot: float = 0.002
    measurement_position: float = 0.001
    measurement_velocity: float = 0.1
    trust_window: float = 0.2
    suspicion: float = 100.0
    slip_speed: float = 0.3


def contact_trust(contact: np.ndarray, phase: np.ndarray, window: float) -> np.ndarray:
    """(4,) trust in each foot's kinematics: 0 in swing, rising over the
    first `window` of stance and falling over the last, 1 in between."""
    rising = np.minimum(phase / window, 1.0)
    falling = np.minimum((1.0 - phase) / window, 1.0)
    return np.where(contact > 0.5, np.minimum(rising, falling), 0.0)


def slip_trust(trust: np.ndarray, body_velocities: np.ndarray, slip_speed: float) -> np.ndarray:
    """`trust` (4,) lowered for the feet whose implied body velocity (4, 3,
    world) is far from the trusted feet's median (a slipping foot):
    trust / (1 + (d / slip_speed)^4) for a disagreement d (m/s)."""
    trusted = trust > 0.5
    count = int(np.count_nonzero(trusted))
    if count < 2:
        return trust
    # the median of 2-4 rows, per axis (np.median costs 10x more)
    ordered = np.sort(body_velocities[trusted], axis=0)
    consensus = 0.5 * (ordered[(count - 1) // 2] + ordered[count // 2])
    disagreement = np.linalg.norm(body_velocities - consensus, axis=1)
    return trust / (1.0 + (disagreement / slip_speed) ** 4)


class PositionVelocityFilter:
    """The filter's matrices; `initial` and `step` map (x, P) to (x, P), so
    the caller keeps the filter state (in a Drake context)."""

    def __init__(self, dt: float, noise: FilterNoise | None = None):
        self.dt = dt
        self.noise = noise or FilterNoise()
        self._A = np.eye(STATE_SIZE)
        self._A[0:3, 3:6] = dt * np.eye(3)
        self._B = np.zeros((STATE_SIZE, 3))
        self._B[3:6] = dt * np.eye(3)
        # Measurements: 12 relative positions (p - p_foot), 12 velocities (v).
        self._C = np.zeros((24, STATE_SIZE))
        for i in range(NUM_FEET):
            self._C[3 * i : 3 * i + 3, 0:3] = np.eye(3)
            self._C[3 * i : 3 * i + 3, 6 + 3 * i : 9 + 3 * i] = -np.eye(3)
            self._C[12 + 3 * i : 15 + 3 * i, 3:6] = np.eye(3)
        n = self.noise
        self._Q0 = np.concatenate(
            [
                np.full(3, dt / 20.0 * n.process_position),
                np.full(3, dt * 9.8 / 20.0 * n.process_velocity),
                np.full(12, dt * n.process_foot),
            ]
        )  # the diagonal of the process noise covariance
        self._position_noise = np.full(12, n.measurement_position)
        self._identity = np.eye(STATE_SIZE)
        self._state_diagonal = (np.arange(STATE_SIZE), np.arange(STATE_SIZE))
        self._measurement_diagonal = (np.arange(24), np.arange(24))

    @staticmethod
    def initial(
        position: np.ndarray, foot_positions: np.ndarray, velocity: np.ndarray | None = None
    ) -> tuple[np.ndarray, np.ndarray]:
        """(x, P) for a known pose (feet (4, 3) world), at rest unless given."""
        x = np.zeros(STATE_SIZE)
        x[0:3] = position
        x[3:6] = np.zeros(3) if velocity is None else velocity
        x[6:] = np.asarray(foot_positions).ravel()
        return x, np.eye(STATE_SIZE) * 1e-4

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
        n = self.noise
        x = self._A @ x + self._B @ acceleration_world
        trust_per_axis = np.repeat(trust, 3)
        suspicion = 1.0 + n.suspicion * (1.0 - trust_per_axis)
        Q = self._Q0.copy()
        Q[6:] *= suspicion
        P = self._A @ P @ self._A.T
        P[self._state_diagonal] += Q
        measured_velocity = -feet_velocity_world.ravel()
        blended_velocity = trust_per_axis * measured_velocity + (1.0 - trust_per_axis) * np.tile(x[3:6], NUM_FEET)
        y = np.concatenate([-feet_relative_world.ravel(), blended_velocity])
        innovation = y - self._C @ x
        CP = self._C @ P
        S = CP @ self._C.T
        S[self._measurement_diagonal] += np.concatenate([self._position_noise, n.measurement_velocity * suspicion])
        gain = np.linalg.solve(S, CP).T
        x = x + gain @ innovation
        P = (self._identity - gain @ self._C) @ P
        return x, 0.5 * (P + P.T)
