"""Writes models/cheetah3.urdf from the published MIT Cheetah 3 parameters.

The numbers are those of the MIT reference implementation (`Cheetah3.h`, see
`shared/reference/cheetah-software-notes.md`, section 1.2). The URDF, not this
script, is the single source of truth that the code reads; this script records
where every number came from and keeps the four legs identical up to their
mirror signs. `tests/test_model.py` checks that the committed URDF is what this
script writes.

Conventions (the one place they are defined):

* Body frame: x forward, y left, z up; origin at the body box centre.
* Leg order 0..3 = FR, FL, HR, HL (front-right, front-left, hind-right,
  hind-left), as in the MIT code. Side sign s = -1 for right legs, +1 for left.
* Each leg has three revolute joints, in order abad -> hip -> knee:
    - abad about +x of the body,
    - hip and knee about -y of the body (the MIT convention), so a positive
      hip or knee angle swings the foot forward (+x).
* q = 0 is the leg pointing straight down. A standing pose at 0.45 m is about
  (abad, hip, knee) = (0, -0.89, 1.79) rad: thigh back, knee behind the foot.
* The foot is a sphere of radius FOOT_RADIUS whose centre is the "foot point"
  used by the kinematics.

Link inertias are given by the MIT code for the left legs in frames that are
rotated by Rz(pi) for the hip and knee; here they are rotated into the
body-aligned joint frames, and mirrored about y for the right legs.

Run: python models/generate_cheetah3_urdf.py  (rewrites models/cheetah3.urdf)
"""

from __future__ import annotations

import dataclasses
import sys
from pathlib import Path

import numpy as np

LEG_NAMES = ("FR", "FL", "HR", "HL")
FOOT_RADIUS = 0.02

BODY_MASS = 26.6
BODY_SIZE = (0.6, 0.256, 0.2)
ABAD_LOCATION = (0.30, 0.128, 0.0)  # front-left; other legs by sign
ABAD_LINK_LENGTH = 0.045  # l1, along y (outboard)
HIP_LINK_LENGTH = 0.342  # l2, thigh
KNEE_LINK_LENGTH = 0.345  # l3, shank (knee to foot centre)

GEAR_RATIOS = (7.66666666667, 7.66666666667, 8.846)
MOTOR_TORQUE_MAX = 27.2  # N m at the motor; joint limit = this * gear ratio
JOINT_VELOCITY_LIMIT = 21.0  # rad/s, the paper's Sec. II-A
JOINT_DAMPING = 0.1  # N m s / rad, the MIT simulator's value
JOINT_LIMITS = ((-1.0, 1.0), (-2.6, 2.6), (0.1, 2.8))  # abad, hip, knee (rad)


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


# Left-leg values of Cheetah3.h; hip and knee are given in Rz(pi) frames.
ABAD_LINK = Inertial(1.6453, (0.0, 0.06386, -0.00441), (1.2997e-4, 2.3957e-4, 1.1092e-4, 0.0, 0.0, -8.35e-6))
THIGH_LINK = Inertial(
    1.0712, (-0.00071, -0.02969, -0.09779), (9.0222e-3, 8.3248e-3, 2.1706e-3, -3.892e-4, 1.2912e-3, 3.2396e-3)
).rotated_z_pi()
SHANK_LINK = Inertial(
    0.9019, (0.02457, 0.00402, -0.04892), (2.0523e-2, 2.4440e-2, 5.0078e-3, 1.3636e-3, -3.2787e-3, -5.010e-4)
).rotated_z_pi()

# Rotors: mass rides on the parent link (abad rotor on the body, hip rotor on
# the abad link, knee rotor coaxial with the hip on the thigh); the spin
# inertia is reflected through drake:rotor_inertia * drake:gear_ratio^2.
ROTOR_MASSES = (0.49999, 0.54050, 0.53987)
ROTOR_SPIN_INERTIAS = (9.908e-4, 1.0154e-3, 8.693e-4)
ROTOR_SPIN_AXES = ("x", "y", "y")


def _rotor_inertial(index: int) -> Inertial:
    spin = ROTOR_SPIN_INERTIAS[index]
    transverse = 0.5 * spin
    diagonal = {"x": (spin, transverse, transverse), "y": (transverse, spin, transverse)}[ROTOR_SPIN_AXES[index]]
    return Inertial(ROTOR_MASSES[index], (0.0, 0.0, 0.0), (*diagonal, 0.0, 0.0, 0.0))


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


def _joint_xml(name: str, kind: str, parent: str, child: str, xyz, axis=None, limits=None, effort=None) -> str:
    lines = [f'  <joint name="{name}" type="{kind}">', f'    <parent link="{parent}"/>', f'    <child link="{child}"/>']
    lines.append(f'    <origin xyz="{_fmt(xyz)}" rpy="0 0 0"/>')
    if axis is not None:
        lines.append(f'    <axis xyz="{_fmt(axis)}"/>')
        lines.append(
            f'    <limit lower="{limits[0]}" upper="{limits[1]}" '
            f'effort="{effort:.6g}" velocity="{JOINT_VELOCITY_LIMIT}"/>'
        )
        lines.append(f'    <dynamics damping="{JOINT_DAMPING}"/>')
    lines.append("  </joint>\n")
    return "\n".join(lines)


def _transmission_xml(joint: str, index: int) -> str:
    return (
        f'  <transmission name="{joint}_transmission">\n'
        "    <type>transmission_interface/SimpleTransmission</type>\n"
        f'    <joint name="{joint}"><hardwareInterface>EffortJointInterface</hardwareInterface></joint>\n'
        f'    <actuator name="{joint}_motor">\n'
        f'      <drake:rotor_inertia value="{ROTOR_SPIN_INERTIAS[index]:.10g}"/>\n'
        f'      <drake:gear_ratio value="{GEAR_RATIOS[index]:.10g}"/>\n'
        "    </actuator>\n"
        "  </transmission>\n"
    )


def _leg_xml(leg: str) -> tuple[str, list[str]]:
    front = 1.0 if leg[0] == "F" else -1.0
    side = 1.0 if leg[1] == "L" else -1.0

    def sided(inertial: Inertial) -> Inertial:
        return inertial if side > 0 else inertial.mirrored_y()

    joints = [f"{leg}_abad", f"{leg}_hip", f"{leg}_knee"]
    efforts = [MOTOR_TORQUE_MAX * gear for gear in GEAR_RATIOS]
    abad_xyz = (front * ABAD_LOCATION[0], side * ABAD_LOCATION[1], ABAD_LOCATION[2])
    hip_xyz = (0.0, side * ABAD_LINK_LENGTH, 0.0)
    xml = "".join(
        [
            f"  <!-- leg {leg} -->\n",
            _link_xml(f"{leg}_abad_rotor", _rotor_inertial(0)),
            _joint_xml(f"{leg}_abad_rotor_mount", "fixed", "body", f"{leg}_abad_rotor", abad_xyz),
            _link_xml(f"{leg}_abad_link", sided(ABAD_LINK)),
            _joint_xml(
                joints[0], "revolute", "body", f"{leg}_abad_link", abad_xyz, (1, 0, 0), JOINT_LIMITS[0], efforts[0]
            ),
            _link_xml(f"{leg}_hip_rotor", _rotor_inertial(1)),
            _joint_xml(f"{leg}_hip_rotor_mount", "fixed", f"{leg}_abad_link", f"{leg}_hip_rotor", hip_xyz),
            _link_xml(
                f"{leg}_thigh",
                sided(THIGH_LINK),
                _cylinder_geometry(0.03, HIP_LINK_LENGTH - 0.06, -0.5 * HIP_LINK_LENGTH, collision=True),
            ),
            _joint_xml(
                joints[1],
                "revolute",
                f"{leg}_abad_link",
                f"{leg}_thigh",
                hip_xyz,
                (0, -1, 0),
                JOINT_LIMITS[1],
                efforts[1],
            ),
            _link_xml(f"{leg}_knee_rotor", _rotor_inertial(2)),
            _joint_xml(f"{leg}_knee_rotor_mount", "fixed", f"{leg}_thigh", f"{leg}_knee_rotor", (0, 0, 0)),
            _link_xml(
                f"{leg}_shank",
                sided(SHANK_LINK),
                _cylinder_geometry(0.018, KNEE_LINK_LENGTH - 0.06, -0.5 * KNEE_LINK_LENGTH, collision=True),
            ),
            _joint_xml(
                joints[2],
                "revolute",
                f"{leg}_thigh",
                f"{leg}_shank",
                (0, 0, -HIP_LINK_LENGTH),
                (0, -1, 0),
                JOINT_LIMITS[2],
                efforts[2],
            ),
            _link_xml(
                f"{leg}_foot",
                None,
                "".join(
                    f'    <{tag}>\n      <geometry><sphere radius="{FOOT_RADIUS}"/></geometry>\n    </{tag}>\n'
                    for tag in ("visual", "collision")
                ),
            ),
            _joint_xml(f"{leg}_foot_mount", "fixed", f"{leg}_shank", f"{leg}_foot", (0, 0, -KNEE_LINK_LENGTH)),
        ]
    )
    transmissions = [_transmission_xml(joint, i) for i, joint in enumerate(joints)]
    return xml, transmissions


def body_inertia() -> tuple[float, float, float]:
    """Uniform-box inertia of the body, as `rotInertiaOfBox` in the MIT code."""
    a, b, c = BODY_SIZE
    return (BODY_MASS / 12 * (b**2 + c**2), BODY_MASS / 12 * (a**2 + c**2), BODY_MASS / 12 * (a**2 + b**2))


def urdf_text() -> str:
    """The complete URDF of the Cheetah 3."""
    ixx, iyy, izz = body_inertia()
    box = f'<geometry><box size="{_fmt(BODY_SIZE)}"/></geometry>'
    body = _link_xml(
        "body",
        Inertial(BODY_MASS, (0.0, 0.0, 0.0), (ixx, iyy, izz, 0.0, 0.0, 0.0)),
        f"    <visual>\n      {box}\n    </visual>\n    <collision>\n      {box}\n    </collision>\n",
    )
    legs, transmissions = zip(*(_leg_xml(leg) for leg in LEG_NAMES))
    collision_links = ["body"] + [f"{leg}_{part}" for leg in LEG_NAMES for part in ("thigh", "shank", "foot")]
    members = "".join(f'    <drake:member link="{link}"/>\n' for link in collision_links)
    filter_group = (
        '  <drake:collision_filter_group name="cheetah3_self">\n'
        f"{members}"
        '    <drake:ignored_collision_filter_group name="cheetah3_self"/>\n'
        "  </drake:collision_filter_group>\n"
    )
    header = (
        '<?xml version="1.0"?>\n'
        "<!-- Generated by models/generate_cheetah3_urdf.py from the published MIT Cheetah 3\n"
        "     parameters; edit the script, not this file. Leg order FR, FL, HR, HL; joint axes:\n"
        "     abad +x, hip -y, knee -y (positive hip/knee swing the foot forward). -->\n"
        '<robot name="cheetah3" xmlns:drake="http://drake.mit.edu">\n'
    )
    return (
        header + body + "".join(legs) + "".join(t for leg in transmissions for t in leg) + filter_group + "</robot>\n"
    )


URDF_PATH = Path(__file__).with_name("cheetah3.urdf")


def main() -> int:
    URDF_PATH.write_text(urdf_text())
    total = BODY_MASS + 4 * (ABAD_LINK.mass + THIGH_LINK.mass + SHANK_LINK.mass + float(np.sum(ROTOR_MASSES)))
    print(f"wrote {URDF_PATH} (total mass {total:.3f} kg)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
