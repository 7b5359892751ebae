"""The single-rigid-body model of the paper (Sec. III) and its zero-order-hold
discretisation (Sec. IV-C), as the compiled core computes it (one definition
of the MPC's dynamics: core/src/condensed_qp.cpp; a Python transcription is
tests/mpc_oracle.py).

State x (13) = [Theta (roll, pitch, yaw), p (3), omega (3, world), pdot (3),
-g], with the constant gravity state of eq. 17 (SrbStateVector of
cheetah3.signals.layouts, the core's constants generated from the same
definition). Input u (12) = the world-frame ground reaction forces f_i on
the robot, foot by foot.
"""

from __future__ import annotations

import numpy as np

from cheetah3 import _core
from cheetah3.signals import SrbStateVector

STATE_SIZE = SrbStateVector.size()
ORIENTATION = SrbStateVector.slice("orientation")
COM_POSITION = SrbStateVector.slice("com_position")  # the CoM (the robot state's POSITION is the body origin)
ANGULAR_VELOCITY = SrbStateVector.slice("angular_velocity")
LINEAR_VELOCITY = SrbStateVector.slice("linear_velocity")
GRAVITY_STATE = SrbStateVector.slice("gravity").start


def model(
    yaw: float,
    foot_positions_relative: np.ndarray,
    mass: float,
    inertia_body: np.ndarray,
    dt: float = 0.0,
    state_yaw: float | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """(A, B) of eq. 16-17 (13 x 13, 13 x 12): A_c(psi) with
    Theta_dot = Rz(psi)^T omega (eq. 12) and B_c(r_1..r_4, psi) with
    I_world = Rz I_B Rz^T (eq. 15); with dt > 0 their exact zero-order hold
    over dt (eq. 25-26).

    Args:
      yaw: psi (rad) of the world inertia (and of A_c unless `state_yaw`).
      foot_positions_relative: (4, 3) r_i, from the centre of mass to foot i,
        world frame (m).
      mass: m (kg). inertia_body: I_B (3 x 3) about the CoM, body axes (kg m^2).
      dt: the MPC step (s); 0: the continuous model.
      state_yaw: the yaw of A_c (the MPC uses the reference's average), None: `yaw`.
    """
    return _core.srb_model(
        float(yaw if state_yaw is None else state_yaw),
        float(yaw),
        np.ascontiguousarray(foot_positions_relative, dtype=float),
        float(mass),
        np.linalg.inv(np.asarray(inertia_body, dtype=float)),
        float(dt),
    )


def srb_state(
    rpy: np.ndarray, position: np.ndarray, angular_velocity: np.ndarray, velocity: np.ndarray, gravity: float
) -> np.ndarray:
    """Assembles the 13-state of eq. 17 (the last entry is -g)."""
    return np.concatenate([rpy, position, angular_velocity, velocity, [-gravity]])
