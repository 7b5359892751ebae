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

_PITCH = srb.ORIENTATION.start + 1
_YAW = srb.ORIENTATION.start + 2
_HORIZONTAL = slice(srb.COM_POSITION.start, srb.COM_POSITION.start + 2)  # x, y
_HEIGHT = srb.COM_POSITION.start + 2
_YAW_RATE = srb.ANGULAR_VELOCITY.start + 2
_HORIZONTAL_VELOCITY = slice(srb.LINEAR_VELOCITY.start, srb.LINEAR_VELOCITY.start + 2)
_QUARTER_TURN = np.array([[0.0, -1.0], [1.0, 0.0]])  # z x (x, y) = (-y, x)


def reference_trajectory(
    x0, command, dt, horizon, ground_height=0.0, com_height_offset=0.0, ground_slope=(0.0, 0.0), yaw_rate_correction=0.0
) -> np.ndarray:
    """cheetah3.mpc.reference_trajectory.reference_trajectory's law, in numpy."""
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
    body_position,
    yaw,
    body_velocity,
    command_velocity,
    command_yaw_rate,
    hip_positions,
    time_to_touchdown,
    stance_durations,
    velocity_feedback_gain,
    max_offset,
    ground_height=0.0,
) -> np.ndarray:
    """cheetah3.legs.footstep_planner.footstep_targets's law (eq. 33), in numpy."""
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
