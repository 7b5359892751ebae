"""Contact detection by probabilistic fusion, in the spirit of the paper's
ref. [25] (Bledt et al., "Contact Model Fusion for Event-Based Locomotion
in Unstructured Terrains", ICRA 2018): three independent estimates of
whether a foot is on the ground, each a probability, fused by multiplying
their odds.

* the gait schedule: in stance the foot is expected down except near the
  ends of the stance, in swing expected up except near its ends;
* the foot height above the estimated ground;
* the vertical ground force the joint torques imply, f = -R J^-T (tau - C qdot - G)
  (eq. 4 solved for the force).

And the ground itself: a plane z = a + b x + c y through the points where
the feet last stood, for the reference height and the footholds on stairs
and slopes (the controller is told nothing of the terrain).

The laws are computed by the compiled core (cheetah3._core.ContactDetector
and the functions below, its Python face); their settings are
cheetah3.estimation.estimation_config.ContactDetectionConfig. The schedule and the foot height
are weak evidence (a foot can land early on a stair it did not know of, or
late off a step), the force implied by the torques is strong evidence.
"""

import numpy as np

from cheetah3 import _core

# Ridge penalties on the ground plane's slopes b (along x) and c (across, y),
# m^2; above SINGULAR_DETERMINANT (m^3) of |det J| the force estimate inverts
# J^T plainly, below it with a pseudo-inverse.
SLOPE_PRIORS: tuple[float, float] = _core.SLOPE_PRIORS
SINGULAR_DETERMINANT: float = _core.SINGULAR_DETERMINANT


_phase = np.vectorize(_core.phase_probability, otypes=[float])
_height = np.vectorize(_core.height_probability, otypes=[float])
_force = np.vectorize(_core.force_probability, otypes=[float])
_fuse = np.vectorize(_core.fuse_probabilities, otypes=[float])


def phase_probability(scheduled_contact: np.ndarray, phase: np.ndarray, sigma: float) -> np.ndarray:
    """P(contact) from the schedule: near 1 mid-stance, near 0 mid-swing,
    one half at the scheduled touchdown and lift-off instants."""
    return _phase(np.asarray(scheduled_contact) > 0.5, phase, sigma)


def height_probability(height_above_ground: np.ndarray, offset: float, sigma: float) -> np.ndarray:
    """P(contact) from the foot's height above the ground (m)."""
    return _height(height_above_ground, offset, sigma)


def force_probability(normal_force: np.ndarray, threshold: float, sigma: float) -> np.ndarray:
    """P(contact) from the estimated upward ground force on the foot (N)."""
    return _force(normal_force, threshold, sigma)


def fuse(phase: np.ndarray, height: np.ndarray, force: np.ndarray) -> np.ndarray:
    """The three estimates combined as independent evidence: the product of
    their odds, each first bounded (the schedule and the height to
    [0.1, 0.9], the force to [1e-3, 1 - 1e-3])."""
    return _fuse(phase, height, force)


def ground_forces(
    kinematics,
    joint_positions: np.ndarray,
    joint_velocities: np.ndarray,
    gravity_in_body: np.ndarray,
    rotation: np.ndarray,
    joint_torques: np.ndarray,
    joint_accelerations: np.ndarray,
) -> np.ndarray:
    """(4, 3) world-frame forces of the ground on the feet (on the robot)
    implied by the joint torques at (q, qdot) (`kinematics` a LegKinematics):
    the leg's dynamics M qddot + C qdot + G = tau + J^T R^T f solved for f,
    with J^-T M qddot = Lambda J qddot; a pseudo-inverse for a straight
    (singular) leg."""
    values = (joint_positions, joint_velocities, gravity_in_body, rotation, joint_torques, joint_accelerations)
    return _core.ground_forces(kinematics.core, *(np.asarray(value, dtype=float) for value in values))


def fit_ground_plane(points: np.ndarray) -> np.ndarray:
    """(a, b, c) of z = a + b x + c y through four points (4, 3) (x, y about
    their mean), least squares with the slopes pulled towards level (ridge
    penalties 0.01 m^2 along x, 0.2 m^2 across: four footholds on a
    staircase fix the slope along it, but the one across it only weakly)."""
    return _core.fit_ground_plane(np.asarray(points, dtype=float))


def plane_height(plane: np.ndarray, x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """z of the plane (a, b, c) at (x, y)."""
    return plane[0] + plane[1] * np.asarray(x) + plane[2] * np.asarray(y)
