"""Writes models/cheetah3.urdf and models/mini_cheetah.urdf from the
published parameters of the two MIT robots.

The numbers are those of the MIT reference implementation (`Cheetah3.h` and
`MiniCheetah.h` of MIT Cheetah-Software's `common/include/Dynamics`; for
the Mini Cheetah also Katz et al., ICRA 2019, and the SpineBoard's
17/17/26 N m torque limits). The URDFs, not this script, are the single
source of truth that the code reads; this script records where every number
came from and keeps the four legs identical up to their mirror signs.
`tests/test_model.py` checks that the committed URDFs are what this script
writes.

Conventions (the one place they are defined):

* Body frame: x forward, y left, z up; origin at the body box centre.
* Leg order 0..3 = FR, FL, HR, HL (front-right, front-left, hind-right,
  hind-left), as in the MIT code. Side sign s = -1 for right legs, +1 for left.
* Each leg has three revolute joints, in order abad -> hip -> knee:
    - abad about +x of the body,
    - hip and knee about -y of the body (the MIT convention), so a positive
      hip or knee angle swings the foot forward (+x).
* q = 0 is the leg pointing straight down. A Cheetah 3 standing at 0.45 m is
  at about (abad, hip, knee) = (0, -0.89, 1.79) rad: thigh back, knee behind
  the foot.
* The foot is a sphere of radius foot_radius whose centre is the "foot point"
  used by the kinematics.

Link inertias are given by the MIT code for the left legs in frames that are
rotated by Rz(pi) for the hip and knee; here they are rotated into the
body-aligned joint frames, and mirrored about y for the right legs.

Run: python models/generate_mit_urdf.py  (rewrites both URDFs)
"""

from __future__ import annotations

import dataclasses
import sys
from pathlib import Path

import numpy as np

LEG_NAMES = ("FR", "FL", "HR", "HL")
ROTOR_SPIN_AXES = ("x", "y", "y")  # the abad rotor spins about x, the others about y


@dataclasses.dataclass(frozen=True)
class Inertial:
    """Mass, centre of mass and inertia about the COM, in a body-aligned
    frame, for a LEFT leg (y > 0). Inertia entries: xx, yy, zz, xy, xz, yz."""

    mass: float
    com: tuple[float, float, float]
    inertia: tuple[float, float, float, float, float, float]

    def rotated_z_pi(self) -> Inertial:
        """The same inertial seen from a frame rotated by Rz(pi)."""
        xx, yy, zz, xy, xz, yz = self.inertia
        x, y, z = self.com
        return Inertial(self.mass, (-x, -y, z), (xx, yy, zz, xy, -xz, -yz))

    def mirrored_y(self) -> Inertial:
        """The mirror image about the xz plane (a right leg)."""
        xx, yy, zz, xy, xz, yz = self.inertia
        x, y, z = self.com
        return Inertial(self.mass, (x, -y, z), (xx, yy, zz, -xy, xz, -yz))


@dataclasses.dataclass(frozen=True)
class QuadrupedParameters:
    """One robot's published parameters (SI units; front-left leg; per
    joint: abad, hip, knee). Link inertials are for the left legs, the hip
    and knee ones as the MIT code gives them: in frames rotated by Rz(pi)."""

    name: str
    title: str  # where the numbers come from, for the URDF's header
    body_mass: float
    body_size: tuple[float, float, float]  # the collision box
    body_inertia: tuple[float, float, float] | None  # None: a uniform box, as rotInertiaOfBox
    abad_location: tuple[float, float, float]  # front-left; other legs by sign
    abad_link_length: float  # l1, along y (outboard)
    hip_link_length: float  # l2, thigh
    knee_link_length: float  # l3, shank (knee to foot centre, along -z)
    foot_offset: float  # l4, knee to foot along y (outboard)
    foot_radius: float
    abad_link: Inertial
    thigh_link: Inertial  # in the Rz(pi) hip frame
    shank_link: Inertial  # in the Rz(pi) knee frame
    gear_ratios: tuple[float, float, float]
    joint_torque_limits: tuple[float, float, float]  # N m at the joint
    joint_velocity_limits: tuple[float, float, float]  # rad/s
    joint_damping: float  # N m s / rad
    joint_limits: tuple[tuple[float, float], ...]  # (lower, upper) rad
    # rotors: mass rides on the parent link (abad rotor on the body, hip
    # rotor on the abad link, knee rotor coaxial with the hip on the thigh);
    # the spin inertia is reflected through drake:rotor_inertia * drake:gear_ratio^2
    rotor_masses: tuple[float, float, float]
    rotor_spin_inertias: tuple[float, float, float]
    abad_rotor_location: tuple[float, float, float]  # front-left, body frame
    hip_rotor_location: tuple[float, float, float]  # left, abad frame
    thigh_collision_radius: float
    shank_collision_radius: float

    @property
    def urdf_path(self) -> Path:
        return Path(__file__).with_name(f"{self.name}.urdf")


CHEETAH3_GEAR_RATIOS = (7.66666666667, 7.66666666667, 8.846)
CHEETAH3 = QuadrupedParameters(
    name="cheetah3",
    title="the published MIT Cheetah 3",
    body_mass=26.6,
    body_size=(0.6, 0.256, 0.2),
    body_inertia=None,
    abad_location=(0.30, 0.128, 0.0),
    abad_link_length=0.045,
    hip_link_length=0.342,
    knee_link_length=0.345,
    foot_offset=0.0,
    foot_radius=0.02,
    # left-leg values of Cheetah3.h
    abad_link=Inertial(1.6453, (0.0, 0.06386, -0.00441), (1.2997e-4, 2.3957e-4, 1.1092e-4, 0.0, 0.0, -8.35e-6)),
    thigh_link=Inertial(
        1.0712, (-0.00071, -0.02969, -0.09779), (9.0222e-3, 8.3248e-3, 2.1706e-3, -3.892e-4, 1.2912e-3, 3.2396e-3)
    ),
    shank_link=Inertial(
        0.9019, (0.02457, 0.00402, -0.04892), (2.0523e-2, 2.4440e-2, 5.0078e-3, 1.3636e-3, -3.2787e-3, -5.010e-4)
    ),
    gear_ratios=CHEETAH3_GEAR_RATIOS,
    joint_torque_limits=tuple(27.2 * gear for gear in CHEETAH3_GEAR_RATIOS),  # 27.2 N m at the motor
    joint_velocity_limits=(21.0, 21.0, 21.0),  # the paper's Sec. II-A
    joint_damping=0.1,  # the MIT simulator's value
    joint_limits=((-1.0, 1.0), (-2.6, 2.6), (0.1, 2.8)),
    rotor_masses=(0.49999, 0.54050, 0.53987),
    rotor_spin_inertias=(9.908e-4, 1.0154e-3, 8.693e-4),
    abad_rotor_location=(0.30, 0.128, 0.0),  # at the ab/ad joint
    hip_rotor_location=(0.0, 0.045, 0.0),  # at the hip joint
    thigh_collision_radius=0.03,
    shank_collision_radius=0.018,
)

MINI_CHEETAH = QuadrupedParameters(
    name="mini_cheetah",
    title="the published MIT Mini Cheetah",
    body_mass=3.3,
    body_size=(0.38, 0.098, 0.10),
    body_inertia=(0.011253, 0.036203, 0.042673),  # from CAD, about the COM
    abad_location=(0.19, 0.049, 0.0),
    abad_link_length=0.062,
    hip_link_length=0.209,
    knee_link_length=0.195,
    foot_offset=0.004,
    foot_radius=0.02,  # not published: the Cheetah 3's
    # left-leg values of MiniCheetah.h (COM-referenced)
    abad_link=Inertial(0.54, (0.0, 0.036, 0.0), (381e-6, 560e-6, 444e-6, 58e-6, 0.45e-6, 0.95e-6)),
    # the thigh's zz is 510e-6, not MiniCheetah.h's 408e-6: with that its
    # principal moments (0.408, 1.791, 2.295 e-3) break the triangle
    # inequality that any body's satisfy (Drake refuses them as unphysical);
    # 505e-6 is the least that satisfies it
    thigh_link=Inertial(0.634, (0.0, 0.016, -0.02), (1983e-6, 2103e-6, 510e-6, 245e-6, 13e-6, 1.5e-6)),
    shank_link=Inertial(0.064, (0.0, 0.0, -0.061), (245e-6, 248e-6, 6e-6, 0.0, 0.0, 0.0)),
    gear_ratios=(6.0, 6.0, 9.33),  # the knee's 28:18 belt: 6 x 1.555
    joint_torque_limits=(17.0, 17.0, 26.0),  # the SpineBoard's clamp
    # the actuator model's no-load speeds at 24 V (KT 0.05 N m/A, R 0.173 ohm)
    joint_velocity_limits=(40.0, 40.0, 25.7),
    joint_damping=0.01,  # the MIT simulator's value
    # abad: the SpineBoard's soft stops; hip: inside its +-5 rad soft stops;
    # knee: from the WBC's 0.3 rad flip barrier to folded (start-up target 2.7)
    joint_limits=((-1.5, 1.5), (-3.5, 3.5), (0.3, 2.9)),
    rotor_masses=(0.055, 0.055, 0.055),
    rotor_spin_inertias=(63e-6, 63e-6, 63e-6),
    abad_rotor_location=(0.125, 0.049, 0.0),
    hip_rotor_location=(0.0, 0.04, 0.0),
    thigh_collision_radius=0.015,
    shank_collision_radius=0.01,
)
ROBOTS = (CHEETAH3, MINI_CHEETAH)


def _rotor_inertial(robot: QuadrupedParameters, index: int) -> Inertial:
    spin = robot.rotor_spin_inertias[index]
    transverse = 0.5 * spin
    diagonal = {"x": (spin, transverse, transverse), "y": (transverse, spin, transverse)}[ROTOR_SPIN_AXES[index]]
    return Inertial(robot.rotor_masses[index], (0.0, 0.0, 0.0), (*diagonal, 0.0, 0.0, 0.0))


def _fmt(values) -> str:
    return " ".join(f"{v:.10g}" for v in values)


def _inertial_xml(inertial: Inertial, indent: str) -> str:
    xx, yy, zz, xy, xz, yz = inertial.inertia
    return (
        f"{indent}<inertial>\n"
        f'{indent}  <origin xyz="{_fmt(inertial.com)}" rpy="0 0 0"/>\n'
        f'{indent}  <mass value="{inertial.mass:.10g}"/>\n'
        f'{indent}  <inertia ixx="{xx:.10g}" iyy="{yy:.10g}" izz="{zz:.10g}" '
        f'ixy="{xy:.10g}" ixz="{xz:.10g}" iyz="{yz:.10g}"/>\n'
        f"{indent}</inertial>\n"
    )


def _link_xml(name: str, inertial: Inertial | None, geometry: str = "") -> str:
    body = _inertial_xml(inertial, "    ") if inertial is not None else ""
    return f'  <link name="{name}">\n{body}{geometry}  </link>\n'


def _cylinder_geometry(radius: float, length: float, center_z: float, collision: bool) -> str:
    tags = ["visual", "collision"] if collision else ["visual"]
    return "".join(
        f'    <{tag}>\n      <origin xyz="0 0 {center_z:.10g}" rpy="0 0 0"/>\n'
        f'      <geometry><cylinder radius="{radius}" length="{length}"/></geometry>\n    </{tag}>\n'
        for tag in tags
    )


def _joint_xml(
    name: str, kind: str, parent: str, child: str, xyz, axis=None, limits=None, effort=None, velocity=None, damping=None
) -> str:
    lines = [f'  <joint name="{name}" type="{kind}">', f'    <parent link="{parent}"/>', f'    <child link="{child}"/>']
    lines.append(f'    <origin xyz="{_fmt(xyz)}" rpy="0 0 0"/>')
    if axis is not None:
        lines.append(f'    <axis xyz="{_fmt(axis)}"/>')
        lines.append(
            f'    <limit lower="{limits[0]}" upper="{limits[1]}" effort="{effort:.6g}" velocity="{velocity}"/>'
        )
        lines.append(f'    <dynamics damping="{damping}"/>')
    lines.append("  </joint>\n")
    return "\n".join(lines)


def _transmission_xml(robot: QuadrupedParameters, joint: str, index: int) -> str:
    return (
        f'  <transmission name="{joint}_transmission">\n'
        "    <type>transmission_interface/SimpleTransmission</type>\n"
        f'    <joint name="{joint}"><hardwareInterface>EffortJointInterface</hardwareInterface></joint>\n'
        f'    <actuator name="{joint}_motor">\n'
        f'      <drake:rotor_inertia value="{robot.rotor_spin_inertias[index]:.10g}"/>\n'
        f'      <drake:gear_ratio value="{robot.gear_ratios[index]:.10g}"/>\n'
        "    </actuator>\n"
        "  </transmission>\n"
    )


def _leg_xml(robot: QuadrupedParameters, leg: str) -> tuple[str, list[str]]:
    front = 1.0 if leg[0] == "F" else -1.0
    side = 1.0 if leg[1] == "L" else -1.0

    def sided(inertial: Inertial) -> Inertial:
        return inertial if side > 0 else inertial.mirrored_y()

    def placed(xyz) -> tuple[float, float, float]:
        return (front * xyz[0], side * xyz[1], xyz[2])

    joints = [f"{leg}_abad", f"{leg}_hip", f"{leg}_knee"]
    abad_xyz = placed(robot.abad_location)
    hip_xyz = (0.0, side * robot.abad_link_length, 0.0)
    l2, l3 = robot.hip_link_length, robot.knee_link_length

    def revolute(index: int, parent: str, child: str, xyz, axis) -> str:
        return _joint_xml(
            joints[index],
            "revolute",
            parent,
            child,
            xyz,
            axis,
            robot.joint_limits[index],
            robot.joint_torque_limits[index],
            robot.joint_velocity_limits[index],
            robot.joint_damping,
        )

    foot_geometry = "".join(
        f'    <{tag}>\n      <geometry><sphere radius="{robot.foot_radius}"/></geometry>\n    </{tag}>\n'
        for tag in ("visual", "collision")
    )
    xml = "".join(
        [
            f"  <!-- leg {leg} -->\n",
            _link_xml(f"{leg}_abad_rotor", _rotor_inertial(robot, 0)),
            _joint_xml(
                f"{leg}_abad_rotor_mount", "fixed", "body", f"{leg}_abad_rotor", placed(robot.abad_rotor_location)
            ),
            _link_xml(f"{leg}_abad_link", sided(robot.abad_link)),
            revolute(0, "body", f"{leg}_abad_link", abad_xyz, (1, 0, 0)),
            _link_xml(f"{leg}_hip_rotor", _rotor_inertial(robot, 1)),
            _joint_xml(
                f"{leg}_hip_rotor_mount",
                "fixed",
                f"{leg}_abad_link",
                f"{leg}_hip_rotor",
                (0.0, side * robot.hip_rotor_location[1], robot.hip_rotor_location[2]),
            ),
            _link_xml(
                f"{leg}_thigh",
                sided(robot.thigh_link.rotated_z_pi()),
                _cylinder_geometry(robot.thigh_collision_radius, l2 - 0.06, -0.5 * l2, collision=True),
            ),
            revolute(1, f"{leg}_abad_link", f"{leg}_thigh", hip_xyz, (0, -1, 0)),
            _link_xml(f"{leg}_knee_rotor", _rotor_inertial(robot, 2)),
            _joint_xml(f"{leg}_knee_rotor_mount", "fixed", f"{leg}_thigh", f"{leg}_knee_rotor", (0, 0, 0)),
            _link_xml(
                f"{leg}_shank",
                sided(robot.shank_link.rotated_z_pi()),
                _cylinder_geometry(robot.shank_collision_radius, l3 - 0.06, -0.5 * l3, collision=True),
            ),
            revolute(2, f"{leg}_thigh", f"{leg}_shank", (0, 0, -l2), (0, -1, 0)),
            _link_xml(f"{leg}_foot", None, foot_geometry),
            _joint_xml(
                f"{leg}_foot_mount", "fixed", f"{leg}_shank", f"{leg}_foot", (0.0, side * robot.foot_offset + 0.0, -l3)
            ),
        ]
    )
    transmissions = [_transmission_xml(robot, joint, i) for i, joint in enumerate(joints)]
    return xml, transmissions


def body_inertia(robot: QuadrupedParameters) -> tuple[float, float, float]:
    """The body's principal inertia: the published one, else that of a
    uniform box, as `rotInertiaOfBox` in the MIT code."""
    if robot.body_inertia is not None:
        return robot.body_inertia
    a, b, c = robot.body_size
    m = robot.body_mass
    return (m / 12 * (b**2 + c**2), m / 12 * (a**2 + c**2), m / 12 * (a**2 + b**2))


def total_mass(robot: QuadrupedParameters) -> float:
    links = robot.abad_link.mass + robot.thigh_link.mass + robot.shank_link.mass
    return robot.body_mass + 4 * (links + float(np.sum(robot.rotor_masses)))


def urdf_text(robot: QuadrupedParameters = CHEETAH3) -> str:
    """The complete URDF of `robot`."""
    ixx, iyy, izz = body_inertia(robot)
    box = f'<geometry><box size="{_fmt(robot.body_size)}"/></geometry>'
    body = _link_xml(
        "body",
        Inertial(robot.body_mass, (0.0, 0.0, 0.0), (ixx, iyy, izz, 0.0, 0.0, 0.0)),
        f"    <visual>\n      {box}\n    </visual>\n    <collision>\n      {box}\n    </collision>\n",
    )
    legs, transmissions = zip(*(_leg_xml(robot, leg) for leg in LEG_NAMES))
    collision_links = ["body"] + [f"{leg}_{part}" for leg in LEG_NAMES for part in ("thigh", "shank", "foot")]
    members = "".join(f'    <drake:member link="{link}"/>\n' for link in collision_links)
    filter_group = (
        f'  <drake:collision_filter_group name="{robot.name}_self">\n'
        f"{members}"
        f'    <drake:ignored_collision_filter_group name="{robot.name}_self"/>\n'
        "  </drake:collision_filter_group>\n"
    )
    header = (
        '<?xml version="1.0"?>\n'
        f"<!-- Generated by models/generate_mit_urdf.py from {robot.title}\n"
        "     parameters; edit the script, not this file. Leg order FR, FL, HR, HL; joint axes:\n"
        "     abad +x, hip -y, knee -y (positive hip/knee swing the foot forward). -->\n"
        f'<robot name="{robot.name}" xmlns:drake="http://drake.mit.edu">\n'
    )
    return (
        header + body + "".join(legs) + "".join(t for leg in transmissions for t in leg) + filter_group + "</robot>\n"
    )


def main() -> int:
    for robot in ROBOTS:
        robot.urdf_path.write_text(urdf_text(robot))
        print(f"wrote {robot.urdf_path} (total mass {total_mass(robot):.3f} kg)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
