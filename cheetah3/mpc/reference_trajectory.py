"""The reference trajectory of Sec. IV-B.

Non-zero only in xy velocity, xy position, z position, yaw and yaw rate; xy
position is integrated from the commanded velocity, from the measured
state; the yaw from the measured one at the commanded yaw rate plus a
correction towards the held heading; roll, pitch, their rates and the z
velocity are zero, except that on sloped ground (stairs, ramps) the pitch
follows half the ground's slope along the yaw, so that the legs keep their
reach front and back.

The heading law. A held heading (`held_heading`) is integrated from the
commanded yaw rate across plans, within MpcConfig.max_heading_error
(0.2 rad) of the measured yaw. Its error e (held less measured) is
low-passed over one gait cycle (`filtered_heading_error`,
heading_filter_cycles), and the reference's yaw starts from the measured
yaw and turns at the commanded rate plus e_f / T (omega_z's reference the
same), T = heading_correction_time (1 s). The filter and the held heading
live in the MPC's plan (MpcPlanVector.heading, heading_error).

Why a heading is held at all, not only restarted at the measured yaw each
plan as MIT's code does: the MPC's model cannot see every way the heading
drifts. Its Theta_dot = Rz(psi)^T omega (eq. 12) holds for small roll and
pitch only; the yaw rate of Z-Y-X angles is psi_dot = omega_z +
sin(theta) phi_dot (world omega), so a gait whose roll and pitch oscillate
out of phase (the rotary gallop's) turns its heading cycle after cycle
while its omega_z averages to the command (at 3 m/s on ground truth,
sin(theta) phi_dot averages -0.05 rad/s). Restarted each plan, that gallop
turned at 0.024 rad/s with no yaw rate commanded; at 6 m/s
(gallop_fast_legs.yaml) its heading stayed within 5 deg on only 4 of 24
sensor seeds.

Why from the measured yaw, at a filtered rate: the reference used to start
from the held heading itself, which asked the yaw to jump to it at once,
each plan; that fought the gallop's own yaw swing (about +-2.5 deg within
each 0.27 s cycle) and the 6 m/s gallop collapsed (a fall, a second's mean
vx below 5.6 m/s or roll over 25 deg from 9 s) on 10 of sensor seeds 1 to
24, 5 of them falls (9335f2c, restarted each plan: none). A prototype on
that code, restarted at the measured yaw with the correction e / T, had 8
collapse; on e low-passed over one cycle, 5 (two cycles: 3 of 6; T =
0.5 s: 4 of 4; 2 s: a fall in 4). As built here, on e low-passed over one
cycle: 2 collapses, no fall, the heading within 5 deg on 23 of 24 (the
held heading as the yaw's start, measured on its code: 16); with the swing
law's reference in the turning body's axes since (2cdc3b5), 1 collapse and
23 of 24. On the trot's stride
map (0.5 m/s, ground truth) the heading's mode went from 0.905 a cycle (a
3.3 s time constant) to a pair at 0.598 and +-16 deg (0.64 s).

The commanded velocity (vx forward, vy to the left) is along the body as it
faces, the measured yaw turned at the commanded yaw rate over the horizon,
as the footstep planner places the feet for it. Turned with the held
heading instead, a heading error e asked the body to move v sin(e)
sideways of itself: at 6 m/s the gallop's 0.1 rad became 0.6 m/s of
lateral velocity error, and it ran on its line crabbing (vy -0.72 m/s in
the body frame with the body turned 6 deg).
"""

from __future__ import annotations

import math

import numpy as np

from cheetah3 import _core
from cheetah3.signals import OperatorCommandVector

# How much of the ground's slope the body pitch follows: half keeps the hind
# legs within reach on a 28 deg staircase without loading the front feet so
# far forward that they slip off the stair edges (1.0 fell in 3 of 3 debris
# layouts, 0.5 climbed all 3).
PITCH_WITH_SLOPE = 0.5


def held_heading(
    yaw: float,
    previous_heading: float,
    previous_time: float,
    time: float,
    yaw_rate: float,
    max_error: float,
) -> float:
    """The heading the reference starts from at `time` (rad): the previous
    plan's (`previous_heading` at `previous_time`, s) turned at the
    commanded `yaw_rate` (rad/s) since, and kept within `max_error` (rad) of
    the measured `yaw`, on its branch of the angle, as MIT's code keeps its
    position reference within 0.1 m of the measured position: a robot that
    lags a commanded turn, or is turned by a push, is led back by at most
    that much. Without a previous plan (its heading NaN, or its time not
    finite): the measured yaw."""
    if not (math.isfinite(previous_heading) and math.isfinite(previous_time)):
        return float(yaw)
    error = previous_heading + yaw_rate * (time - previous_time) - yaw
    error = math.remainder(error, 2.0 * math.pi)  # the nearest turn to the measured yaw
    return float(yaw + min(max(error, -max_error), max_error))


def filtered_heading_error(
    error: float,
    previous_error: float,
    previous_time: float,
    time: float,
    time_constant: float,
) -> float:
    """The heading error (held heading less measured yaw, rad) low-passed
    across plans: the previous plan's (`previous_error` at `previous_time`,
    s) moved towards this plan's `error` by the fraction (time -
    previous_time) / time_constant (s) of the way, all of it past one time
    constant (a first-order filter, updated once a plan). Without a previous
    plan (its error NaN, or its time not finite), or a time constant of 0:
    `error` itself."""
    if not (math.isfinite(previous_error) and math.isfinite(previous_time)) or time_constant <= 0.0:
        return float(error)
    fraction = min(1.0, max(0.0, (time - previous_time) / time_constant))
    return float(previous_error + fraction * (error - previous_error))


def reference_trajectory(
    x0: np.ndarray,
    command: OperatorCommandVector,
    dt: float,
    horizon: int,
    ground_height: float = 0.0,
    com_height_offset: float = 0.0,
    ground_slope: tuple[float, float] = (0.0, 0.0),
    yaw_rate_correction: float = 0.0,
) -> np.ndarray:
    """(horizon, 13) reference states for steps 1..horizon, computed by the
    compiled core (core/src/reference_trajectory.cpp; its Python
    transcription is tests/planning_targets_oracle.py).

    Args:
      x0: the measured 13-state (orientation, CoM position, ...).
      command: the operator command.
      dt: the MPC step (s).
      ground_height: z of the ground the height is measured from (m).
      com_height_offset: z of the centre of mass above the body origin (m).
      ground_slope: dz/dx and dz/dy of the ground (world frame); the pitch
        follows PITCH_WITH_SLOPE of its slope along the yaw (nose up where
        it rises ahead).
      yaw_rate_correction: added to the commanded yaw rate in the yaw's
        reference (rad/s): the yaw turns from the measured one at the sum,
        and omega_z's reference is the sum (the filtered heading error over
        MpcConfig.heading_correction_time). The velocity's direction turns
        from the measured yaw at the commanded rate alone; the positions
        integrate the velocity over each step exactly, from the measured
        position; the gravity state is x0's.
    """
    return _core.reference_trajectory(
        np.ascontiguousarray(x0, dtype=float),
        command.vx(),
        command.vy(),
        command.yaw_rate(),
        command.body_height(),
        float(dt),
        int(horizon),
        float(ground_height),
        float(com_height_offset),
        float(ground_slope[0]),
        float(ground_slope[1]),
        PITCH_WITH_SLOPE,
        float(yaw_rate_correction),
    )
