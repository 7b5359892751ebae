"""The robot on its terrain as a MuJoCo model, compiled from the same
canonical URDF that Drake and Pinocchio read (MuJoCo's own URDF import),
with the same terrain (diagrams.terrain), payload and friction as the
MultibodyPlant of diagrams.simulated_robot.

What the URDF import does not carry over, set here:
  * the floating base: MuJoCo welds a URDF's root link to the world, so the
    body gets a free joint (at its link frame, as Drake's floating body);
  * the rotors reflected through the gearboxes (the URDF's drake:rotor_inertia
    and drake:gear_ratio, from which Drake adds I_r N^2 to each joint's
    diagonal inertia): MuJoCo's joint armature, the same term;
  * contact: only robot against terrain and debris (Drake's copy filters
    self-collision), the terrain's friction on every robot and terrain
    geometry (MuJoCo takes the larger of a pair's, Drake combines two equal
    ones to the same value), and the contact model of CONTACT.

Joint damping comes from the URDF's <dynamics damping> as in Drake; the
URDF's visual geometry is discarded (compiler `discardvisual`) and static
links are kept as bodies (`fusestatic` off), so that the feet stay bodies of
their own names.
"""

from __future__ import annotations

import dataclasses
import xml.etree.ElementTree as ElementTree

import mujoco
import numpy as np
from pydrake.math import RollPitchYaw

from cheetah3.diagrams.terrain import Terrain, debris_poses, ground_base_height, terrain_blocks
from cheetah3.robot.robot_description import BODY_LINK_NAME, FOOT_FRAME_NAMES, GRAVITY, JOINT_NAMES, RobotDescription

# Robot geometry collides with the terrain and the debris, never with itself;
# debris with everything (MuJoCo collides a pair when either's contype meets
# the other's conaffinity).
ROBOT_COLLISION = (1, 0)  # (contype, conaffinity)
TERRAIN_COLLISION = (0, 1)
DEBRIS_COLLISION = (1, 1)
PAYLOAD_RADIUS = 0.05  # m: the payload is a solid sphere, as in Drake's plant


@dataclasses.dataclass(frozen=True)
class MujocoContact:
    """MuJoCo's soft-contact parameters, chosen for a 1 ms step.

    solref (time constant 5 ms, critically damped): MuJoCo's guidance is at
    least two steps; with it a standing Cheetah 3's feet sink 0.7 mm (0.2 mm
    on Drake's point contact). solimp: MuJoCo's defaults.
    An elliptic friction cone (Coulomb's circle, as Drake's) with
    impratio 100, as MuJoCo Menagerie's quadruped scenes use: friction
    constraints that hold a planted foot instead of letting it creep.
    The implicit-in-velocity integrator ("implicitfast") treats the joint
    damping implicitly, as Drake's discrete plant does.
    """

    solref: tuple[float, float] = (0.005, 1.0)
    solimp: tuple[float, float, float, float, float] = (0.9, 0.95, 0.001, 0.5, 2.0)
    impratio: float = 100.0
    integrator: int = int(mujoco.mjtIntegrator.mjINT_IMPLICITFAST)
    cone: int = int(mujoco.mjtCone.mjCONE_ELLIPTIC)


CONTACT = MujocoContact()


@dataclasses.dataclass
class MujocoWorld:
    """The compiled model and where the robot's coordinates lie in it:
    `body` (body id), `free_qpos` and `free_dof` (the free joint's first
    qpos and dof address), `joint_qpos` and `joint_dof` (12, canonical
    joint order), `foot_bodies` (4 body ids, FR, FL, HR, HL), `debris_qpos`
    (the first qpos address of each debris box's free joint), and
    `initial_qpos` (the debris at their seeded places, the robot as
    compiled)."""

    model: object  # mujoco.MjModel
    body: int
    free_qpos: int
    free_dof: int
    joint_qpos: np.ndarray
    joint_dof: np.ndarray
    foot_bodies: np.ndarray
    debris_qpos: np.ndarray
    initial_qpos: np.ndarray


def _urdf_for_mujoco(urdf_path) -> str:
    """The canonical URDF's text with MuJoCo's compiler extension: visuals
    discarded, static links kept as bodies, masses and inertias as given
    (none from the geometry: a link without <inertial> is massless, as in
    Drake), except an inertia no body can have (the ANYmal's camera links
    and hatch, which Drake only warns of), which MuJoCo's compiler would
    refuse: moments that break the triangle inequality are balanced by its
    `balanceinertia`, ones not positive raised to a floor."""
    root = ElementTree.parse(urdf_path).getroot()
    for inertia in root.iter("inertia"):
        _make_positive_definite(inertia)
    for old in root.findall("mujoco"):
        root.remove(old)
    extension = ElementTree.SubElement(root, "mujoco")
    ElementTree.SubElement(
        extension,
        "compiler",
        discardvisual="true",
        fusestatic="false",
        balanceinertia="true",
        inertiafromgeom="false",
        strippath="false",
    )
    return ElementTree.tostring(root, encoding="unicode")


INERTIA_AXES = ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")
SMALLEST_PRINCIPAL_MOMENT = 1e-9  # kg m^2: an inertia's floor, where a URDF's is not positive definite


def _make_positive_definite(inertia: ElementTree.Element) -> None:
    """A URDF <inertia> whose principal moments are not all positive (the
    ANYmal's hatch: MuJoCo's compiler refuses it, Drake warns and takes it)
    with those moments raised to SMALLEST_PRINCIPAL_MOMENT, its axes kept."""
    xx, xy, xz, yy, yz, zz = (float(inertia.get(axis, 0.0)) for axis in INERTIA_AXES)
    matrix = np.array([[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]])
    moments, axes = np.linalg.eigh(matrix)
    if moments.min() > 0.0:
        return
    fixed = axes @ np.diag(np.maximum(moments, SMALLEST_PRINCIPAL_MOMENT)) @ axes.T
    for axis, value in zip(INERTIA_AXES, fixed[np.triu_indices(3)]):
        inertia.set(axis, repr(float(value)))


def _quaternion_wxyz(rotation: np.ndarray) -> np.ndarray:
    quaternion = np.zeros(4)
    mujoco.mju_mat2Quat(quaternion, np.asarray(rotation, float).ravel())
    return quaternion


def build_mujoco_world(
    description: RobotDescription,
    time_step: float,
    terrain: Terrain | None = None,
    payload=None,
    contact: MujocoContact = CONTACT,
) -> MujocoWorld:
    """The robot (plus an optional unmodelled `payload`, a diagrams.scenario
    Payload welded to the body) on `terrain` (default flat ground) as a
    MuJoCo model stepping every `time_step` s."""
    terrain = Terrain() if terrain is None else terrain
    spec = mujoco.MjSpec.from_string(_urdf_for_mujoco(description.urdf_path))
    spec.option.timestep = time_step
    spec.option.gravity = [0.0, 0.0, -GRAVITY]
    spec.option.integrator = contact.integrator
    spec.option.cone = contact.cone
    spec.option.impratio = contact.impratio
    friction = [terrain.friction, 0.005, 0.0001]

    def set_contact(geom, collision: tuple[int, int]) -> None:
        geom.contype, geom.conaffinity = collision
        geom.condim = 3
        geom.friction = friction
        geom.solref = contact.solref
        geom.solimp = contact.solimp

    for geom in spec.geoms:
        set_contact(geom, ROBOT_COLLISION)
    body = spec.body(BODY_LINK_NAME)
    body.add_freejoint(name="floating_base")
    for name, armature in zip(JOINT_NAMES, description.reflected_inertias):
        spec.joint(name).armature = float(armature)
    if payload is not None:
        extra = body.add_body(name="payload", pos=list(payload.position))
        extra.explicitinertial = True
        extra.ipos, extra.iquat = [0.0, 0.0, 0.0], [1.0, 0.0, 0.0, 0.0]  # unset, the compiler would move it
        extra.mass = payload.mass
        extra.inertia = [0.4 * payload.mass * PAYLOAD_RADIUS**2] * 3
    world = spec.worldbody
    base = ground_base_height(terrain)
    ground = world.add_geom(type=mujoco.mjtGeom.mjGEOM_PLANE, size=[0.0, 0.0, 1.0], pos=[0.0, 0.0, base])
    set_contact(ground, TERRAIN_COLLISION)
    for block in terrain_blocks(terrain):
        quaternion = _quaternion_wxyz(RollPitchYaw(0.0, block.pitch, 0.0).ToRotationMatrix().matrix())
        geom = world.add_geom(
            type=mujoco.mjtGeom.mjGEOM_BOX, size=list(block.size / 2), pos=list(block.center), quat=list(quaternion)
        )
        set_contact(geom, TERRAIN_COLLISION)
    debris = terrain.debris
    for index in range(debris.count):
        box = world.add_body(name=f"debris_{index}")
        box.add_freejoint(name=f"debris_{index}_free")
        # a solid box's inertia, given: the compiler takes none from geometry
        box.explicitinertial = True
        box.ipos, box.iquat = [0.0, 0.0, 0.0], [1.0, 0.0, 0.0, 0.0]
        box.mass = debris.mass
        a, b, c = np.square(debris.size)
        box.inertia = [debris.mass / 12 * (b + c), debris.mass / 12 * (a + c), debris.mass / 12 * (a + b)]
        geom = box.add_geom(type=mujoco.mjtGeom.mjGEOM_BOX, size=[s / 2 for s in debris.size])
        set_contact(geom, DEBRIS_COLLISION)
    model = spec.compile()
    return _located(model, terrain)


def _located(model, terrain: Terrain) -> MujocoWorld:
    def joint(name: str) -> int:
        index = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, name)
        if index < 0:
            raise ValueError(f"the MuJoCo model of the robot has no joint {name!r}")
        return index

    joints = [joint(name) for name in JOINT_NAMES]
    free = joint("floating_base")
    feet = [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, name) for name in FOOT_FRAME_NAMES]
    debris = [model.jnt_qposadr[joint(f"debris_{i}_free")] for i in range(terrain.debris.count)]
    qpos = model.qpos0.copy()
    for address, pose in zip(debris, debris_poses(terrain)):
        qpos[address : address + 3] = pose.translation()
        qpos[address + 3 : address + 7] = pose.rotation().ToQuaternion().wxyz()
    return MujocoWorld(
        model=model,
        body=mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, BODY_LINK_NAME),
        free_qpos=int(model.jnt_qposadr[free]),
        free_dof=int(model.jnt_dofadr[free]),
        joint_qpos=np.array([model.jnt_qposadr[j] for j in joints]),
        joint_dof=np.array([model.jnt_dofadr[j] for j in joints]),
        foot_bodies=np.array(feet),
        debris_qpos=np.array(debris, dtype=int),
        initial_qpos=qpos,
    )


def standing_qpos(world: MujocoWorld, height: float, joint_positions: np.ndarray) -> np.ndarray:
    """The model's qpos with the robot level at the origin, its body origin
    `height` (m) up and its joints (canonical order) at `joint_positions`;
    the debris where `world.initial_qpos` has them."""
    qpos = world.initial_qpos.copy()
    qpos[world.free_qpos : world.free_qpos + 7] = [0.0, 0.0, height, 1.0, 0.0, 0.0, 0.0]
    qpos[world.joint_qpos] = joint_positions
    return qpos


__all__ = ["MujocoContact", "MujocoWorld", "CONTACT", "build_mujoco_world", "standing_qpos"]
