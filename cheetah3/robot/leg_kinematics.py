"""Per-leg kinematics and dynamics with Pinocchio, for all four legs at once.

Everything is in the body frame and treats the body as fixed (the legs are a
fixed-base tree rooted at the body), as the leg controllers of the paper do
(Sec. II-D): foot position p_i, foot velocity v_i = J_i qdot_i relative to the
body, the 3x3 foot Jacobian J_i, the operational-space inertia Lambda_i
(eq. 2), the bias acceleration Jdot_i qdot_i and the Coriolis + gravity torque
C_i qdot_i + G_i, with gravity expressed in the body frame.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pinocchio

from cheetah3.robot.robot_description import (
    FOOT_FRAME_NAMES,
    GRAVITY,
    NUM_LEGS,
    RobotDescription,
    build_leg_model,
    pinocchio_permutation,
)

SINGULARITY_REGULARIZATION = 1e-6  # 1/kg added to J M^-1 J^T


@dataclasses.dataclass
class LegState:
    """Kinematic and dynamic quantities of the four legs (leg index first).

    foot_positions (4, 3) m, foot_velocities (4, 3) m/s, jacobians (4, 3, 3),
    operational_space_inertias (4, 3, 3) kg, bias_accelerations (4, 3) m/s^2
    (Jdot qdot), coriolis_gravity (4, 3) N m (C qdot + G of each leg),
    foot_angular_velocities (4, 3) rad/s (of the shank, relative to the body).
    """

    foot_positions: np.ndarray
    foot_velocities: np.ndarray
    jacobians: np.ndarray
    operational_space_inertias: np.ndarray
    bias_accelerations: np.ndarray
    coriolis_gravity: np.ndarray
    foot_angular_velocities: np.ndarray


class LegKinematics:
    """Pinocchio evaluation of the legs of one robot description.

    `evaluate` remembers its last result: systems that share one instance
    and evaluate the same joint state in the same control period (the leg
    controller and the contact detector) compute it once. The LegState it
    returns is shared and must not be modified.

    Not thread safe: it owns one Pinocchio Data buffer.
    """

    def __init__(self, description: RobotDescription):
        self.description = description
        self._model = build_leg_model(description.urdf_path)
        self._data = self._model.createData()
        self._permutation = pinocchio_permutation(self._model)
        self._foot_frame_ids = [self._model.getFrameId(name) for name in FOOT_FRAME_NAMES]
        self._leg_columns = self._permutation.reshape(NUM_LEGS, 3)
        self._block_rows = self._leg_columns[:, :, None]
        self._block_columns = self._leg_columns[:, None, :]
        self._upper_mask = np.triu(np.ones((3, 3)))
        self._diagonal_mask = np.eye(3)
        self._level_gravity = np.array([0.0, 0.0, -GRAVITY])
        self._regularization = SINGULARITY_REGULARIZATION * np.eye(3)
        self._q = np.zeros(self._model.nq)
        self._v = np.zeros(self._model.nv)
        self._last_key: tuple | None = None
        self._last_state: LegState | None = None

    def _load(self, joint_positions: np.ndarray, joint_velocities: np.ndarray | None) -> None:
        self._q[self._permutation] = joint_positions
        if joint_velocities is None:
            self._v[:] = 0.0
        else:
            self._v[self._permutation] = joint_velocities

    def foot_positions(self, joint_positions: np.ndarray) -> np.ndarray:
        """(4, 3) foot-sphere centres in the body frame (m)."""
        self._load(joint_positions, None)
        pinocchio.framesForwardKinematics(self._model, self._data, self._q)
        return np.array([self._data.oMf[i].translation for i in self._foot_frame_ids])

    def foot_motion(self, joint_positions: np.ndarray, joint_velocities: np.ndarray) -> LegState:
        """Only what the state estimator needs, without the dynamics: foot
        positions, velocities (J qdot) and shank angular velocities; the other
        LegState fields are left empty (None)."""
        self._load(joint_positions, joint_velocities)
        model, data = self._model, self._data
        pinocchio.forwardKinematics(model, data, self._q, self._v)
        pinocchio.updateFramePlacements(model, data)
        world_aligned = pinocchio.ReferenceFrame.LOCAL_WORLD_ALIGNED
        positions = np.empty((NUM_LEGS, 3))
        velocities = np.empty((NUM_LEGS, 3))
        angular = np.empty((NUM_LEGS, 3))
        for leg, frame_id in enumerate(self._foot_frame_ids):
            positions[leg] = data.oMf[frame_id].translation
            motion = pinocchio.getFrameVelocity(model, data, frame_id, world_aligned)
            velocities[leg] = motion.linear
            angular[leg] = motion.angular
        return LegState(positions, velocities, None, None, None, None, angular)

    def evaluate(
        self,
        joint_positions: np.ndarray,
        joint_velocities: np.ndarray,
        gravity_in_body: np.ndarray | None = None,
    ) -> LegState:
        """All per-leg quantities at (q, qdot); `gravity_in_body` is the
        gravity acceleration vector in body coordinates (default: body level,
        (0, 0, -9.81))."""
        gravity = self._level_gravity if gravity_in_body is None else np.asarray(gravity_in_body, dtype=float)
        key = tuple(
            np.ascontiguousarray(a, dtype=float).tobytes() for a in (joint_positions, joint_velocities, gravity)
        )
        if key == self._last_key:
            return self._last_state
        self._load(joint_positions, joint_velocities)
        model, data = self._model, self._data
        model.gravity.linear = gravity
        pinocchio.computeAllTerms(model, data, self._q, self._v)
        pinocchio.updateFramePlacements(model, data)
        # computeAllTerms fills the upper triangle of M; the legs' 3x3 blocks
        # are on the diagonal of the fixed-base mass matrix.
        upper = data.M[self._block_rows, self._block_columns] * self._upper_mask
        mass_blocks = upper + upper.transpose(0, 2, 1) - upper * self._diagonal_mask
        world_aligned = pinocchio.ReferenceFrame.LOCAL_WORLD_ALIGNED
        positions = np.empty((NUM_LEGS, 3))
        jacobians = np.empty((NUM_LEGS, 3, 3))
        bias = np.empty((NUM_LEGS, 3))
        angular = np.empty((NUM_LEGS, 3))
        for leg, frame_id in enumerate(self._foot_frame_ids):
            positions[leg] = data.oMf[frame_id].translation
            jacobians[leg] = pinocchio.getFrameJacobian(model, data, frame_id, world_aligned)[
                :3, self._leg_columns[leg]
            ]
            bias[leg] = pinocchio.getFrameClassicalAcceleration(model, data, frame_id, world_aligned).linear
            angular[leg] = pinocchio.getFrameVelocity(model, data, frame_id, world_aligned).angular
        # Lambda = (J M^-1 J^T)^-1 (eq. 2), batched over the legs, with a
        # small regularisation so that a straight (singular) leg gives a
        # large but finite apparent mass (at most 1e6 kg along the leg).
        inverse_lambda = jacobians @ np.linalg.solve(mass_blocks, jacobians.transpose(0, 2, 1))
        lambdas = np.linalg.inv(inverse_lambda + self._regularization)
        coriolis_gravity = data.nle[self._leg_columns]
        velocities = (jacobians @ joint_velocities.reshape(NUM_LEGS, 3, 1))[:, :, 0]
        self._last_key = key
        self._last_state = LegState(positions, velocities, jacobians, lambdas, bias, coriolis_gravity, angular)
        return self._last_state
