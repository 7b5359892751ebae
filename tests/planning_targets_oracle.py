"""Straightforward Python transcriptions of what the MPC plans on besides
the robot's state, kept as the oracles the compiled core is tested against
(core/src/reference_trajectory.cpp and core/src/footstep_placement.cpp, which
the controller uses): the reference trajectory of Sec. IV-B and the footholds
of eq. 33, in numpy, as cheetah3 computed them before the core did."""

from __future__ import annotations

import math

import numpy as np

from cheetah3.mpc import single_rigid_body as srb
from cheetah3.mpc.reference_trajectory import PITCH_WITH_SLOPE
from cheetah3.signals import OperatorCommandVector

_PITCH = srb.ORIENTATION.start + 1
_YAW = srb.ORIENTATION.start + 2
_HORIZONTAL = slice(srb.COM_POSITION.start, srb.COM_POSITION.start + 2)  # x, y
_HEIGHT = srb.COM_POSITION.start + 2
_YAW_RATE = srb.ANGULAR_VELOCITY.start + 2
_HORIZONTAL_VELOCITY = slice(srb.LINEAR_VELOCITY.start, srb.LINEAR_VELOCITY.start + 2)
_QUARTER_TURN = np.array([[0.0, -1.0], [1.0, 0.0]])  # z x (x, y) = (-y, x)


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
    """(horizon, 13) reference states for steps 1..horizon.

    Args:
      x0: the measured 13-state (orientation, CoM position, ...).
      command: the operator command.
      dt: the MPC step (s).
      ground_height: z of the ground the height is measured from (m).
      com_height_offset: z of the centre of mass above the body origin (m).
      ground_slope: dz/dx and dz/dy of the ground (world frame).
      yaw_rate_correction: added to the commanded yaw rate in the yaw's
        reference (rad/s): the yaw turns from the measured one at the sum,
        and omega_z's reference is the sum (the filtered heading error over
        MpcConfig.heading_correction_time). The velocity's direction turns
        from the measured yaw at the commanded rate alone.
    """
    steps = np.arange(1, horizon + 1)
    turned = command.yaw_rate() * dt * steps
    yaws = x0[_YAW] + turned + yaw_rate_correction * dt * steps
    # The commanded velocity along the body as it faces (the measured yaw,
    # turning at the commanded rate), not along the corrected yaw; the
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
    reference[:, _YAW_RATE] = command.yaw_rate() + yaw_rate_correction
    reference[:, _HORIZONTAL_VELOCITY] = world_velocity
    reference[:, srb.GRAVITY_STATE] = x0[srb.GRAVITY_STATE]
    return reference


def footstep_targets(
    body_position: np.ndarray,
    yaw: float,
    body_velocity: np.ndarray,
    command_velocity: np.ndarray,
    command_yaw_rate: float,
    hip_positions: np.ndarray,
    time_to_touchdown: np.ndarray,
    stance_durations: np.ndarray,
    velocity_feedback_gain: float,
    max_offset: float,
    ground_height: float = 0.0,
) -> np.ndarray:
    """(4, 3) world-frame touchdown targets of the feet.

    Args:
      body_position: body origin, world (m). yaw: body yaw (rad).
      body_velocity: measured body velocity, world (m/s); only xy is used.
      command_velocity: commanded (vx, vy) in the body heading frame (m/s).
      command_yaw_rate: commanded yaw rate (rad/s).
      hip_positions: (4, 3) hip joints in the body frame (m).
      time_to_touchdown: (4,) seconds until each foot lands.
      stance_durations: (4,) dt of eq. 33 per foot (s).
      velocity_feedback_gain: k (s). max_offset: clamp on the velocity terms (m).
      ground_height: z of the target (m).
    """
    cos_yaw, sin_yaw = math.cos(yaw), math.sin(yaw)
    command_x, command_y = float(command_velocity[0]), float(command_velocity[1])
    command_world = np.array([cos_yaw * command_x - sin_yaw * command_y, sin_yaw * command_x + cos_yaw * command_y])
    velocity = np.asarray(body_velocity, dtype=float)[:2]
    time_to_touchdown = np.asarray(time_to_touchdown, dtype=float)
    yaw_touchdown = yaw + command_yaw_rate * time_to_touchdown
    cos_td, sin_td = np.cos(yaw_touchdown), np.sin(yaw_touchdown)
    hips = np.asarray(hip_positions, dtype=float)
    hip_offset = np.empty((len(hips), 2))
    hip_offset[:, 0] = cos_td * hips[:, 0] - sin_td * hips[:, 1]
    hip_offset[:, 1] = sin_td * hips[:, 0] + cos_td * hips[:, 1]
    hip_at_touchdown = body_position[:2] + time_to_touchdown[:, None] * command_world + hip_offset
    # The hip's own velocity while the body turns: v + omega x r.
    hip_velocity = velocity + command_yaw_rate * (hip_offset @ _QUARTER_TURN.T)
    offset = hip_velocity * (np.asarray(stance_durations)[:, None] / 2) + velocity_feedback_gain * (
        velocity - command_world
    )
    targets = np.empty((len(hips), 3))
    targets[:, :2] = hip_at_touchdown + np.minimum(np.maximum(offset, -max_offset), max_offset)
    targets[:, 2] = ground_height
    return targets
