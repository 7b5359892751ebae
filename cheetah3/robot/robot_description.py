"""The robot description: every physical number the controller needs, read
from the model file (URDF) with Pinocchio, never restated as constants.

Leg order and joint order are defined here once for the whole code base:
legs FR, FL, HR, HL (0..3), each with joints abad, hip, knee; the 12-vector of
joint quantities is ordered leg-major, ``[FR_abad, FR_hip, FR_knee, FL_abad,
...]``. Sign conventions are those of the model file (see
``models/generate_mit_urdf.py``): abad about +x, hip and knee about -y.
"""

from __future__ import annotations

import dataclasses
import xml.etree.ElementTree as ElementTree
from collections.abc import Sequence
from pathlib import Path

import numpy as np
import pinocchio

from cheetah3.robot.canonical_urdf import canonical_urdf
from cheetah3.robot.robot_file import RobotFile, RobotFileError, load_robot_file

LEG_NAMES: tuple[str, ...] = ("FR", "FL", "HR", "HL")
LEG_JOINT_NAMES: tuple[str, ...] = ("abad", "hip", "knee")
NUM_LEGS = 4
NUM_JOINTS = 12
JOINT_NAMES: tuple[str, ...] = tuple(f"{leg}_{joint}" for leg in LEG_NAMES for joint in LEG_JOINT_NAMES)
FOOT_FRAME_NAMES: tuple[str, ...] = tuple(f"{leg}_foot" for leg in LEG_NAMES)
BODY_LINK_NAME = "body"
GRAVITY = 9.81
# a robot that names no standing height stands with each foot's centre this
# part of its leg's full length (thigh + shank) below its hip joint
# (standing_body_height): the Cheetah 3's, 0.45 m less its 0.02 m foot
# radius, is 0.63 of its 0.687 m legs
STANDING_LEG_EXTENSION = 0.63

_DRAKE_NAMESPACE = "{http://drake.mit.edu}"


class ModelError(ValueError):
    """The model file lacks something the controller needs."""


@dataclasses.dataclass(frozen=True)
class RobotDescription:
    """Physical description of a quadruped, read from its URDF.

    Attributes (SI units, body frame unless named otherwise):
      urdf_path: the model file.
      total_mass: mass of the whole robot (kg).
      body_mass: mass of the body link and what is welded to it (kg).
      abad_positions: (4, 3) ab/ad joint origins.
      hip_positions: (4, 3) hip (pitch) joint origins at zero ab/ad angle.
      leg_plane_origins: (4, 3) where each leg's sagittal plane meets its hip
        axis: the hip joint's x and z and the foot's y at q = 0 (the hip's
        own y but for a leg with lateral offsets, as Solo12's 45 mm and the
        ANYmal's 113 mm); the nominal footholds lie below them.
      thigh_length, shank_length: hip-to-knee and knee-to-foot distances in
        the leg's sagittal plane (m).
      foot_radius: radius of the foot sphere (m); the foot point is its centre.
      body_size: length, width, height of the body's collision box (m).
      joint_lower_limits, joint_upper_limits: (12,) position limits (rad).
      effort_limits: (12,) joint torque limits (N m).
      velocity_limits: (12,) joint speed limits (rad/s).
      rotor_inertias, gear_ratios: (12,) from drake:rotor_inertia and
        drake:gear_ratio; the reflected inertia is rotor_inertia * gear_ratio^2.
      name: the robot's name (its robot file's, models/robots/NAME.yaml).
      nominal_body_height: the height of the body origin when standing (m),
        from the robot file, else standing_body_height's rule.
      thigh_vectors, shank_vectors: (4, 2) hip to knee and knee to foot in
        the leg's sagittal plane (x, z) at q = 0 (the ANYmal's shank points
        0.088 m forward or back of straight down; the other robots' legs
        point straight down).
      knee_directions: (4,) per leg, +1 where the knee bends behind the foot
        (a positive knee angle, as the Cheetah 3's), -1 where it bends in
        front of it (Solo12's hind legs).
      joint_axes: (12, 3) each joint's axis in the body frame at q = 0
        (canonical: abad +x, hip and knee -y; from_robot holds a robot to it).
    """

    urdf_path: Path
    total_mass: float
    body_mass: float
    abad_positions: np.ndarray
    hip_positions: np.ndarray
    leg_plane_origins: np.ndarray
    thigh_length: float
    shank_length: float
    foot_radius: float
    body_size: tuple[float, float, float]
    joint_lower_limits: np.ndarray
    joint_upper_limits: np.ndarray
    effort_limits: np.ndarray
    velocity_limits: np.ndarray
    rotor_inertias: np.ndarray
    gear_ratios: np.ndarray
    name: str = "robot"
    nominal_body_height: float = 0.0
    knee_directions: np.ndarray = dataclasses.field(default_factory=lambda: np.ones(NUM_LEGS))
    thigh_vectors: np.ndarray | None = None
    shank_vectors: np.ndarray | None = None
    joint_axes: np.ndarray | None = None

    @property
    def reflected_inertias(self) -> np.ndarray:
        """(12,) rotor inertia reflected through the gearbox (kg m^2)."""
        return self.rotor_inertias * self.gear_ratios**2

    @classmethod
    def from_robot(cls, robot: str | RobotFile) -> RobotDescription:
        """The description of a robot of models/robots/ (a name, a robot
        file's path, or a loaded RobotFile), from its canonical URDF."""
        robot_file = robot if isinstance(robot, RobotFile) else load_robot_file(robot)
        knees = None  # from the knees' limits
        if robot_file.knees_forward is not None:
            knees = np.array([-1.0 if leg in robot_file.knees_forward else 1.0 for leg in LEG_NAMES])
        path = canonical_urdf(robot_file)
        try:
            description = cls.from_urdf(path, robot_file.name, robot_file.nominal_body_height, knees)
        except (RuntimeError, ValueError) as error:  # Pinocchio's, and a model lacking a part
            said = str(error).strip().splitlines()[0] if str(error).strip() else type(error).__name__
            raise ModelError(f"robot {robot_file.name}: urdf: {said}") from None
        _check_canonical_axes(description, robot_file)
        _check_knee_directions(description, robot_file)
        return description

    @classmethod
    def from_urdf(
        cls,
        urdf_path: str | Path,
        name: str | None = None,
        nominal_body_height: float | None = None,
        knee_directions: np.ndarray | None = None,
    ) -> RobotDescription:
        """Reads the description from a canonical URDF; raises ModelError on
        a missing part. knee_directions (4,): None takes -1 for a leg whose
        knee cannot bend to positive angles (upper limit <= 0), else +1."""
        urdf_path = Path(urdf_path)
        if not urdf_path.is_file():
            raise ModelError(f"robot model {urdf_path} does not exist")
        model = build_leg_model(urdf_path)
        data = model.createData()
        q_zero = np.zeros(model.nq)
        pinocchio.forwardKinematics(model, data, q_zero)
        pinocchio.updateFramePlacements(model, data)
        joint_ids = _pinocchio_joint_ids(model)

        def joint_origin(name: str) -> np.ndarray:
            return data.oMi[model.getJointId(name)].translation.copy()

        abad = np.array([joint_origin(f"{leg}_abad") for leg in LEG_NAMES])
        hip = np.array([joint_origin(f"{leg}_hip") for leg in LEG_NAMES])
        knee = np.array([joint_origin(f"{leg}_knee") for leg in LEG_NAMES])
        foot = np.array([data.oMf[model.getFrameId(name)].translation for name in FOOT_FRAME_NAMES])
        # in the sagittal plane (x, z) of the leg at q = 0: an offset along
        # the hip and knee axes (y; the Mini Cheetah's 4 mm foot offset) is
        # not part of the planar leg
        thigh_vectors = (knee - hip)[:, [0, 2]]
        shank_vectors = (foot - knee)[:, [0, 2]]
        thigh_lengths = np.linalg.norm(thigh_vectors, axis=1)
        shank_lengths = np.linalg.norm(shank_vectors, axis=1)
        if np.ptp(thigh_lengths) > 1e-9 or np.ptp(shank_lengths) > 1e-9:
            raise ModelError(f"{urdf_path}: the four legs have different link lengths")

        idx_q = [model.joints[i].idx_q for i in joint_ids]
        joint_axes = np.array([data.oMi[i].rotation @ _local_axis(model.joints[i]) for i in joint_ids])
        rotor_inertias, gear_ratios = _read_transmissions(urdf_path)
        free_model = pinocchio.buildModelFromUrdf(str(urdf_path), pinocchio.JointModelFreeFlyer())
        body_mass = free_model.inertias[1].mass
        foot_radius = float(_read_collision_shape(urdf_path, FOOT_FRAME_NAMES[0], "sphere").get("radius"))
        lower, upper = model.lowerPositionLimit[idx_q].copy(), model.upperPositionLimit[idx_q].copy()
        if knee_directions is None:
            knee_directions = np.where(upper[2::3] <= 0.0, -1.0, 1.0)
        if nominal_body_height is None:
            nominal_body_height = standing_body_height(
                hip[:, 2], float(thigh_lengths[0] + shank_lengths[0]), foot_radius
            )
        return cls(
            urdf_path=urdf_path,
            total_mass=float(sum(inertia.mass for inertia in free_model.inertias)),
            body_mass=float(body_mass),
            abad_positions=abad,
            hip_positions=hip,
            leg_plane_origins=np.column_stack([hip[:, 0], foot[:, 1], hip[:, 2]]),
            thigh_length=float(thigh_lengths[0]),
            shank_length=float(shank_lengths[0]),
            foot_radius=foot_radius,
            body_size=tuple(
                float(v) for v in _read_collision_shape(urdf_path, BODY_LINK_NAME, "box").get("size").split()
            ),
            joint_lower_limits=lower,
            joint_upper_limits=upper,
            effort_limits=model.effortLimit[idx_q].copy(),
            velocity_limits=model.velocityLimit[idx_q].copy(),
            rotor_inertias=rotor_inertias,
            gear_ratios=gear_ratios,
            name=urdf_path.stem if name is None else name,
            nominal_body_height=float(nominal_body_height),
            knee_directions=knee_directions,
            thigh_vectors=thigh_vectors,
            shank_vectors=shank_vectors,
            joint_axes=joint_axes,
        )

    def standing_joint_positions(self, body_height: float) -> np.ndarray:
        """(12,) joint angles that put each foot straight below its hip joint
        with the foot sphere touching flat ground `body_height` below the body
        origin (planar two-link inverse kinematics on the legs' sagittal link
        vectors; each knee bent the way of its leg's knee_directions)."""
        q = np.zeros(NUM_JOINTS)
        for leg in range(NUM_LEGS):
            t, s = self.thigh_vectors[leg], self.shank_vectors[leg]
            reach = body_height - self.foot_radius + self.hip_positions[leg, 2]
            # |t + R(k) s|^2 = |t|^2 + |s|^2 + 2 (A cos k + B sin k), R about -y
            a, b = t @ s, t[1] * s[0] - t[0] * s[1]
            cosine = (reach**2 - t @ t - s @ s) / (2.0 * np.hypot(a, b))
            if not -1.0 < cosine < 1.0:
                raise ValueError(f"body height {body_height} m is out of the legs' reach")
            knee = np.arctan2(b, a) + self.knee_directions[leg] * np.arccos(cosine)
            foot = t + _sagittal_rotation(knee) @ s
            # the hip turns the foot's direction to straight down
            q[3 * leg + 1 : 3 * leg + 3] = -np.arctan2(foot[0], -foot[1]), knee
        return q

    def leg_reach(self, knee: float) -> float:
        """The hip-to-foot distance (m) in the sagittal plane at a knee angle
        (rad), the shortest of the four legs (each bent its own way)."""
        reaches = [
            np.linalg.norm(t + _sagittal_rotation(direction * knee) @ s)
            for t, s, direction in zip(self.thigh_vectors, self.shank_vectors, self.knee_directions)
        ]
        return float(min(reaches))


# the canonical joint axes in the body frame (abad, hip, knee), and their names
CANONICAL_AXES = (np.array([1.0, 0.0, 0.0]), np.array([0.0, -1.0, 0.0]), np.array([0.0, -1.0, 0.0]))
_AXIS_NAMES = ("+x", "-y", "-y")


def _local_axis(joint: pinocchio.JointModel) -> np.ndarray:
    """A revolute joint's axis in its own frame."""
    principal = {"JointModelRX": (1.0, 0.0, 0.0), "JointModelRY": (0.0, 1.0, 0.0), "JointModelRZ": (0.0, 0.0, 1.0)}
    name = joint.shortname()
    return np.array(principal[name]) if name in principal else np.asarray(joint.extract().axis, dtype=float)


def _check_canonical_axes(description: RobotDescription, robot: RobotFile) -> None:
    """RobotFileError (one line) where a joint of the canonical copy does not
    turn about its canonical axis: reversed (naming the joint_signs that
    turn every joint right) or off the body's axes altogether."""
    alignment = np.array([axis @ CANONICAL_AXES[i % 3] for i, axis in enumerate(description.joint_axes)])
    alignment = alignment.reshape(NUM_LEGS, 3)
    if np.all(alignment > 0.99):
        return
    leg, joint = (int(i) for i in np.argwhere(alignment <= 0.99)[0])
    leg_name, joint_name = LEG_NAMES[leg], LEG_JOINT_NAMES[joint]
    urdf_axis = description.joint_axes[3 * leg + joint] * robot.joint_sign(leg_name, joint_name)
    which = f"the {leg_name} {joint_name} joint ({robot.urdf_joint(leg_name, joint_name)!r})"
    if np.any(np.abs(alignment) < 0.99):
        raise RobotFileError(
            f"robot {robot.name}: joints: {which} turns about {np.round(urdf_axis, 3).tolist()} in the body frame "
            f"at q = 0; the controller needs it about {_AXIS_NAMES[joint]} or its opposite"
        )
    needed = {
        name: [int(robot.joint_sign(name, j) * np.sign(alignment[i, k])) for k, j in enumerate(LEG_JOINT_NAMES)]
        for i, name in enumerate(LEG_NAMES)
    }
    if all(signs == needed["FR"] for signs in needed.values()):
        given = str(needed["FR"])
    else:
        given = "{" + ", ".join(f"{name}: {signs}" for name, signs in needed.items()) + "}"
    raise RobotFileError(
        f"robot {robot.name}: joint_signs: {which} turns about {_axis_name(urdf_axis)} in the body frame, "
        f"the canonical {joint_name} about {_AXIS_NAMES[joint]}; joint_signs: {given} turns every joint so"
    )


def _check_knee_directions(description: RobotDescription, robot: RobotFile) -> None:
    """RobotFileError (one line) where a knee's canonical limits do not let
    it bend the way its leg's knee_directions says."""
    for leg, direction in enumerate(description.knee_directions):
        lower, upper = description.joint_lower_limits[3 * leg + 2], description.joint_upper_limits[3 * leg + 2]
        if (direction > 0 and upper <= 0.0) or (direction < 0 and lower >= 0.0):
            way = "in front of" if direction > 0 else "behind"
            fix = "add it to" if direction > 0 else "take it out of"
            raise RobotFileError(
                f"robot {robot.name}: knees_forward: the {LEG_NAMES[leg]} knee's limits [{lower:.3g}, {upper:.3g}] rad "
                f"bend it {way} the foot only; {fix} knees_forward"
            )


def _axis_name(axis: np.ndarray) -> str:
    """ "+x", "-y", ... for an axis along the body's axes."""
    index = int(np.argmax(np.abs(axis)))
    return f"{'+' if axis[index] > 0 else '-'}{'xyz'[index]}"


def standing_body_height(hip_heights: np.ndarray, leg_length: float, foot_radius: float) -> float:
    """The standing-height rule, for a robot whose file names no standing
    height: the body origin's height (m) above flat ground that puts each
    foot's centre STANDING_LEG_EXTENSION of the leg's length (thigh +
    shank, m) below its hip joint, the foot spheres (radius m) on the
    ground. `hip_heights` (4,): the hip joints' heights in the body frame at
    q = 0 (m; negative below the body origin), averaged over the legs."""
    return float(-np.mean(hip_heights) + foot_radius + STANDING_LEG_EXTENSION * leg_length)


def standing_joint_torques(description: RobotDescription) -> np.ndarray:
    """(12,) the joint torques (N m, canonical order) that hold the robot
    standing still at its nominal height: each foot straight below its hip
    (standing_joint_positions) carrying a quarter of the robot's weight,
    the legs' own weight included."""
    model = build_leg_model(description.urdf_path)
    data = model.createData()
    order = pinocchio_permutation(model)
    q = np.zeros(model.nq)
    q[order] = description.standing_joint_positions(description.nominal_body_height)
    pinocchio.computeJointJacobians(model, data, q)
    pinocchio.updateFramePlacements(model, data)
    torques = pinocchio.computeGeneralizedGravity(model, data, q).copy()
    ground_force = np.array([0.0, 0.0, description.total_mass * GRAVITY / NUM_LEGS])
    for foot in FOOT_FRAME_NAMES:
        jacobian = pinocchio.getFrameJacobian(model, data, model.getFrameId(foot), pinocchio.LOCAL_WORLD_ALIGNED)
        torques -= jacobian[:3].T @ ground_force
    return torques[order]


def _sagittal_rotation(angle: float) -> np.ndarray:
    """(2, 2) rotation of (x, z) vectors by `angle` about -y: a positive angle
    swings a downward vector forward, (0, -1) to (sin, -cos)."""
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, -s], [s, c]])


def build_leg_model(urdf_path: str | Path) -> pinocchio.Model:
    """The fixed-base Pinocchio model of the legs (the body is the root), with
    the reflected rotor inertias as joint armature."""
    model = pinocchio.buildModelFromUrdf(str(urdf_path))
    missing = [name for name in JOINT_NAMES if not model.existJointName(name)]
    missing += [name for name in FOOT_FRAME_NAMES if not model.existFrame(name)]
    if missing:
        raise ModelError(f"{urdf_path}: missing joints or frames {missing}")
    rotor_inertias, gear_ratios = _read_transmissions(urdf_path)
    for i, joint_id in enumerate(_pinocchio_joint_ids(model)):
        model.armature[model.joints[joint_id].idx_v] = rotor_inertias[i] * gear_ratios[i] ** 2
    return model


def pinocchio_permutation(model: pinocchio.Model) -> np.ndarray:
    """Index array p with ``q_canonical = q_pinocchio[p]`` (and so
    ``q_pinocchio[p] = q_canonical``) for the leg model's 12 joints."""
    return np.array([model.joints[joint_id].idx_q for joint_id in _pinocchio_joint_ids(model)])


def _pinocchio_joint_ids(model: pinocchio.Model) -> list[int]:
    return [model.getJointId(name) for name in JOINT_NAMES]


def _read_transmissions(urdf_path: Path) -> tuple[np.ndarray, np.ndarray]:
    """Rotor inertia and gear ratio per joint from the drake: actuator tags."""
    root = ElementTree.parse(urdf_path).getroot()
    rotor = dict.fromkeys(JOINT_NAMES, 0.0)
    gear = dict.fromkeys(JOINT_NAMES, 1.0)
    for transmission in root.iter("transmission"):
        joint = transmission.find("joint")
        actuator = transmission.find("actuator")
        if joint is None or actuator is None or joint.get("name") not in rotor:
            continue
        for tag, table in (("rotor_inertia", rotor), ("gear_ratio", gear)):
            element = actuator.find(f"{_DRAKE_NAMESPACE}{tag}")
            if element is not None:
                table[joint.get("name")] = float(element.get("value"))
    return np.array([rotor[n] for n in JOINT_NAMES]), np.array([gear[n] for n in JOINT_NAMES])


def _read_collision_shape(urdf_path: Path, link_name: str, shape: str) -> ElementTree.Element:
    """The <shape> element of a link's collision geometry."""
    root = ElementTree.parse(urdf_path).getroot()
    for link in root.iter("link"):
        if link.get("name") == link_name:
            element = link.find(f"collision/geometry/{shape}")
            if element is not None:
                return element
    raise ModelError(f"{urdf_path}: link {link_name} has no collision {shape}")


@dataclasses.dataclass(frozen=True)
class CompositeRigidBody:
    """The whole robot lumped into one rigid body at a joint configuration:
    mass (kg), centre of mass in the body frame (m) and rotational inertia
    about that centre, in body axes (kg m^2)."""

    mass: float
    center_of_mass: np.ndarray
    inertia: np.ndarray


def composite_rigid_body(description: RobotDescription, joint_positions: np.ndarray) -> CompositeRigidBody:
    """Lumps the model into the single rigid body of the MPC (Sec. III), with
    the body frame at the world origin and the legs at `joint_positions`."""
    model = pinocchio.buildModelFromUrdf(str(description.urdf_path), pinocchio.JointModelFreeFlyer())
    data = model.createData()
    q = pinocchio.neutral(model)
    for i, name in enumerate(JOINT_NAMES):
        q[model.joints[model.getJointId(name)].idx_q] = joint_positions[i]
    pinocchio.ccrba(model, data, q, np.zeros(model.nv))
    com = pinocchio.centerOfMass(model, data, q)
    return CompositeRigidBody(mass=float(data.Ig.mass), center_of_mass=com.copy(), inertia=data.Ig.inertia.copy())


def planted_rigid_body(
    description: RobotDescription, joint_positions: np.ndarray, planted: Sequence[bool] = (True,) * 4
) -> CompositeRigidBody:
    """The rigid body that the stance forces turn when the `planted` feet
    (all four by default) stay where they are: the whole robot's kinetic
    energy over the body's motion with each planted leg's joints following
    it (q_dot = -J_q^-1 J_b v_b, the foot at rest) and the other legs
    turning with the body, as if welded (their joints held), the reflected
    rotor inertias included. Its rotational inertia is the one a pure moment
    on the body meets (the Schur complement of the translational block: the
    body's CoM left free to move as the legs make it); mass and centre of
    mass are the composite body's. With no foot planted it is the composite
    body's inertia.

    It differs from composite_rigid_body where the legs carry much of the
    mass below the body: the composite body turns them with it, as if
    welded, while planted legs hang from their ab/ad axes and barely roll.
    The Go1's roll inertia is 0.053 kg m^2 planted, 0.130 composite (its
    legs are 58 % of its mass); the Cheetah 3's 0.82 and 1.20."""
    composite = composite_rigid_body(description, joint_positions)
    model = pinocchio.buildModelFromUrdf(str(description.urdf_path), pinocchio.JointModelFreeFlyer())
    data = model.createData()
    q = pinocchio.neutral(model)
    joint_ids = _pinocchio_joint_ids(model)
    columns = [model.joints[joint_id].idx_v for joint_id in joint_ids]
    for i, joint_id in enumerate(joint_ids):
        q[model.joints[joint_id].idx_q] = joint_positions[i]
    mass_matrix = pinocchio.crba(model, data, q)
    mass_matrix = np.triu(mass_matrix) + np.triu(mass_matrix, 1).T
    mass_matrix[columns, columns] += description.reflected_inertias
    pinocchio.computeJointJacobians(model, data, q)
    pinocchio.updateFramePlacements(model, data)
    # body twist (local frame at the body origin: linear, angular) -> all velocities
    follow = np.zeros((model.nv, 6))
    follow[:6] = np.eye(6)
    for leg, foot in enumerate(FOOT_FRAME_NAMES):
        if not planted[leg]:
            continue
        jacobian = pinocchio.getFrameJacobian(model, data, model.getFrameId(foot), pinocchio.LOCAL_WORLD_ALIGNED)[:3]
        leg_columns = columns[3 * leg : 3 * leg + 3]
        follow[leg_columns] = -np.linalg.solve(jacobian[:, leg_columns], jacobian[:, :6])
    body_inertia = follow.T @ mass_matrix @ follow  # 6 x 6 at the body origin
    linear, coupling, angular = body_inertia[:3, :3], body_inertia[3:, :3], body_inertia[3:, 3:]
    inertia = angular - coupling @ np.linalg.solve(linear, coupling.T)
    return CompositeRigidBody(composite.mass, composite.center_of_mass, 0.5 * (inertia + inertia.T))
