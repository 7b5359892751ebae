"""Per-leg kinematics and dynamics of the four legs, computed by the compiled
core (cheetah3._core.LegKinematics, Pinocchio's C++ API).

Everything is in the body frame and treats the body as fixed (the legs are a
fixed-base tree rooted at the body), as the leg controllers of the paper do
(Sec. II-D): foot position p_i, foot velocity v_i = J_i qdot_i relative to the
body, the 3x3 foot Jacobian J_i, the operational-space inertia Lambda_i
(eq. 2), the bias acceleration Jdot_i qdot_i and the Coriolis + gravity torque
C_i qdot_i + G_i, with gravity expressed in the body frame.

This module serves the Python side at the MPC's rate (footholds, torque
bounds) and tests; the 1 kHz laws call the core's object directly (`core`).
"""

from __future__ import annotations

import numpy as np

from cheetah3 import _core
from cheetah3.robot.robot_description import FOOT_FRAME_NAMES, GRAVITY, JOINT_NAMES, RobotDescription

# The core's struct (cheetah3/leg_kinematics.hpp), leg index first:
# foot_positions (4, 3) m, foot_velocities (4, 3) m/s, jacobians (four 3 x 3),
# operational_space_inertias (four 3 x 3, kg), bias_accelerations (4, 3)
# m/s^2 (Jdot qdot), coriolis_gravity (4, 3) N m (C qdot + G of each leg),
# foot_angular_velocities (4, 3) rad/s (of the shank, relative to the body).
LegState = _core.LegState


class LegKinematics:
    """The legs of one robot description.

    `core` is the compiled evaluator, which the per-tick laws share (it
    remembers its last (q, qdot, gravity) and computes a repeat only once).
    Not thread safe: it owns one Pinocchio Data buffer.
    """

    def __init__(self, description: RobotDescription):
        self.description = description
        self.core = _core.LegKinematics(
            str(description.urdf_path), list(JOINT_NAMES), list(FOOT_FRAME_NAMES), description.reflected_inertias
        )
        self._level_gravity = np.array([0.0, 0.0, -GRAVITY])

    def foot_positions(self, joint_positions: np.ndarray) -> np.ndarray:
        """(4, 3) foot-sphere centres in the body frame (m)."""
        return self.core.foot_positions(joint_positions)

    def evaluate(
        self,
        joint_positions: np.ndarray,
        joint_velocities: np.ndarray,
        gravity_in_body: np.ndarray | None = None,
    ) -> LegState:
        """All per-leg quantities at (q, qdot); `gravity_in_body` is the
        gravity acceleration vector in body coordinates (default: body level,
        (0, 0, -9.81))."""
        gravity = self._level_gravity if gravity_in_body is None else gravity_in_body
        return self.core.evaluate(joint_positions, joint_velocities, gravity)
