"""The reference trajectory of Sec. IV-B.

Non-zero only in xy velocity, xy position, z position, yaw and yaw rate; yaw
and xy position are integrated from the commanded rates, starting at the
measured state; roll, pitch, their rates and the z velocity are zero, except
that on sloped ground (stairs, ramps) the pitch follows half the ground's
slope along the heading, so that the legs keep their reach front and back.
"""

from __future__ import annotations

import numpy as np

from cheetah3.mpc import single_rigid_body as srb
from cheetah3.signals import OperatorCommandVector

# How much of the ground's slope the body pitch follows: half keeps the hind
# legs within reach on a 28 deg staircase without loading the front feet so
# far forward that they slip off the stair edges (1.0 fell in 3 of 3 debris
# layouts, 0.5 climbed all 3).
PITCH_WITH_SLOPE = 0.5


def reference_trajectory(
    x0: np.ndarray,
    command: OperatorCommandVector,
    dt: float,
    horizon: int,
    ground_height: float = 0.0,
    com_height_offset: float = 0.0,
    ground_slope: tuple[float, float] = (0.0, 0.0),
) -> np.ndarray:
    """(horizon, 13) reference states for steps 1..horizon.

    Args:
      x0: the measured 13-state (orientation, CoM position, ...).
      command: the operator command.
      dt: the MPC step (s).
      ground_height: z of the ground the height is measured from (m).
      com_height_offset: z of the centre of mass above the body origin (m).
      ground_slope: dz/dx and dz/dy of the ground (world frame).
    """
    steps = np.arange(1, horizon + 1)
    yaws = x0[2] + command.yaw_rate() * dt * steps
    # Velocity in the body heading frame, rotated with the reference yaw;
    # the positions integrate that velocity over each step exactly.
    local_velocity = np.array([command.vx(), command.vy()])
    world_velocity = np.stack(
        [
            np.cos(yaws) * local_velocity[0] - np.sin(yaws) * local_velocity[1],
            np.sin(yaws) * local_velocity[0] + np.cos(yaws) * local_velocity[1],
        ],
        axis=1,
    )
    reference = np.zeros((horizon, srb.STATE_SIZE))
    reference[:, 2] = yaws
    # nose up (negative pitch) where the ground rises ahead
    reference[:, 1] = -PITCH_WITH_SLOPE * np.arctan(ground_slope[0] * np.cos(yaws) + ground_slope[1] * np.sin(yaws))
    reference[:, 3:5] = x0[3:5] + np.cumsum(world_velocity * dt, axis=0)
    reference[:, 5] = ground_height + command.body_height() + com_height_offset
    reference[:, 8] = command.yaw_rate()
    reference[:, 9:11] = world_velocity
    reference[:, srb.GRAVITY_STATE] = x0[srb.GRAVITY_STATE]
    return reference
