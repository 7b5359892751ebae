"""A robot's URDF in this code base's conventions, written from the robot's
own URDF and its robot file (cheetah3.robot.robot_file).

The canonical model names the floating body `body`, the leg joints
`{FR,FL,HR,HL}_{abad,hip,knee}` with axes abad about +x and hip and knee
about -y (a joint whose robot file sign is -1 has its axis and limits
flipped, so that canonical angle = sign * URDF angle; the signs may
differ from leg to leg), and the feet
`{leg}_foot`, each with a sphere of the robot file's foot radius. It keeps
the URDF's masses, inertias and joint placements as they are. Besides:

* a massless root link welded to the body (Unitree's `base`) is removed, so
  that the body is the floating link;
* collision geometry is kept only on the body, thighs, shanks and feet, and
  only primitive shapes (boxes, cylinders, spheres): meshes need a package
  map and formats Drake may not read; self-collision is filtered out, as
  these models were not built for it;
* mesh visuals are replaced by the kept collision shapes;
* materials are written into the visuals that use them, one colour per
  name (a URDF that defines `black` at the top and again, another colour,
  in a link is renamed apart: Drake rejects the second definition);
  textures are dropped;
* joint friction is dropped (MultibodyPlant does not model it), damping
  kept, and the joints' ROS safety_controller and calibration dropped;
* each leg joint gets a transmission with drake:rotor_inertia and
  drake:gear_ratio (Drake makes actuators from them): the robot file's
  values where it gives them, else the URDF's own transmission's
  (drake:rotor_inertia, drake:gear_ratio, or ROS's mechanicalReduction);
  a joint left without one is a one-line RobotFileError.

The copy is written once per content under the system's temporary folder
and reused; before it is kept, Drake parses it, and a copy Drake cannot
read is a one-line RobotFileError naming what it said. Drake's parser
warnings on a model (HyQ's dummy links' inertias: 4 warnings of 8 lines)
are summarised in one line naming the links (add_robot_model), their text
at DEBUG.
"""

from __future__ import annotations

import contextlib
import copy
import hashlib
import logging
import os
import re
import tempfile
import xml.etree.ElementTree as ElementTree
from pathlib import Path

from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import AddMultibodyPlantSceneGraph
from pydrake.systems.framework import DiagramBuilder

from cheetah3.robot.robot_file import CANONICAL_JOINTS, CANONICAL_LEGS, RobotFile, RobotFileError

LOGGER = logging.getLogger("cheetah3.robot")
DRAKE_NAMESPACE = "http://drake.mit.edu"
PRIMITIVE_SHAPES = ("box", "cylinder", "sphere")
UNREAD_JOINT_TAGS = ("safety_controller", "calibration")
FORMAT_VERSION = "5"  # bump when the writer changes what it writes

ElementTree.register_namespace("drake", DRAKE_NAMESPACE)


def _drake(tag: str) -> str:
    return f"{{{DRAKE_NAMESPACE}}}{tag}"


def canonical_urdf(robot: RobotFile) -> Path:
    """The canonical URDF of `robot` (its own URDF when already canonical)."""
    if robot.canonical:
        return robot.urdf_path
    source = robot.urdf_path.read_bytes()
    digest = hashlib.sha256(source + robot.path.read_bytes() + FORMAT_VERSION.encode()).hexdigest()[:12]
    target = Path(tempfile.gettempdir()) / "cheetah3-robots" / f"{robot.name}-{digest}.urdf"
    text = canonical_urdf_text(robot, source)  # each time: its checks and notes hold for a copy kept too
    if not target.is_file():
        target.parent.mkdir(parents=True, exist_ok=True)
        partial = target.with_suffix(f".{os.getpid()}.partial.urdf")
        partial.write_text(text)
        try:
            _check_drake_reads(partial, robot)
        except RobotFileError:
            partial.unlink()
            raise
        os.replace(partial, target)  # atomic: processes writing at once write the same bytes
    return target


def _check_drake_reads(path: Path, robot: RobotFile) -> None:
    """Parses the canonical copy at `path` into a throwaway plant, as the
    simulation will; RobotFileError with Drake's first line if it fails."""
    plant, _ = AddMultibodyPlantSceneGraph(DiagramBuilder(), 0.0)  # the collision filters need a scene graph
    try:
        add_robot_model(Parser(plant), path)
    except RuntimeError as error:
        said = str(error).strip().splitlines()[0].replace(str(path), "the canonical copy")
        raise RobotFileError(
            f"robot {robot.name}: urdf: Drake cannot read the canonical copy of {robot.urdf}: {said}"
        ) from None


def add_robot_model(parser: Parser, urdf: str | Path) -> list:
    """Parser.AddModels of the model file `urdf`, with Drake's warnings on
    it summarised in one line on the cheetah3.robot logger
    (summarised_parser_warnings); the model instances added."""
    with summarised_parser_warnings(Path(urdf)):
        return parser.AddModels(str(urdf))


class _ParserWarnings(logging.Filter):
    """Holds back the records of Drake's logger that are warnings on one file."""

    def __init__(self, urdf: Path):
        super().__init__()
        self.prefix = f"{urdf}:"
        self.held: list[str] = []

    def filter(self, record: logging.LogRecord) -> bool:
        message = record.getMessage()
        if record.levelno == logging.WARNING and message.startswith(self.prefix):
            self.held.append(message)
            return False
        return True


@contextlib.contextmanager
def summarised_parser_warnings(urdf: Path):
    """While the block parses `urdf`, Drake's warnings on it (`FILE:LINE:
    warning: ...`, several lines each) are held back; then one WARNING
    names how many, the links they are on and the first one's first line,
    and each in full goes to DEBUG."""
    drake = logging.getLogger("drake")
    held = _ParserWarnings(urdf)
    drake.addFilter(held)
    try:
        yield
    finally:
        drake.removeFilter(held)
    if not held.held:
        return
    lines = urdf.read_text(encoding="utf-8").splitlines()
    links = []
    for message in held.held:
        LOGGER.debug("%s", message)
        number = re.match(r"(\d+):", message[len(held.prefix) :])
        link = _enclosing_link(lines, int(number.group(1))) if number else None
        if link is not None and link not in links:
            links.append(link)
    # the first warning in one line, without its matrices' rows
    first = held.held[0][len(held.prefix) :].split("warning:", 1)[-1]
    first = " ".join(re.sub(r"\[[^\]]*\]", " ", first).split())
    first = first if len(first) <= 200 else first[:197] + "..."
    LOGGER.warning(
        "Drake warns %d times on %s, on the links %s: %s (each in full at DEBUG on the cheetah3.robot logger)",
        len(held.held),
        urdf.name,
        ", ".join(links) if links else "(none named)",
        first,
    )


def _enclosing_link(lines: list[str], number: int) -> str | None:
    """The name of the <link> that line `number` (1-based) of a URDF is in."""
    for line in reversed(lines[:number]):
        if found := re.search(r"<link\b[^>]*\bname=\"([^\"]+)\"", line):
            return found.group(1)
        if re.search(r"<(joint|transmission)\b", line):
            return None
    return None


def canonical_urdf_text(robot: RobotFile, source: bytes) -> str:
    """The canonical URDF of `robot`, from the bytes of its own URDF."""

    def fail(message: str) -> None:
        raise RobotFileError(f"robot {robot.name}: {message}")

    try:
        root = ElementTree.fromstring(source)
    except ElementTree.ParseError as error:
        fail(f"urdf: {robot.urdf} is not valid XML ({error})")
    if root.tag != "robot":
        fail(f"urdf: {robot.urdf} is not a URDF (its root element is <{root.tag}>, not <robot>)")
    root.set("name", robot.name)
    links = {link.get("name"): link for link in root.findall("link")}
    joints = {joint.get("name"): joint for joint in root.findall("joint")}

    leg_joints = {}
    for leg in CANONICAL_LEGS:
        for joint in CANONICAL_JOINTS:
            name = robot.urdf_joint(leg, joint)
            if name not in joints:
                fail(f"joints: the URDF has no joint {name!r} (the {leg} {joint})")
            leg_joints[(leg, joint)] = joints[name]
    for leg in CANONICAL_LEGS:
        if robot.urdf_foot(leg) not in links:
            fail(f"foot_link: the URDF has no link {robot.urdf_foot(leg)!r}")
    if robot.body_link not in links:
        fail(f"body_link: the URDF has no link {robot.body_link!r}")
    foot_radius = robot.foot_radius if robot.foot_radius is not None else _foot_sphere_radius(links, robot)
    if foot_radius is None:
        fail(f"foot_radius: the URDF's {robot.urdf_foot('FR')!r} has no collision sphere; give foot_radius")
    transmissions = _leg_transmissions(root, robot, leg_joints, fail)

    _make_body_the_root(root, robot, links, joints, fail)
    collision_links = {robot.body_link} | {robot.urdf_foot(leg) for leg in CANONICAL_LEGS}
    collision_links |= {
        leg_joints[(leg, j)].find("child").get("link") for leg in CANONICAL_LEGS for j in ("hip", "knee")
    }

    # joints: canonical names, and axes flipped to the canonical directions
    for (leg, joint), element in leg_joints.items():
        element.set("name", f"{leg}_{joint}")
        index = CANONICAL_JOINTS.index(joint)
        if robot.joint_sign(leg, joint) < 0:
            _flip(element)
        _set_limits(element, robot, leg, index)

    # links: the body, the feet, and no link named like a canonical joint
    canonical_joint_names = {f"{leg}_{joint}" for leg in CANONICAL_LEGS for joint in CANONICAL_JOINTS}
    renames = {robot.body_link: "body", **{robot.urdf_foot(leg): f"{leg}_foot" for leg in CANONICAL_LEGS}}
    for name in links:
        if name not in renames and name in canonical_joint_names:
            renames[name] = f"{name}_link"
    for name, link in links.items():
        _keep_primitive_geometry(link, keep_collisions=name in collision_links)
    for leg in CANONICAL_LEGS:
        _make_foot_sphere(links[robot.urdf_foot(leg)], foot_radius)
    body = links[robot.body_link]
    if body.find("collision/geometry/box") is None:
        if robot.body_size is None:
            fail("body_size: the body link has no collision box, so the robot file must give one")
        _add_shape(body, "box", {"size": " ".join(f"{v:g}" for v in robot.body_size)})
    for name, link in links.items():
        link.set("name", renames.get(name, name))
    for joint in root.findall("joint"):
        for end in ("parent", "child"):
            element = joint.find(end)
            element.set("link", renames.get(element.get("link"), element.get("link")))

    for dynamics in root.iter("dynamics"):
        dynamics.attrib.pop("friction", None)
    for joint in root.findall("joint"):  # ROS controller settings, which Drake warns of and ignores
        for tag in UNREAD_JOINT_TAGS:
            for element in joint.findall(tag):
                joint.remove(element)
    for transmission in root.findall("transmission"):
        root.remove(transmission)
    for (leg, joint), (rotor_inertia, gear_ratio) in transmissions.items():
        _add_transmission(root, f"{leg}_{joint}", rotor_inertia, gear_ratio)
    _resolve_materials(root)
    group = ElementTree.SubElement(root, _drake("collision_filter_group"), {"name": "robot_links"})
    for link in root.findall("link"):
        ElementTree.SubElement(group, _drake("member"), {"link": link.get("name")})
    ElementTree.SubElement(group, _drake("ignored_collision_filter_group"), {"name": "robot_links"})

    ElementTree.indent(root)
    header = (
        f"<!-- Written by cheetah3.robot.canonical_urdf from {robot.urdf} and {robot.path.name}: "
        "canonical names and axes; do not edit. -->\n"
    )
    return '<?xml version="1.0"?>\n' + header + ElementTree.tostring(root, encoding="unicode") + "\n"


def _foot_sphere_radius(links: dict, robot: RobotFile) -> float | None:
    """The radius of the foot links' collision sphere (the same on every
    foot, centred on the foot link's origin), or None."""
    radii = set()
    for leg in CANONICAL_LEGS:
        sphere = links[robot.urdf_foot(leg)].find("collision/geometry/sphere")
        origin = links[robot.urdf_foot(leg)].find("collision/origin")
        centred = origin is None or all(float(v) == 0.0 for v in origin.get("xyz", "0 0 0").split())
        if sphere is None or not centred:
            return None
        radii.add(float(sphere.get("radius")))
    return radii.pop() if len(radii) == 1 else None


def _leg_transmissions(root, robot: RobotFile, leg_joints: dict, fail) -> dict[tuple[str, str], tuple[float, float]]:
    """(leg, joint) -> (rotor inertia, gear ratio): the robot file's where it
    gives them, else what the URDF's transmission of that joint declares."""
    declared = urdf_transmissions(root)
    result = {}
    for (leg, joint), element in leg_joints.items():
        index = CANONICAL_JOINTS.index(joint)
        urdf_name = element.get("name")
        urdf_rotor, urdf_gear = declared.get(urdf_name, (None, None))
        values = []
        for field, urdf_value in (("rotor_inertias", urdf_rotor), ("gear_ratios", urdf_gear)):
            given = getattr(robot, field)
            value = given[index] if given is not None else urdf_value
            if value is None:
                what = "rotor inertia" if field == "rotor_inertias" else "gear ratio"
                fail(
                    f"{field}: the URDF declares no {what} for {urdf_name!r} (the {leg} {joint}); "
                    f"give {field} (abad, hip, knee) in the robot file"
                )
            values.append(value)
        result[(leg, joint)] = (values[0], values[1])
    if robot.gear_ratios is None and all(gear == 1.0 for _, gear in result.values()):
        LOGGER.warning(
            "robot %s: the URDF's transmissions say 1:1 at every joint (direct drive, or a ROS placeholder?); "
            "give gear_ratios in the robot file if its motors are geared",
            robot.name,
        )
    return result


def urdf_transmissions(root) -> dict[str, tuple[float | None, float | None]]:
    """URDF joint name -> (rotor inertia, gear ratio) its transmission
    declares (None where it declares none): drake:rotor_inertia and
    drake:gear_ratio, or a ROS transmission's mechanicalReduction (on the
    actuator, or on the transmission itself in the old format)."""
    result = {}
    for transmission in root.findall("transmission"):
        joint = transmission.find("joint")
        if joint is None or joint.get("name") is None:
            continue
        actuator = transmission.find("actuator")
        places = ([actuator] if actuator is not None else []) + [transmission]
        rotor = _declared_number(places, _drake("rotor_inertia"))
        gear = _declared_number(places, _drake("gear_ratio"))
        result[joint.get("name")] = (
            rotor,
            gear if gear is not None else _declared_number(places, "mechanicalReduction"),
        )
    return result


def _declared_number(places: list, tag: str) -> float | None:
    """The number of the first <tag> (its value attribute, or its text) in
    `places`, or None (none there, or not a number)."""
    for place in places:
        element = place.find(tag)
        if element is not None:
            try:
                return float(element.get("value", element.text))
            except (TypeError, ValueError):
                return None
    return None


def _resolve_materials(root) -> None:
    """Writes each visual's colour into its own material and drops the
    top-level definitions: one name, one colour (a name defined again with
    another colour is renamed, NAME_2, ...); a texture, or a name defined
    nowhere, leaves the visual without a material."""
    defined = {}
    for material in root.findall("material"):
        if material.find("color") is not None:
            defined.setdefault(material.get("name"), material.find("color"))
        root.remove(material)
    colours = {}  # name written -> rgba
    for visual in root.iter("visual"):
        material = visual.find("material")
        if material is None:
            continue
        color = material.find("color")
        color = defined.get(material.get("name")) if color is None else color
        rgba = _rgba(color)
        if rgba is None:
            visual.remove(material)
            continue
        base = material.get("name") or "colour"
        name, count = base, 1
        while colours.setdefault(name, rgba) != rgba:
            count += 1
            name = f"{base}_{count}"
        material.clear()
        material.set("name", name)
        ElementTree.SubElement(material, "color", {"rgba": rgba})


def _rgba(color) -> str | None:
    """A <color>'s rgba as four numbers, or None (absent or malformed)."""
    try:
        values = [float(v) for v in color.get("rgba", "").split()]
    except (AttributeError, ValueError):
        return None
    return " ".join(f"{v:g}" for v in values) if len(values) == 4 else None


def _make_body_the_root(root, robot: RobotFile, links: dict, joints: dict, fail) -> None:
    """Removes a massless root link welded to the body (and its joint)."""
    parents = [joint for joint in joints.values() if joint.find("child").get("link") == robot.body_link]
    if not parents:
        return
    joint = parents[0]
    parent = joint.find("parent").get("link")
    other_children = [j for j in joints.values() if j.find("parent").get("link") == parent and j is not joint]
    mass = links[parent].find("inertial/mass")
    massless = mass is None or float(mass.get("value")) < 1e-4
    if joint.get("type") != "fixed" or other_children or not massless:
        fail(f"body_link: {robot.body_link!r} is not the URDF's root, nor welded to a massless root link")
    root.remove(joint)
    root.remove(links.pop(parent))
    del joints[joint.get("name")]


def _flip(joint) -> None:
    """Reverses a revolute joint's axis and its position limits."""
    axis = joint.find("axis")
    if axis is None:
        axis = ElementTree.SubElement(joint, "axis", {"xyz": "1 0 0"})
    axis.set("xyz", " ".join(f"{-float(v):g}" for v in axis.get("xyz").split()))
    limit = joint.find("limit")
    if limit is not None and limit.get("lower") is not None and limit.get("upper") is not None:
        lower, upper = float(limit.get("lower")), float(limit.get("upper"))
        limit.set("lower", repr(-upper))
        limit.set("upper", repr(-lower))


def _set_limits(joint, robot: RobotFile, leg: str, index: int) -> None:
    """The robot file's limits of canonical joint `index` where it gives
    them (the hip's and knee's mirrored on a leg whose knee bends forward)."""
    limit = joint.find("limit")
    if limit is None:
        limit = ElementTree.SubElement(joint, "limit")
    if robot.joint_limits is not None and robot.joint_limits[index] is not None:
        lower, upper = robot.joint_limits[index]
        if index > 0 and leg in (robot.knees_forward or ()):
            lower, upper = -upper, -lower
        limit.set("lower", repr(lower))
        limit.set("upper", repr(upper))
    for field, attribute in (("effort_limits", "effort"), ("velocity_limits", "velocity")):
        values = getattr(robot, field)
        if values is not None:
            limit.set(attribute, repr(values[index]))


def _keep_primitive_geometry(link, keep_collisions: bool) -> None:
    """Drops mesh geometry and, unless kept, the collisions; a link left
    without visuals shows its primitive collision shapes."""
    collisions = [c for c in link.findall("collision") if _shape(c) in PRIMITIVE_SHAPES]
    for element in link.findall("collision") + link.findall("visual"):
        if _shape(element) not in PRIMITIVE_SHAPES or element.tag == "collision":
            link.remove(element)
    if not link.findall("visual"):
        for collision in collisions:
            visual = copy.deepcopy(collision)
            visual.tag = "visual"
            visual.attrib.pop("name", None)
            link.append(visual)
    if keep_collisions:
        for collision in collisions:
            link.append(collision)


def _shape(element) -> str | None:
    geometry = element.find("geometry")
    return None if geometry is None or len(geometry) == 0 else geometry[0].tag


def _make_foot_sphere(link, radius: float) -> None:
    for element in link.findall("collision") + link.findall("visual"):
        link.remove(element)
    for tag in ("visual", "collision"):
        _add_shape(link, "sphere", {"radius": f"{radius:g}"}, tag)


def _add_shape(link, shape: str, attributes: dict, tag: str = "collision") -> None:
    element = ElementTree.SubElement(link, tag)
    ElementTree.SubElement(element, "origin", {"xyz": "0 0 0", "rpy": "0 0 0"})
    ElementTree.SubElement(ElementTree.SubElement(element, "geometry"), shape, attributes)


def _add_transmission(root, joint: str, rotor_inertia: float, gear_ratio: float) -> None:
    transmission = ElementTree.SubElement(root, "transmission", {"name": f"{joint}_transmission"})
    ElementTree.SubElement(transmission, "type").text = "transmission_interface/SimpleTransmission"
    joint_element = ElementTree.SubElement(transmission, "joint", {"name": joint})
    ElementTree.SubElement(joint_element, "hardwareInterface").text = "EffortJointInterface"
    actuator = ElementTree.SubElement(transmission, "actuator", {"name": f"{joint}_motor"})
    ElementTree.SubElement(actuator, _drake("rotor_inertia"), {"value": repr(rotor_inertia)})
    ElementTree.SubElement(actuator, _drake("gear_ratio"), {"value": repr(gear_ratio)})
