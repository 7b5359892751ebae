"""Footstep placement: the heuristic of eq. 33,
p_des = p_ref + v_CoM dt_stance / 2, where p_ref is the ground point beneath
the hip at touchdown, plus the velocity-error correction k (v - v_cmd) of the
MIT code. The hip at touchdown is predicted with the commanded velocity and
yaw rate (the reference trajectory supplies future values, Sec. V)."""

from __future__ import annotations

import numpy as np

from cheetah3 import _core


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
    """(4, 3) world-frame touchdown targets of the feet, computed by the
    compiled core (core/src/footstep_placement.cpp; its Python transcription
    is tests/planning_targets_oracle.py).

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
    return _core.footstep_targets(
        body_position,
        float(yaw),
        body_velocity,
        command_velocity,
        float(command_yaw_rate),
        hip_positions,
        time_to_touchdown,
        stance_durations,
        float(velocity_feedback_gain),
        float(max_offset),
        float(ground_height),
    )
