"""StandingController: stance control of all four feet (eq. 4) with the
forces of the MPC's unconstrained law (cheetah3.linearization.interior_feedback), as a
stateless system that converts to AutoDiffXd, for linearisation builds.

It reads the state of a MultibodyPlant whose base is an RpyFloatingJoint
(q = [roll, pitch, yaw, x, y, z, 12 joints], v = [Euler-angle rates, xyz
rates, 12 joint rates]) and computes, with the plant's own kinematics:

  f = f_ref - K (x_srb - x_srb,ref)        the MPC's first-step forces
  tau = -J^T f + G                         eq. 4 plus leg gravity

Input ports:
  plant_state (36).
  force_perturbation (12, only with force_input=True): added to f, for
    linearising with respect to the foot forces (N, world frame).
Output ports:
  actuation (12): for the plant's actuation input (N m).
  srb_state (13): the single-rigid-body state x_srb the law feeds back.
"""

import numpy as np
from pydrake.math import cos, sin
from pydrake.multibody.tree import JacobianWrtVariable
from pydrake.systems.framework import LeafSystem_
from pydrake.systems.scalar_conversion import TemplateSystem

from cheetah3.linearization.single_rigid_body_system import rotation_from_euler_angles
from cheetah3.robot.robot_description import FOOT_FRAME_NAMES, GRAVITY


def _world_angular_velocity(rpy, rates):
    """omega from Z-Y-X Euler-angle rates (eq. 9)."""
    _, pitch, yaw = rpy
    cp, sp, cy, sy = cos(pitch), sin(pitch), cos(yaw), sin(yaw)
    return np.array(
        [
            cp * cy * rates[0] - sy * rates[1],
            cp * sy * rates[0] + cy * rates[1],
            -sp * rates[0] + rates[2],
        ]
    )


def single_rigid_body_state(x, num_positions: int, center_of_mass):
    """The 13-state the MPC feeds back (Euler angles, CoM position, world
    angular velocity, CoM velocity, gravity state) from the state x of a
    plant with an RPY base; center_of_mass in the body frame (m). For float
    and AutoDiffXd."""
    q, v = x[:num_positions], x[num_positions:]
    rpy, position = q[0:3], q[3:6]
    rotation = rotation_from_euler_angles(rpy[0], rpy[1], rpy[2])
    omega = _world_angular_velocity(rpy, v[0:3])
    offset = rotation @ center_of_mass
    return np.concatenate([rpy, position + offset, omega, v[3:6] + np.cross(omega, offset), [-GRAVITY]])


@TemplateSystem.define("StandingController_")
def StandingController_(T):
    class Impl(LeafSystem_[T]):
        def _construct(self, plant, gain, force_offset, center_of_mass, force_input=False, converter=None):
            """plant: the double MultibodyPlant (RPY base); gain: K (12 x 13);
            force_offset: f applied at the SRB state 0, i.e. K_ref x_ref (12);
            center_of_mass: CoM in the body frame (m); force_input: declare
            the force_perturbation input."""
            LeafSystem_[T].__init__(self, converter)
            self._plant_double = plant
            self._plant = plant if T is float else plant.ToScalarType[T]()
            self._context = self._plant.CreateDefaultContext()
            self.gain = np.asarray(gain, dtype=float)
            self.force_offset = np.asarray(force_offset, dtype=float)
            self.center_of_mass = np.asarray(center_of_mass, dtype=float)
            self.force_input = bool(force_input)
            self._feet = [self._plant.GetFrameByName(name) for name in FOOT_FRAME_NAMES]
            self._selection = self._plant_double.MakeActuationMatrix().T  # u = B^T tau
            nx = plant.num_multibody_states()
            self._state = self.DeclareVectorInputPort("plant_state", nx)
            self._perturbation = self.DeclareVectorInputPort("force_perturbation", 12) if force_input else None
            # Prerequisites given, so that Drake's feedthrough check does not
            # evaluate the law symbolically (on the ANYmal's 30 welded links
            # that did not finish in 10 minutes).
            inputs = [port for port in (self._state, self._perturbation) if port is not None]
            self.DeclareVectorOutputPort(
                "actuation", plant.num_actuators(), self._calc_actuation, {port.ticket() for port in inputs}
            )
            self.DeclareVectorOutputPort("srb_state", 13, self._calc_srb_state, {self._state.ticket()})

        def _construct_copy(self, other, converter=None):
            Impl._construct(
                self,
                other._plant_double,
                other.gain,
                other.force_offset,
                other.center_of_mass,
                other.force_input,
                converter=converter,
            )

        def _srb_state(self, x):
            return single_rigid_body_state(x, self._plant.num_positions(), self.center_of_mass)

        def _calc_srb_state(self, context, output):
            output.SetFromVector(self._srb_state(self._state.Eval(context)))

        def _calc_actuation(self, context, output):
            plant = self._plant
            x = self._state.Eval(context)
            forces = self.force_offset - self.gain @ self._srb_state(x)
            if self._perturbation is not None:
                forces = forces + self._perturbation.Eval(context)
            forces = forces.reshape(4, 3)
            plant.SetPositionsAndVelocities(self._context, x)
            world = plant.world_frame()
            generalized = -plant.CalcGravityGeneralizedForces(self._context)
            for foot, force in zip(self._feet, forces):
                jacobian = plant.CalcJacobianTranslationalVelocity(
                    self._context, JacobianWrtVariable.kV, foot, np.zeros(3), world, world
                )
                generalized = generalized - jacobian.T @ force
            output.SetFromVector(self._selection @ generalized)

    return Impl


StandingController = StandingController_[None]
