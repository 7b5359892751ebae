"""MujocoPlant: the robot on its terrain simulated by MuJoCo, as a Drake
LeafSystem stepping at the plant's time step.

A run is a function of its Drake context: everything MuJoCo's step reads is
discrete state (qpos, qvel and the constraint solver's warm start), copied
into one MjData before each mj_step and out of it after, so that one built
diagram run twice, or a cloned context, gives the same run bit for bit. The
MjData is scratch memory of the system, not state.

Conventions, as Drake's state vector (cheetah3.signals RobotStateVector):
MuJoCo's free joint holds the body's position and (w, x, y, z) quaternion,
and its velocity as the origin's linear velocity in world axes then the
angular velocity in *body* axes; the robot state holds the angular velocity
in world axes (R w_B), as Drake's QuaternionFloatingJoint does.

Input ports:
  joint_torques (12): joint torques (N m, canonical order), clipped to the
    URDF's effort limits as Drake's plant clips its actuation.
  applied_spatial_force (abstract list[ExternallyAppliedSpatialForce]; only
    with `pushes`): wrenches on the robot's body (world frame, at the point
    p_BoBq_B of the body frame), as MultibodyPlant's port of that name
    takes them from diagrams' BodyWrenchSchedule. Their body_index is not
    read: the body is the only body pushed.
Output ports (each a discrete state group, no Python per read):
  robot_state (37): ground truth, canonical layout.
  body_motion (6): the body's angular velocity (body axes, rad/s) and the
    specific force at its origin (body axes, m/s^2: its acceleration over
    the last step, minus gravity), what an IMU on the body senses.
  foot_contacts (24): the contact force of the ground (terrain and debris)
    on each foot over the last step that ended at a multiple of
    `contact_period` (world frame, N; (4, 3)), then each
    foot's contact point (world frame, m; NaN where it touches nothing), as
    diagrams.contact_logger's FootContacts.
"""

from __future__ import annotations

import mujoco
import numpy as np
from pydrake.common.value import Value
from pydrake.multibody.plant import ExternallyAppliedSpatialForce
from pydrake.systems.framework import LeafSystem

from cheetah3.diagrams.mujoco_world import MujocoWorld
from cheetah3.robot.robot_description import GRAVITY, NUM_JOINTS, NUM_LEGS
from cheetah3.robot.robot_state import (
    ANGULAR_VELOCITY,
    JOINT_POSITIONS,
    JOINT_VELOCITIES,
    LINEAR_VELOCITY,
    POSITION,
    QUATERNION,
    rotation_from_quaternion,
)
from cheetah3.state_groups import DeclaresState
from cheetah3.witness_functions import WithoutWitnessFunctions

BODY_MOTION_SIZE = 6
# discrete state groups, and what they hold (cheetah3.state_groups): MuJoCo's
# [qpos; qvel; qacc_warmstart], the robot state of it and the body's motion
# over the last step (the plant's state), the last contacts (for logs)
MUJOCO_STATE, ROBOT_STATE, BODY_MOTION, FOOT_CONTACTS = range(4)
STATE_GROUPS = (
    ("mujoco_state", "plant"),
    ("robot_state", "plant"),
    ("body_motion", "plant"),
    ("foot_contacts", "record"),
)


class MujocoPlant(DeclaresState, WithoutWitnessFunctions, LeafSystem):
    """See the module docstring. `world`: the compiled model
    (diagrams.mujoco_world); `initial_qpos`: the default state's positions
    (at rest); `effort_limits` (12, N m, canonical order); `pushes`: with
    the applied_spatial_force input; `contact_period` (s): foot_contacts
    is worked out on the steps that end at a multiple of it (a run's log
    period: what its logger samples), else every step."""

    def __init__(
        self,
        world: MujocoWorld,
        initial_qpos: np.ndarray,
        effort_limits: np.ndarray,
        pushes: bool = False,
        contact_period: float | None = None,
    ):
        super().__init__()
        self.world = world
        model = world.model
        self._model = model
        self._data = mujoco.MjData(model)
        self._nq, self._nv = model.nq, model.nv
        self._effort_limits = np.asarray(effort_limits, float)
        self._dt = float(model.opt.timestep)
        self._body_com = model.body_ipos[world.body].copy()  # body frame (m)
        self._gravity = np.array([0.0, 0.0, -GRAVITY])
        free = world.free_qpos
        self._free_position = slice(free, free + 3)
        self._free_quaternion = slice(free + 3, free + 7)
        dof = world.free_dof
        self._linear = slice(dof, dof + 3)
        self._angular = slice(dof + 3, dof + 6)
        nq = model.nq
        # entry of [qpos; qvel] of each robot-state entry (the angular velocity still in body axes)
        self._state_rows = np.concatenate(
            [
                np.arange(free + 3, free + 7),
                np.arange(free, free + 3),
                world.joint_qpos,
                nq + np.arange(dof + 3, dof + 6),
                nq + np.arange(dof, dof + 3),
                nq + world.joint_dof,
            ]
        )
        self._steps_per_contacts = 1 if contact_period is None else max(1, round(contact_period / self._dt))
        self._rotation = np.zeros(9)  # scratch: the body's rotation matrix, row-major
        self._leg_of_body = np.full(model.nbody, -1)
        self._leg_of_body[world.foot_bodies] = np.arange(NUM_LEGS)
        self._torques = self.DeclareVectorInputPort("joint_torques", NUM_JOINTS)
        self._pushes = None
        if pushes:
            self._pushes = self.DeclareAbstractInputPort(
                "applied_spatial_force", Value[list[ExternallyAppliedSpatialForce]]([])
            )
        initial = self.initial_state(initial_qpos)
        groups = [
            self.declare_discrete_state(name, values, meaning)
            for (name, meaning), values in zip(STATE_GROUPS, initial, strict=True)
        ]
        self.DeclarePeriodicDiscreteUpdateEvent(self._dt, 0.0, self._step)
        for name, group in zip(("robot_state", "body_motion", "foot_contacts"), groups[1:]):
            self.DeclareStateOutputPort(name, group)

    def initial_state(self, qpos: np.ndarray) -> list[np.ndarray]:
        """The discrete state groups of the robot at rest at `qpos` (the
        IMU's motion reading the ground's support against gravity)."""
        mujoco_state = np.concatenate([qpos, np.zeros(2 * self._nv)])
        robot_state = self.robot_state(qpos, np.zeros(self._nv))
        motion = np.concatenate([np.zeros(3), rotation_from_quaternion(robot_state[QUATERNION]).T @ -self._gravity])
        contacts = np.zeros((2, NUM_LEGS, 3))
        contacts[1] = np.nan
        return [mujoco_state, robot_state, motion, contacts.ravel()]

    def mujoco_state(self, robot_state: np.ndarray, qpos: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """MuJoCo's (qpos, qvel) of a canonical `robot_state` (37), the rest
        of the world (the debris) at `qpos` and at rest."""
        qpos, qvel = np.array(qpos, float), np.zeros(self._nv)
        quaternion = robot_state[QUATERNION]
        qpos[self._free_position] = robot_state[POSITION]
        qpos[self._free_quaternion] = quaternion
        qpos[self.world.joint_qpos] = robot_state[JOINT_POSITIONS]
        qvel[self._linear] = robot_state[LINEAR_VELOCITY]
        qvel[self._angular] = rotation_from_quaternion(quaternion).T @ robot_state[ANGULAR_VELOCITY]
        qvel[self.world.joint_dof] = robot_state[JOINT_VELOCITIES]
        return qpos, qvel

    def robot_state(self, qpos: np.ndarray, qvel: np.ndarray) -> np.ndarray:
        """The canonical robot state (37) of MuJoCo's (qpos, qvel)."""
        mujoco_state = np.concatenate([qpos, qvel])
        return self._robot_state(mujoco_state, rotation_from_quaternion(qpos[self._free_quaternion]))

    def robot_state_of(self, context) -> np.ndarray:
        """The canonical robot state (37) held in this system's `context`."""
        return context.get_discrete_state(ROBOT_STATE).get_value().copy()

    def set_robot_state(self, context, robot_state: np.ndarray) -> None:
        """Puts the robot in this system's `context` at the canonical
        `robot_state` (37): its entries of MuJoCo's state (the rest of the
        world and the solver's warm start as they were) and the robot_state
        group; body_motion, the last step's, is left as it was."""
        robot_state = np.asarray(robot_state, float)
        rotation = rotation_from_quaternion(robot_state[QUATERNION])
        entries = robot_state.copy()
        entries[ANGULAR_VELOCITY] = rotation.T @ robot_state[ANGULAR_VELOCITY]  # MuJoCo's is in body axes
        mujoco_state = context.get_discrete_state(MUJOCO_STATE).get_value().copy()
        mujoco_state[self._state_rows] = entries
        context.get_mutable_discrete_state(MUJOCO_STATE).SetFromVector(mujoco_state)
        context.get_mutable_discrete_state(ROBOT_STATE).SetFromVector(self._robot_state(mujoco_state, rotation))

    def _robot_state(self, mujoco_state: np.ndarray, rotation: np.ndarray) -> np.ndarray:
        """The robot state of MuJoCo's [qpos; qvel; ...], the body's
        `rotation` (body to world) given."""
        state = mujoco_state[self._state_rows]
        state[ANGULAR_VELOCITY] = rotation @ state[ANGULAR_VELOCITY]  # MuJoCo's is in body axes
        return state

    def _step(self, context, discrete_state) -> None:
        model, data, nq, nv = self._model, self._data, self._nq, self._nv
        stored = context.get_discrete_state(MUJOCO_STATE).get_value()
        data.time = context.get_time()
        data.qpos[:] = stored[:nq]
        data.qvel[:] = stored[nq : nq + nv]
        data.qacc_warmstart[:] = stored[nq + nv :]
        previous_velocity = data.qvel[self._linear].copy()
        data.qfrc_applied[:] = 0.0
        limits = self._effort_limits
        data.qfrc_applied[self.world.joint_dof] = np.minimum(np.maximum(self._torques.Eval(context), -limits), limits)
        data.xfrc_applied[:] = 0.0
        if self._pushes is not None:
            self._apply_pushes(context, stored[self._free_quaternion])
        mujoco.mj_step(model, data)
        mujoco_state = np.concatenate([data.qpos, data.qvel, data.qacc_warmstart])
        discrete_state.set_value(MUJOCO_STATE, mujoco_state)
        mujoco.mju_quat2Mat(self._rotation, data.qpos[self._free_quaternion])
        rotation = self._rotation.reshape(3, 3)
        discrete_state.set_value(ROBOT_STATE, self._robot_state(mujoco_state, rotation))
        acceleration = (data.qvel[self._linear] - previous_velocity) / self._dt
        motion = np.concatenate([data.qvel[self._angular], rotation.T @ (acceleration - self._gravity)])
        discrete_state.set_value(BODY_MOTION, motion)
        if (round(context.get_time() / self._dt) + 1) % self._steps_per_contacts == 0:
            discrete_state.set_value(FOOT_CONTACTS, self._foot_contacts())

    def _apply_pushes(self, context, quaternion: np.ndarray) -> None:
        """The wrenches of the push input, moved to the body's centre of mass
        (where MuJoCo's xfrc_applied acts)."""
        rotation = rotation_from_quaternion(quaternion)
        wrench = self._data.xfrc_applied[self.world.body]
        for push in self._pushes.Eval(context):
            force = push.F_Bq_W.translational()
            arm = rotation @ (np.asarray(push.p_BoBq_B) - self._body_com)
            wrench[:3] += force
            wrench[3:] += push.F_Bq_W.rotational() + np.cross(arm, force)

    def _foot_contacts(self) -> np.ndarray:
        """The step's contact forces on the feet (see foot_contacts): the
        force part of each foot's external wrench (MuJoCo's cfrc_ext, world
        axes, made from the step's contact forces; no push acts on a foot),
        and where each foot touched."""
        model, data = self._model, self._data
        mujoco.mj_rnePostConstraint(model, data)
        contacts = np.empty((2, NUM_LEGS, 3))
        contacts[0] = data.cfrc_ext[self.world.foot_bodies, 3:]
        contacts[1] = np.nan
        if data.ncon:
            found = data.contact
            legs = self._leg_of_body[model.geom_bodyid[found.geom]]  # (ncon, 2): each geom's foot, or -1
            points = found.pos
            for side in (0, 1):
                touching = legs[:, side] >= 0
                contacts[1, legs[touching, side]] = points[touching]
        return contacts.ravel()


__all__ = ["MujocoPlant", "BODY_MOTION_SIZE"]
