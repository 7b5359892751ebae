"""SingleRigidBodyDynamics: the rigid-body model of Sec. III as a Drake
system that converts to AutoDiffXd and symbolic scalars, so that `Linearize`
and `FirstOrderTaylorApproximation` work on it.

Unlike the MPC's linear model (eq. 16), this system keeps the exact
equations: eq. 5, eq. 6 with the gyroscopic term, and the Z-Y-X Euler-angle
rates of eq. 10. Around a level, non-rotating state it linearises to the
paper's A_c and B_c (eq. 16-17 without the gravity state, which becomes the
affine term).

State (12): roll, pitch, yaw (rad), CoM position (m), angular velocity in
world coordinates (rad/s), CoM velocity (m/s).
Input port:
  foot_forces (12): world-frame ground reaction forces on the body (N).
Output port:
  state (12).
Parameter: foot_positions (12), r_i from the CoM to each foot, world
frame (m), held constant as in the paper.
"""

import numpy as np
from pydrake.math import cos, sin, tan
from pydrake.systems.framework import BasicVector_, LeafSystem_
from pydrake.systems.scalar_conversion import TemplateSystem

from cheetah3.robot.robot_description import GRAVITY

STATE_SIZE = 12


def rotation_from_euler_angles(roll, pitch, yaw):
    """R = Rz(yaw) Ry(pitch) Rx(roll) (eq. 8) for any scalar type."""
    cr, sr, cp, sp, cy, sy = cos(roll), sin(roll), cos(pitch), sin(pitch), cos(yaw), sin(yaw)
    return np.array(
        [
            [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
            [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
            [-sp, cp * sr, cp * cr],
        ]
    )


def _inverse_3x3(matrix):
    """Explicit 3x3 inverse (np.linalg does not take object arrays)."""
    a, b, c = matrix[0]
    d, e, f = matrix[1]
    g, h, i = matrix[2]
    cofactors = np.array(
        [
            [e * i - f * h, c * h - b * i, b * f - c * e],
            [f * g - d * i, a * i - c * g, c * d - a * f],
            [d * h - e * g, b * g - a * h, a * e - b * d],
        ]
    )
    return cofactors / (a * cofactors[0, 0] + b * cofactors[1, 0] + c * cofactors[2, 0])


@TemplateSystem.define("SingleRigidBodyDynamics_")
def SingleRigidBodyDynamics_(T):
    class Impl(LeafSystem_[T]):
        def _construct(self, mass, inertia_body, foot_positions, converter=None):
            LeafSystem_[T].__init__(self, converter)
            self.mass = float(mass)
            self.inertia_body = np.asarray(inertia_body, dtype=float)
            self.foot_positions = np.asarray(foot_positions, dtype=float).reshape(-1, 3)
            self._num_feet = len(self.foot_positions)
            state_index = self.DeclareContinuousState(STATE_SIZE)
            self._forces = self.DeclareVectorInputPort("foot_forces", 3 * self._num_feet)
            self._foot_parameter = self.DeclareNumericParameter(BasicVector_[T](self.foot_positions.ravel()))
            self.DeclareStateOutputPort("state", state_index)

        def _construct_copy(self, other, converter=None):
            Impl._construct(self, other.mass, other.inertia_body, other.foot_positions, converter=converter)

        def DoCalcTimeDerivatives(self, context, derivatives):
            x = context.get_continuous_state_vector().CopyToVector()
            forces = self._forces.Eval(context).reshape(self._num_feet, 3)
            feet = context.get_numeric_parameter(self._foot_parameter).CopyToVector()
            feet = feet.reshape(self._num_feet, 3)
            roll, pitch, yaw = x[0], x[1], x[2]
            omega, velocity = x[6:9], x[9:12]
            rotation = rotation_from_euler_angles(roll, pitch, yaw)
            inertia_world = rotation @ self.inertia_body @ rotation.T  # eq. 14
            torque = sum(np.cross(feet[i], forces[i]) for i in range(self._num_feet))
            # eq. 6 with d/dt(I w) = I wdot + w x (I w)
            omega_dot = _inverse_3x3(inertia_world) @ (torque - np.cross(omega, inertia_world @ omega))
            acceleration = forces.sum(axis=0) / self.mass + np.array([0.0, 0.0, -GRAVITY])  # eq. 5
            # eq. 10: Euler-angle rates from the world angular velocity
            cy, sy, cp = cos(yaw), sin(yaw), cos(pitch)
            euler_rates = np.array(
                [
                    (cy * omega[0] + sy * omega[1]) / cp,
                    -sy * omega[0] + cy * omega[1],
                    cy * tan(pitch) * omega[0] + sy * tan(pitch) * omega[1] + omega[2],
                ]
            )
            derivatives.get_mutable_vector().SetFromVector(
                np.concatenate([euler_rates, velocity, omega_dot, acceleration])
            )

    return Impl


SingleRigidBodyDynamics = SingleRigidBodyDynamics_[None]
