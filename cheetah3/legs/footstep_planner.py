"""Footstep placement: the heuristic of eq. 33,
p_des = p_ref + v_CoM dt_stance / 2, where p_ref is the ground point beneath
the hip at touchdown, plus the velocity-error correction k (v - v_cmd) of the
MIT code. The hip at touchdown is predicted with the commanded velocity and
yaw rate (the reference trajectory supplies future values, Sec. V)."""

from __future__ import annotations

import math

import numpy as np

_QUARTER_TURN = np.array([[0.0, -1.0], [1.0, 0.0]])  # z x (x, y) = (-y, x)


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
