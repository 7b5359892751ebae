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
and the functions below, its Python face). The schedule and the foot height
are weak evidence (a foot can land early on a stair it did not know of, or
late off a step), the force implied by the torques is strong evidence.
"""

import dataclasses

import numpy as np

from cheetah3 import _core

# Ridge penalties on the ground plane's slopes b (along x) and c (across, y),
# m^2; above SINGULAR_DETERMINANT (m^3) of |det J| the force estimate inverts
# J^T plainly, below it with a pseudo-inverse.
SLOPE_PRIORS: tuple[float, float] = _core.SLOPE_PRIORS
SINGULAR_DETERMINANT: float = _core.SINGULAR_DETERMINANT


@dataclasses.dataclass
class ContactDetectionConfig:
    """enabled: false passes the gait schedule through unchanged.
    early_touchdown: also put a swing foot that lands early in stance at
    once. Off by default: together with the late-touchdown search it made a
    2 m/s bound fall (at 3.7 s; either one alone keeps it up), and the blind
    stairs succeed in about half the debris layouts with it or without it.
    phase_sigma: width of the schedule's uncertainty at the ends of stance
    and swing (fraction of the phase). height_sigma (m) and height_offset (m):
    the foot counts as down below about height_offset above the ground.
    force_threshold and force_sigma (N): the vertical force at which contact
    is as likely as not, and its spread. late_touchdown_speed (m/s): how fast
    a late foot keeps moving down; max_extension (m): how far below its
    planned foothold it searches before it is put in stance anyway.
    early_phase: a swing foot can land early from this swing phase on, and
    only between early_min_height and early_height (m) above the ground
    plane: on level ground a foot that lands a little before its time, at
    the plane, stays on schedule (switching it to stance early cost a 1 m/s
    bound 10 % of its speed); one stopped above the plane (a stair) does not.
    early_liftoff: a stance foot found more than liftoff_height (m) above
    the ground plane with less than force_threshold under it has left the
    ground before its time (it slipped, or the leg ran out of reach at the
    end of a fast stance); it is out of stance until it touches down again,
    so that the MPC plans no force for it and its leg is not driven by
    eq. 4 against nothing (in a 3 m/s gallop such legs whipped at 27 rad/s).
    standing_speed (m/s): a foot in stance, loaded, and slower than this
    (world frame) marks the ground where it stands, for the ground plane.
    """

    enabled: bool = True
    early_touchdown: bool = False
    phase_sigma: float = 0.1
    height_sigma: float = 0.015
    height_offset: float = 0.02
    force_threshold: float = 40.0
    force_sigma: float = 15.0
    late_touchdown_speed: float = 0.6
    max_extension: float = 0.12
    early_phase: float = 0.5
    early_height: float = 0.2
    early_min_height: float = 0.015
    early_liftoff: bool = True
    liftoff_height: float = 0.04
    standing_speed: float = 0.3


def core_config(config: ContactDetectionConfig) -> _core.ContactDetectionConfig:
    """The core's copy of the detection settings."""
    values = _core.ContactDetectionConfig()
    for field in dataclasses.fields(ContactDetectionConfig):
        setattr(values, field.name, getattr(config, field.name))
    return values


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
