"""Footstep placement: the heuristic of eq. 33,
p_des = p_ref + v_CoM dt_stance / 2, where p_ref is the ground point beneath
the hip at touchdown, plus the velocity-error correction k (v - v_cmd) of the
MIT code. The hip at touchdown is predicted with the commanded velocity and
yaw rate (the reference trajectory supplies future values, Sec. V)."""

from __future__ import annotations

import numpy as np

from cheetah3.robot.robot_state import rotation_z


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
    command_world = rotation_z(yaw)[:2, :2] @ np.asarray(command_velocity, dtype=float)
    velocity = np.asarray(body_velocity, dtype=float)[:2]
    targets = np.empty((len(hip_positions), 3))
    for leg, hip in enumerate(hip_positions):
        t_touchdown = time_to_touchdown[leg]
        yaw_touchdown = yaw + command_yaw_rate * t_touchdown
        hip_offset = rotation_z(yaw_touchdown)[:2, :2] @ hip[:2]
        hip_at_touchdown = body_position[:2] + command_world * t_touchdown + hip_offset
        # The hip's own velocity while the body turns: v + omega x r.
        hip_velocity = velocity + command_yaw_rate * np.array([-hip_offset[1], hip_offset[0]])
        offset = hip_velocity * stance_durations[leg] / 2 + velocity_feedback_gain * (velocity - command_world)
        targets[leg, :2] = hip_at_touchdown + np.clip(offset, -max_offset, max_offset)
        targets[leg, 2] = ground_height
    return targets
