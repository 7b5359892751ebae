"""The reference trajectory of Sec. IV-B.

Non-zero only in xy velocity, xy position, z position, yaw and yaw rate; yaw
and xy position are integrated from the commanded rates, xy position from
the measured state, yaw from the held heading (`held_heading`); roll, pitch,
their rates and the z velocity are zero, except that on sloped ground
(stairs, ramps) the pitch follows half the ground's slope along the heading,
so that the legs keep their reach front and back.

The heading is integrated from the commanded yaw rate across plans, not
restarted at the measured yaw each plan (as MIT's code does), because the
MPC's model cannot see every way the heading drifts: its Theta_dot =
Rz(psi)^T omega (eq. 12) holds for small roll and pitch only, and the yaw
rate of Z-Y-X angles is psi_dot = omega_z + sin(theta) phi_dot (world
omega), so a gait whose roll and pitch oscillate out of phase (the rotary
gallop's) turns its heading cycle after cycle while its omega_z averages to
the command (measured on ground truth at 3 m/s: sin(theta) phi_dot averages
-0.05 rad/s, 0.8 deg a 0.27 s cycle). Restarted at the measured yaw, the
reference leaves that drift, and any yaw moment the model does not hold
(the swinging legs'), uncorrected: that gallop turned at 0.024 rad/s
(1.4 deg/s) with no yaw rate commanded. Held, the yaw weight turns it back:
its heading settles 0.06 rad from the command and stays there, omega_z
averaging +0.04 rad/s against the drift.

The held heading is the yaw's reference only. The commanded velocity (vx
forward, vy to the left) is along the body as it faces, the measured yaw
turned at the commanded yaw rate over the horizon, as the footstep planner
places the feet for it. Turned with the held heading instead, a heading
error e asked the body to move v sin(e) sideways of itself: at 6 m/s the
gallop's 0.1 rad became 0.6 m/s of lateral velocity error, which the MPC
weighs (vy: 1) far above the heading error (yaw: 1, on 0.1 rad), against
the feet placed along the body; it ran on its line crabbing (seed 1 of
gallop_fast_legs.yaml: vy -0.72 m/s in the body frame with the body turned
6 deg, vx down to 5.1 m/s; seed 4 fell). Along the body, as MIT's code
turns it by the measured orientation, seeds 1 to 3 run at 5.77-6.03 m/s
each second from 9 to 14 s, |vy| 0.03-0.12 m/s each second, the heading
within 3.3 deg; seed 4 still stumbles at 12 s (a hind foot striking the
ground in its swing), as 2 of 8 seeds do, which no seed did with the
heading restarted each plan (max_heading_error 0: 0 of 10, and 9335f2c).
"""

from __future__ import annotations

import math

import numpy as np

from cheetah3.mpc import single_rigid_body as srb
from cheetah3.signals import OperatorCommandVector

# How much of the ground's slope the body pitch follows: half keeps the hind
# legs within reach on a 28 deg staircase without loading the front feet so
# far forward that they slip off the stair edges (1.0 fell in 3 of 3 debris
# layouts, 0.5 climbed all 3).
PITCH_WITH_SLOPE = 0.5

# the entries of the single-rigid-body state (SrbStateVector) the reference sets
_PITCH = srb.ORIENTATION.start + 1
_YAW = srb.ORIENTATION.start + 2
_HORIZONTAL = slice(srb.COM_POSITION.start, srb.COM_POSITION.start + 2)  # x, y
_HEIGHT = srb.COM_POSITION.start + 2
_YAW_RATE = srb.ANGULAR_VELOCITY.start + 2
_HORIZONTAL_VELOCITY = slice(srb.LINEAR_VELOCITY.start, srb.LINEAR_VELOCITY.start + 2)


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


def reference_trajectory(
    x0: np.ndarray,
    command: OperatorCommandVector,
    dt: float,
    horizon: int,
    ground_height: float = 0.0,
    com_height_offset: float = 0.0,
    ground_slope: tuple[float, float] = (0.0, 0.0),
    heading: float | None = None,
) -> np.ndarray:
    """(horizon, 13) reference states for steps 1..horizon.

    Args:
      x0: the measured 13-state (orientation, CoM position, ...).
      command: the operator command.
      dt: the MPC step (s).
      ground_height: z of the ground the height is measured from (m).
      com_height_offset: z of the centre of mass above the body origin (m).
      ground_slope: dz/dx and dz/dy of the ground (world frame).
      heading: the yaw the reference's yaw starts from now (rad;
        `held_heading`); None: the measured yaw. The velocity's
        direction starts from the measured yaw either way.
    """
    steps = np.arange(1, horizon + 1)
    turned = command.yaw_rate() * dt * steps
    yaws = (x0[_YAW] if heading is None else heading) + turned
    # The commanded velocity along the body as it faces (the measured yaw,
    # turning at the commanded rate), not along the held heading; the
    # positions integrate that velocity over each step exactly.
    facing = x0[_YAW] + turned
    vx, vy = command.vx(), command.vy()
    cos_facing, sin_facing = np.cos(facing), np.sin(facing)
    world_velocity = np.empty((horizon, 2))
    world_velocity[:, 0] = cos_facing * vx - sin_facing * vy
    world_velocity[:, 1] = sin_facing * vx + cos_facing * vy
    reference = np.zeros((horizon, srb.STATE_SIZE))
    reference[:, _YAW] = yaws
    # nose up (negative pitch) where the ground rises ahead
    rise = ground_slope[0] * np.cos(yaws) + ground_slope[1] * np.sin(yaws)
    reference[:, _PITCH] = -PITCH_WITH_SLOPE * np.arctan(rise)
    reference[:, _HORIZONTAL] = x0[_HORIZONTAL] + np.cumsum(world_velocity * dt, axis=0)
    reference[:, _HEIGHT] = ground_height + command.body_height() + com_height_offset
    reference[:, _YAW_RATE] = command.yaw_rate()
    reference[:, _HORIZONTAL_VELOCITY] = world_velocity
    reference[:, srb.GRAVITY_STATE] = x0[srb.GRAVITY_STATE]
    return reference
