"""Robot files: what a robot's URDF does not say, one small YAML file per
robot under models/robots/ (ROBOT.yaml; a scenario's `robot:` names it).

A robot file gives (docs/robots.md, "Add your robot", walks through writing one):
  urdf: the model file: a path relative to the robot file's folder (or, as
    the shipped files do, to the repository root), absolute, or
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
  joint_signs: +1 or -1 per canonical joint: canonical angle = sign * URDF
    angle (canonical axes: abad about +x, hip and knee about -y). Either
    three values (abad, hip, knee) for every leg, or per leg, a mapping
    {FR: [..], FL: [..], HR: [..], HL: [..]} (a robot whose left ab/ad
    joints turn about -x and right ones about +x).
  foot_link: the URDF's foot link, with {leg}; the foot point is its origin.
  foot_radius: the foot sphere's radius (m); left out, the radius of the
    URDF's collision sphere on the foot links (centred on their origins).
  body_size: the body's collision box (m), where the URDF has none.
  rotor_inertias, gear_ratios: per canonical joint (kg m^2 at the rotor, and
    N; a rotor inertia may be 0, for a direct-drive or hydraulic joint).
    The URDF's transmissions give them where it declares them
    (drake:rotor_inertia and drake:gear_ratio, or a ROS transmission's
    mechanicalReduction); values here replace the URDF's; a joint left
    without either is a one-line error.
  nominal_body_height: the standing height of the body origin (m); left
    out, the standing-height rule gives it
    (cheetah3.robot.robot_description.standing_body_height: the hip joints
    at 63 % of the leg's length above the foot spheres, as the Cheetah 3).
  actuators: the torque-speed model (cheetah3.robot.actuator_model): one
    motor model for every joint (motor_torque_limit, torque_constant,
    resistance and voltage, each needed; gear_ratios, if given, must be the
    robot's), and/or per joint (abad, hip, knee) its own: an electric motor
    by its facts at the joint ({torque_limit, no_load_speed}) or by motor
    fields (those left out the shared motor's), or a hydraulic joint
    ({motor: none, torque_limit, speed_limit}); a joint's gear_ratio, if
    given, must be the robot's. Left out, each joint's is derived from its
    URDF effort and velocity limits, and a note says so
    (cheetah3.robot.actuator_model.actuators_from_limits). Actuators that
    cannot hold the robot standing are a one-line error.
  controller: fields of the controller configuration (ControllerConfig,
    nested as in a scenario) that this robot sets itself, over those scaled
    from the Cheetah 3's (cheetah3.controller_scaling).
  knees_forward: the legs (canonical names) whose knees bend in front of
    the foot (Solo12's hind legs; the others' bend behind it); left out,
    the legs whose knee limits allow only that (upper limit <= 0 in
    canonical angles). A leg whose knee limits contradict it is an error.
  joint_limits, effort_limits, velocity_limits: per canonical joint (abad,
    hip, knee; the limits as [lower, upper] in canonical angles, for a leg
    whose knee bends behind the foot, mirrored for the knees_forward legs'
    hip and knee), where the URDF's are placeholders (Solo12's +-10 rad and
    1000 N m); a null keeps the URDF's.
  mpc_steps_per_segment: MPC steps in each of a gait's segments (default
    1); the horizon grows with it, so that it still spans the same time.
    For a robot whose standing or trot is not stable at its Froude-scaled
    MPC step (the held forces of a step too long for its light legs).

A scenario's `robot:` is a robot's name (a file under models/robots/) or
the path of a robot file, relative to the scenario file's folder
(resolve_robot).
"""

from __future__ import annotations

import dataclasses
import importlib.metadata
import logging
import math
from pathlib import Path

import yaml

from cheetah3.config_fields import setting, validate
from cheetah3.package_data import models_folder

LOGGER = logging.getLogger("cheetah3.robot")
CANONICAL_LEGS = ("FR", "FL", "HR", "HL")
CANONICAL_JOINTS = ("abad", "hip", "knee")
# data packages a robot file's `package://` URDF may name: package -> (distribution, folder in it)
DATA_PACKAGES = {"example-robot-data": ("example-robot-data", "cmeel.prefix/share/example-robot-data")}
Triple = tuple[float, float, float]


class RobotFileError(ValueError):
    """A robot file that cannot be used; the message is one line naming the field."""


@dataclasses.dataclass(frozen=True)
class RobotFile:
    """One robot file (see the module docstring for the fields), checked
    where it is made: each field's type and rules declared beside it
    (cheetah3.config_fields), the rules between fields in `check`;
    RobotFileError "robot NAME: field: what is wrong" (one line). The
    number fields then hold floats, the lists tuples. joint_signs holds
    three signs (abad, hip, knee) per canonical leg."""

    name: str
    path: Path
    urdf: str
    nominal_body_height: float | None = setting(None, unit="m", above=0.05, below=2.0)
    canonical: bool = False
    body_link: str = "body"
    legs: dict[str, str] = dataclasses.field(default_factory=lambda: {leg: leg for leg in CANONICAL_LEGS})
    joints: dict[str, str] = dataclasses.field(
        default_factory=lambda: {joint: "{leg}_" + joint for joint in CANONICAL_JOINTS}
    )
    joint_signs: dict[str, Triple] = dataclasses.field(
        default_factory=lambda: dict.fromkeys(CANONICAL_LEGS, (1.0, 1.0, 1.0))
    )
    foot_link: str = "{leg}_foot"
    foot_radius: float | None = setting(None, unit="m", above=0.0)
    body_size: Triple | None = setting(None, unit="m", length=3, above=0.0)
    rotor_inertias: Triple | None = setting(None, unit="kg m^2", length=3, entries=CANONICAL_JOINTS, minimum=0.0)
    gear_ratios: Triple | None = setting(None, length=3, entries=CANONICAL_JOINTS, above=0.0)
    actuators: dict | None = None
    controller: dict = dataclasses.field(default_factory=dict)
    mpc_steps_per_segment: int = setting(1, minimum=1, maximum=4)
    knees_forward: tuple[str, ...] | None = setting(None, choices=CANONICAL_LEGS)
    joint_limits: tuple[tuple[float, float] | None, ...] | None = None
    effort_limits: Triple | None = setting(None, unit="N m", length=3, entries=CANONICAL_JOINTS, above=0.0)
    velocity_limits: Triple | None = setting(None, unit="rad/s", length=3, entries=CANONICAL_JOINTS, above=0.0)

    def __post_init__(self) -> None:
        try:
            validate(self)
        except ValueError as error:
            raise RobotFileError(f"robot {self.name}: {error}") from None
        for field in ("body_size", "rotor_inertias", "gear_ratios", "effort_limits", "velocity_limits"):
            if getattr(self, field) is not None:
                object.__setattr__(self, field, tuple(float(v) for v in getattr(self, field)))
        if self.knees_forward is not None:
            object.__setattr__(self, "knees_forward", tuple(self.knees_forward))
        if self.joint_limits is not None:
            limits = tuple(None if pair is None else (float(pair[0]), float(pair[1])) for pair in self.joint_limits)
            object.__setattr__(self, "joint_limits", limits)

    def check(self) -> None:
        """The rules the fields' types do not say (validate() checks those first)."""
        for field, keys in (("legs", CANONICAL_LEGS), ("joints", CANONICAL_JOINTS)):
            if set(getattr(self, field)) != set(keys):
                raise ValueError(f"{field}: needs exactly the keys {', '.join(keys)}")
        for field, kind in (("actuators", "ActuatorConfig"), ("controller", "ControllerConfig")):
            value = getattr(self, field)
            if not isinstance(value, dict) and (value is not None or field == "controller"):
                raise ValueError(f"{field}: must be a mapping of {kind} fields")
        limits = self.joint_limits
        if limits is not None:
            pairs = isinstance(limits, (list, tuple)) and len(limits) == 3
            pairs = pairs and all(
                pair is None or (isinstance(pair, (list, tuple)) and len(pair) == 2 and all(map(_is_number, pair)))
                for pair in limits
            )
            if not pairs or not all(pair is None or pair[0] < pair[1] for pair in limits):
                raise ValueError("joint_limits: needs 3 [lower, upper] pairs or nulls (abad, hip, knee)")

    @property
    def urdf_path(self) -> Path:
        """The URDF as a file on this machine: a `package://` path into an
        installed data package, an absolute path, or a path relative to the
        robot file's folder."""
        if self.urdf.startswith("package://"):
            package, _, inner = self.urdf[len("package://") :].partition("/")
            return package_folder(package, self.name) / inner
        path = Path(self.urdf)
        if path.is_absolute():
            return path
        return self.path.parent / path

    def urdf_joint(self, leg: str, joint: str) -> str:
        """The URDF's name of canonical `joint` of canonical `leg`."""
        return self.joints[joint].format(leg=self.legs[leg])

    def urdf_foot(self, leg: str) -> str:
        return self.foot_link.format(leg=self.legs[leg])

    def joint_sign(self, leg: str, joint: str) -> float:
        """+1 or -1: canonical angle = sign * URDF angle of `joint` of `leg`."""
        return self.joint_signs[leg][CANONICAL_JOINTS.index(joint)]


def package_folder(package: str, robot: str) -> Path:
    """Where an installed data package keeps its files."""
    if package not in DATA_PACKAGES:
        raise RobotFileError(f"robot {robot}: urdf: unknown package {package!r} (known: {', '.join(DATA_PACKAGES)})")
    distribution, folder = DATA_PACKAGES[package]
    try:
        return Path(importlib.metadata.distribution(distribution).locate_file(folder))
    except importlib.metadata.PackageNotFoundError:
        raise RobotFileError(f"robot {robot}: urdf: the package {distribution} is not installed") from None


def robots_folder() -> Path:
    """The shipped robot files (cheetah3.models, robots/)."""
    return models_folder() / "robots"


def robot_names() -> list[str]:
    """The robots that have a file under models/robots/."""
    return sorted(path.stem for path in robots_folder().glob("*.yaml"))


def is_robot_path(robot: str) -> bool:
    """Whether a scenario's `robot:` names a robot file's path (a YAML
    file), rather than a robot of models/robots/."""
    return Path(robot).suffix in (".yaml", ".yml")


def resolve_robot(robot: str, scenario_folder: Path | None = None) -> str:
    """A scenario's `robot:` made independent of the working directory: a
    robot's name as it is, a robot file's path made absolute. A relative
    path is taken from `scenario_folder` (the scenario file's folder);
    where no such file is there, from the working directory or the
    repository root, as before scenario-relative paths, with a warning."""
    if not is_robot_path(robot) or Path(robot).is_absolute():
        return robot
    candidates = ([scenario_folder / robot] if scenario_folder is not None else []) + [
        Path.cwd() / robot,
    ]
    found = next((path for path in candidates if path.is_file()), None)
    if found is None:
        where = f"beside the scenario ({scenario_folder})" if scenario_folder is not None else "here"
        raise RobotFileError(f"robot: no robot file {robot} {where}")
    if scenario_folder is not None and found != candidates[0]:
        LOGGER.warning(
            "robot: %s is not beside the scenario (%s); using %s (write the path from the scenario's folder)",
            robot,
            scenario_folder,
            found,
        )
    return str(found.resolve())


def _is_number(value) -> bool:
    """Whether `value` is a finite number (not a bool: YAML's true is no height)."""
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)


def _triple(name: str, field: str, value) -> Triple:
    if not (isinstance(value, list) and len(value) == 3 and all(map(_is_number, value))):
        raise RobotFileError(f"robot {name}: {field}: needs 3 numbers, got {value!r}")
    return tuple(float(v) for v in value)


def _joint_signs(name: str, value) -> dict[str, Triple]:
    """Per leg, the signs of `joint_signs`: one triple for every leg, or a
    mapping of the four legs to theirs."""
    if isinstance(value, dict):
        if set(value) != set(CANONICAL_LEGS):
            raise RobotFileError(
                f"robot {name}: joint_signs: per leg needs exactly the keys {', '.join(CANONICAL_LEGS)}"
            )
        signs = {leg: _triple(name, f"joint_signs.{leg}", value[leg]) for leg in CANONICAL_LEGS}
    else:
        signs = dict.fromkeys(CANONICAL_LEGS, _triple(name, "joint_signs", value))
    for leg, triple in signs.items():
        if any(abs(sign) != 1.0 for sign in triple):
            field = "joint_signs" if not isinstance(value, dict) else f"joint_signs.{leg}"
            raise RobotFileError(f"robot {name}: {field}: each must be 1 or -1")
    return signs


def load_robot_file(robot: str) -> RobotFile:
    """The robot file of `robot`: a name under models/robots/ or a path to a
    YAML file (relative: from the working directory; a scenario resolves
    its own with resolve_robot first);
    RobotFileError (one line) on any problem."""
    path = Path(robot)
    if not is_robot_path(robot):
        path = robots_folder() / f"{robot}.yaml"
        if not path.is_file():
            raise RobotFileError(f"robot: unknown robot {robot!r} (known: {', '.join(robot_names())})")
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
    if "urdf" not in data:
        raise RobotFileError(f"robot {name}: urdf: missing")
    values = dict(data)
    values["joint_signs"] = _joint_signs(name, values.get("joint_signs", [1, 1, 1]))
    robot_file = RobotFile(name=name, path=path, **values)
    if not robot_file.urdf_path.is_file():
        raise RobotFileError(f"robot {name}: urdf: no such file {robot_file.urdf_path}")
    return robot_file
