"""Robot files: what a robot's URDF does not say, one small YAML file per
robot under models/robots/ (ROBOT.yaml; a scenario's `robot:` names it).

A robot file gives:
  urdf: the model file, a path relative to the repository root or
    `package://PACKAGE/PATH` inside an installed data package (for now
    example-robot-data, whose files live under its wheel's
    cmeel.prefix/share/example-robot-data/).
  canonical: true when the URDF already has this code base's names, axes
    and transmissions (the generated Cheetah 3 and Mini Cheetah models);
    otherwise the fields below map it, and canonical_urdf writes a
    canonical copy.
  body_link: the floating body's link.
  legs: canonical leg (FR, FL, HR, HL) -> the URDF's leg prefix.
  joints: canonical joint (abad, hip, knee) -> the URDF joint name, with
    {leg} for the leg prefix.
  joint_signs: per canonical joint, +1 or -1: canonical angle = sign * URDF
    angle (canonical axes: abad about +x, hip and knee about -y).
  foot_link: the URDF's foot link, with {leg}; the foot point is its origin.
  foot_radius: the foot sphere's radius (m).
  body_size: the body's collision box (m), where the URDF has none.
  rotor_inertias, gear_ratios: per canonical joint (kg m^2 at the rotor, and
    N), where the URDF declares no transmissions.
  nominal_body_height: the standing height of the body origin (m).
  actuators: the torque-speed model's constants (ActuatorConfig fields).
  controller: fields of the controller configuration (ControllerConfig,
    nested as in a scenario) that this robot sets itself, over those scaled
    from the Cheetah 3's (cheetah3.controller_scaling).
  knees_forward: the legs (canonical names) whose knees bend in front of
    the foot (Solo12's hind legs; the others' bend behind it).
  joint_limits, effort_limits, velocity_limits: per canonical joint (abad,
    hip, knee; the limits as [lower, upper] in canonical angles, for a leg
    whose knee bends behind the foot, mirrored for the knees_forward legs'
    hip and knee), where the URDF's are placeholders (Solo12's +-10 rad and
    1000 N m); a null keeps the URDF's.
  mpc_steps_per_segment: MPC steps in each of a gait's segments (default
    1); the horizon grows with it, so that it still spans the same time.
    For a robot whose standing or trot is not stable at its Froude-scaled
    MPC step (the held forces of a step too long for its light legs).
"""

from __future__ import annotations

import dataclasses
import importlib.metadata
from pathlib import Path

import yaml

from cheetah3 import MODELS_DIR, REPOSITORY_ROOT

ROBOTS_DIR = MODELS_DIR / "robots"
CANONICAL_LEGS = ("FR", "FL", "HR", "HL")
CANONICAL_JOINTS = ("abad", "hip", "knee")
# data packages a robot file's `package://` URDF may name: package -> (distribution, folder in it)
DATA_PACKAGES = {"example-robot-data": ("example-robot-data", "cmeel.prefix/share/example-robot-data")}


class RobotFileError(ValueError):
    """A robot file that cannot be used; the message is one line naming the field."""


@dataclasses.dataclass(frozen=True)
class RobotFile:
    """One robot file, checked (see the module docstring for the fields)."""

    name: str
    path: Path
    urdf: str
    nominal_body_height: float
    canonical: bool = False
    body_link: str = "body"
    legs: dict[str, str] = dataclasses.field(default_factory=lambda: {leg: leg for leg in CANONICAL_LEGS})
    joints: dict[str, str] = dataclasses.field(
        default_factory=lambda: {joint: "{leg}_" + joint for joint in CANONICAL_JOINTS}
    )
    joint_signs: tuple[float, float, float] = (1.0, 1.0, 1.0)
    foot_link: str = "{leg}_foot"
    foot_radius: float | None = None
    body_size: tuple[float, float, float] | None = None
    rotor_inertias: tuple[float, float, float] | None = None
    gear_ratios: tuple[float, float, float] | None = None
    actuators: dict = dataclasses.field(default_factory=dict)
    controller: dict = dataclasses.field(default_factory=dict)
    mpc_steps_per_segment: int = 1
    knees_forward: tuple[str, ...] = ()
    joint_limits: tuple[tuple[float, float] | None, ...] | None = None
    effort_limits: tuple[float, float, float] | None = None
    velocity_limits: tuple[float, float, float] | None = None

    @property
    def urdf_path(self) -> Path:
        """The URDF as a file on this machine."""
        if self.urdf.startswith("package://"):
            package, _, inner = self.urdf[len("package://") :].partition("/")
            return package_folder(package, self.name) / inner
        path = Path(self.urdf)
        return path if path.is_absolute() else REPOSITORY_ROOT / path

    def urdf_joint(self, leg: str, joint: str) -> str:
        """The URDF's name of canonical `joint` of canonical `leg`."""
        return self.joints[joint].format(leg=self.legs[leg])

    def urdf_foot(self, leg: str) -> str:
        return self.foot_link.format(leg=self.legs[leg])


def package_folder(package: str, robot: str) -> Path:
    """Where an installed data package keeps its files."""
    if package not in DATA_PACKAGES:
        raise RobotFileError(f"robot {robot}: urdf: unknown package {package!r} (known: {', '.join(DATA_PACKAGES)})")
    distribution, folder = DATA_PACKAGES[package]
    try:
        return Path(importlib.metadata.distribution(distribution).locate_file(folder))
    except importlib.metadata.PackageNotFoundError:
        raise RobotFileError(f"robot {robot}: urdf: the package {distribution} is not installed") from None


def robot_names() -> list[str]:
    """The robots that have a file under models/robots/."""
    return sorted(path.stem for path in ROBOTS_DIR.glob("*.yaml"))


def _triple(name: str, field: str, value) -> tuple[float, float, float]:
    if not (isinstance(value, list) and len(value) == 3 and all(isinstance(v, (int, float)) for v in value)):
        raise RobotFileError(f"robot {name}: {field}: needs 3 numbers, got {value!r}")
    return tuple(float(v) for v in value)


def load_robot_file(robot: str) -> RobotFile:
    """The robot file of `robot`: a name under models/robots/ or a path to a
    YAML file; RobotFileError (one line) on any problem."""
    path = Path(robot)
    if path.suffix not in (".yaml", ".yml"):
        path = ROBOTS_DIR / f"{robot}.yaml"
        if not path.is_file():
            raise RobotFileError(f"robot: unknown robot {robot!r} (known: {', '.join(robot_names())})")
    elif not path.is_absolute() and not path.is_file():
        path = REPOSITORY_ROOT / path
    name = path.stem
    try:
        data = yaml.safe_load(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, yaml.YAMLError) as error:
        raise RobotFileError(f"robot {name}: cannot read {path}: {str(error).splitlines()[0]}") from None
    if not isinstance(data, dict):
        raise RobotFileError(f"robot {name}: {path} must hold a mapping of fields")
    fields = {field.name for field in dataclasses.fields(RobotFile)} - {"name", "path"}
    unknown = sorted(set(data) - fields)
    if unknown:
        raise RobotFileError(f"robot {name}: unknown field {unknown[0]!r}")
    for required in ("urdf", "nominal_body_height"):
        if required not in data:
            raise RobotFileError(f"robot {name}: {required}: missing")
    values = dict(data)
    for field in ("joint_signs", "body_size", "rotor_inertias", "gear_ratios", "effort_limits", "velocity_limits"):
        if values.get(field) is not None:
            values[field] = _triple(name, field, values[field])
    if any(abs(sign) != 1.0 for sign in values.get("joint_signs", (1.0,))):
        raise RobotFileError(f"robot {name}: joint_signs: each must be 1 or -1")
    height = values["nominal_body_height"]
    if not isinstance(height, (int, float)) or not 0.05 < height < 2.0:
        raise RobotFileError(f"robot {name}: nominal_body_height: must be between 0.05 and 2 m, got {height!r}")
    for field, keys in (("legs", CANONICAL_LEGS), ("joints", CANONICAL_JOINTS)):
        if field in values and (not isinstance(values[field], dict) or set(values[field]) != set(keys)):
            raise RobotFileError(f"robot {name}: {field}: needs exactly the keys {', '.join(keys)}")
    for field, kind in (("actuators", "ActuatorConfig"), ("controller", "ControllerConfig")):
        if not isinstance(values.get(field, {}), dict):
            raise RobotFileError(f"robot {name}: {field}: must be a mapping of {kind} fields")
    knees = values.get("knees_forward", [])
    if not isinstance(knees, list) or not set(knees) <= set(CANONICAL_LEGS):
        raise RobotFileError(f"robot {name}: knees_forward: a list of legs among {', '.join(CANONICAL_LEGS)}")
    values["knees_forward"] = tuple(knees)
    limits = values.get("joint_limits")
    if limits is not None:
        pairs = isinstance(limits, list) and len(limits) == 3
        pairs = pairs and all(pair is None or (isinstance(pair, list) and len(pair) == 2) for pair in limits)
        if not pairs or not all(pair is None or pair[0] < pair[1] for pair in limits):
            raise RobotFileError(f"robot {name}: joint_limits: needs 3 [lower, upper] pairs or nulls (abad, hip, knee)")
        values["joint_limits"] = tuple(None if pair is None else (float(pair[0]), float(pair[1])) for pair in limits)
    steps = values.get("mpc_steps_per_segment", 1)
    if not isinstance(steps, int) or isinstance(steps, bool) or not 1 <= steps <= 4:
        raise RobotFileError(f"robot {name}: mpc_steps_per_segment: must be 1, 2, 3 or 4, got {steps!r}")
    robot_file = RobotFile(name=name, path=path, **values)
    if not robot_file.urdf_path.is_file():
        raise RobotFileError(f"robot {name}: urdf: no such file {robot_file.urdf_path}")
    return robot_file
