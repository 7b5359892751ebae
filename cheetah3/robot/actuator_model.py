"""The leg actuators' torque-speed limits, one actuator per canonical joint
(abad, hip, knee; the same on every leg).

An electric joint: a permanent-magnet motor behind a gearbox, fed from a
battery through a current-controlled drive. For a joint torque command tau
at joint speed qdot, with gear ratio N, motor torque constant K_t, winding
resistance R, supply voltage V and motor torque limit tau_m,max (the MIT
ActuatorModel's physics, Cheetah 3 constants):

  current for the command   i   = tau / (N * 1.5 K_t)
  back-EMF                  e   = 2 K_t N qdot
  drive voltage             v   = clip(i R + e, -V, V)
  delivered joint torque    tau_out = N * clip(1.5 K_t (v - e) / R, +-tau_m,max)

so full torque holds up to the knee speed and falls linearly to zero at the
no-load speed V / (2 K_t N): 15.9 rad/s at the Cheetah 3's hips and 13.8 rad/s
at its knees at 65 V. Twice the voltage doubles those speeds ("30 rad/s legs").

A hydraulic joint (`motor: none`, as HyQ's hip and knee): a torque limit T
(N m at the joint) and a speed limit S (rad/s) only; its full torque holds
up to HYDRAULIC_FULL_TORQUE_SPEED_FRACTION of S and falls linearly to none
at S (a valve-controlled actuator's torque falls as T (1 - (qdot / S)^2);
the line stays within T / 4 of that), and beyond S it brakes.

The model is computed by the compiled core (cheetah3._core.ActuatorModel).

ActuatorConfig holds one electric motor shared by the joints (its fields
motor_torque_limit, torque_constant, resistance, voltage) and, per joint,
an optional JointActuator of its own: a hydraulic one, or an electric motor
whose fields left out are the shared motor's (so that a scenario's
`actuators: {voltage: 130}` feeds every electric joint).

A robot's actuators (robot_actuators) are its robot file's `actuators`,
with the robot's own gear ratios: one motor model for every joint, or each
joint its own (abad, hip, knee); a robot file that gives none has them
derived from its URDF's effort and velocity limits, joint by joint
(actuators_from_limits), with a note saying so. ActuatorConfig's defaults
are the Cheetah 3's, for code that builds a configuration by hand; no robot
file falls back on them.
"""

import dataclasses
import logging
from typing import TYPE_CHECKING

import numpy as np

from cheetah3 import _core
from cheetah3.config_fields import rules_of, setting, validate
from cheetah3.robot.robot_description import RobotDescription, standing_joint_torques

if TYPE_CHECKING:
    from cheetah3.robot.robot_file import RobotFile

LOGGER = logging.getLogger("cheetah3.robot")
JOINTS = ("abad", "hip", "knee")
# the motor facts of one electric motor model (gear ratios are the robot's)
MOTOR_FIELDS = ("motor_torque_limit", "torque_constant", "resistance", "voltage")
# a hydraulic joint's facts (motor: none)
HYDRAULIC_FIELDS = ("torque_limit", "speed_limit")
# an electric joint given by its facts at the joint, its motor derived as from a URDF's limits
ELECTRIC_FACTS = ("torque_limit", "no_load_speed")
MOTOR_KINDS = ("electric", "none")
HYDRAULIC_FULL_TORQUE_SPEED_FRACTION = float(_core.HYDRAULIC_FULL_TORQUE_SPEED_FRACTION)
# actuators derived from a URDF's limits (actuators_from_limits): the supply
# voltage assumed (the curve does not depend on it: the torque constant and
# resistance scale with it) and the part of the no-load speed up to which
# the full torque holds (as estimated for the Go1, models/robots/go1.yaml)
DERIVED_VOLTAGE = 24.0
DERIVED_FULL_TORQUE_SPEED_FRACTION = 0.6


@dataclasses.dataclass
class JointActuator:
    """One joint's own actuator (that joint of every leg), in place of the
    shared motor of ActuatorConfig.

    motor: "electric", a motor behind the joint's gearbox (the robot's gear
    ratio): motor_torque_limit (N m at the motor), torque_constant (N m/A),
    resistance (ohm), voltage (V), each left out (null) the shared motor's;
    or "none", a hydraulic joint: torque_limit (N m at the joint) and
    speed_limit (rad/s), both needed, and no motor fields.
    """

    motor: str = setting("electric", choices=MOTOR_KINDS)
    motor_torque_limit: float | None = setting(None, unit="N m", above=0.0, optional=True)
    torque_constant: float | None = setting(None, unit="N m/A", above=0.0, optional=True)
    resistance: float | None = setting(None, unit="ohm", above=0.0, optional=True)
    voltage: float | None = setting(None, unit="V", above=0.0, optional=True)
    torque_limit: float | None = setting(None, unit="N m", above=0.0, optional=True)
    speed_limit: float | None = setting(None, unit="rad/s", above=0.0, optional=True)

    @property
    def hydraulic(self) -> bool:
        return self.motor == "none"

    def check(self) -> None:
        """ValueError "field: what is wrong" where the fields do not fit the kind."""
        motor_given = [name for name in MOTOR_FIELDS if getattr(self, name) is not None]
        hydraulic_given = [name for name in HYDRAULIC_FIELDS if getattr(self, name) is not None]
        if self.hydraulic:
            if motor_given:
                raise ValueError(f"{motor_given[0]}: a joint with motor: none has no motor model")
            missing = [name for name in HYDRAULIC_FIELDS if getattr(self, name) is None]
            if missing:
                raise ValueError(f"{missing[0]}: missing (motor: none needs {' and '.join(HYDRAULIC_FIELDS)})")
        elif hydraulic_given:
            raise ValueError(f"{hydraulic_given[0]}: only for a joint with motor: none (hydraulic)")


@dataclasses.dataclass
class ActuatorConfig:
    """The actuators of the joints (abad, hip, knee), repeated for every leg.

    gear_ratios: N. The shared electric motor: motor_torque_limit: tau_m,max
    (N m at the motor). torque_constant: K_t (N m / A). resistance: R (ohm).
    voltage: V (V). abad, hip, knee: a joint's own actuator (JointActuator;
    null: the shared motor). enabled: false passes torques through unchanged
    (only the plant's effort limits then apply).
    """

    gear_ratios: list[float] = setting(
        default_factory=lambda: [7.66666666667, 7.66666666667, 8.846], length=3, above=0.0
    )
    motor_torque_limit: float = setting(27.2, unit="N m", above=0.0)
    torque_constant: float = setting(0.266, unit="N m/A", above=0.0)
    resistance: float = setting(0.45, unit="ohm", above=0.0)
    voltage: float = setting(65.0, unit="V", above=0.0)
    abad: JointActuator | None = setting(None, optional=True)
    hip: JointActuator | None = setting(None, optional=True)
    knee: JointActuator | None = setting(None, optional=True)
    enabled: bool = True

    def joint_actuator(self, joint: str) -> JointActuator:
        """The actuator of `joint` (abad, hip or knee), complete: its own, the
        shared motor's fields in those it leaves out, or the shared motor."""
        own = getattr(self, joint)
        if own is not None and own.hydraulic:
            return own
        shared = {name: getattr(self, name) for name in MOTOR_FIELDS}
        if own is not None:
            shared.update({name: getattr(own, name) for name in MOTOR_FIELDS if getattr(own, name) is not None})
        return JointActuator(**shared)

    def hydraulic_joints(self) -> np.ndarray:
        """(3,) whether each joint (abad, hip, knee) is hydraulic."""
        return np.array([self.joint_actuator(joint).hydraulic for joint in JOINTS])

    def joint_values(self, name: str) -> np.ndarray:
        """(3,) field `name` of each joint's actuator (NaN where its kind has none)."""
        values = [getattr(self.joint_actuator(joint), name) for joint in JOINTS]
        return np.array([np.nan if value is None else value for value in values], dtype=float)

    def joint_gear_ratios(self) -> np.ndarray:
        """(12,) gear ratio of every joint, canonical order."""
        return np.array(list(self.gear_ratios) * 4, dtype=float)

    def stall_torques(self) -> np.ndarray:
        """(3,) the most torque each joint's actuator gives at rest (N m at the joint)."""
        hydraulic = self.hydraulic_joints()
        electric = np.asarray(self.gear_ratios, dtype=float) * self.joint_values("motor_torque_limit")
        return np.where(hydraulic, self.joint_values("torque_limit"), electric)

    def no_load_speeds(self) -> np.ndarray:
        """(3,) joint speeds (rad/s) at which no torque is left: V / (2 K_t N),
        a hydraulic joint's speed limit."""
        electric = self.joint_values("voltage") / (
            2.0 * self.joint_values("torque_constant") * np.asarray(self.gear_ratios, dtype=float)
        )
        return np.where(self.hydraulic_joints(), self.joint_values("speed_limit"), electric)

    def knee_speeds(self) -> np.ndarray:
        """(3,) highest joint speeds (rad/s) at which the full torque is available."""
        kt = self.joint_values("torque_constant")
        full_torque_current = self.joint_values("motor_torque_limit") / (1.5 * kt)
        electric = (self.joint_values("voltage") - full_torque_current * self.joint_values("resistance")) / (
            2.0 * kt * np.asarray(self.gear_ratios, dtype=float)
        )
        hydraulic = HYDRAULIC_FULL_TORQUE_SPEED_FRACTION * self.joint_values("speed_limit")
        return np.where(self.hydraulic_joints(), hydraulic, electric)

    def linear_stages(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Each joint's model (12,) each, canonical order) as two linear stages
        and two clips, v = clip(a tau + b qdot, +-v_max) and
        tau_out = clip(c (v - b qdot), +-tau_max): (a, b, v_max, c, tau_max).
        An electric joint's v is its drive voltage (a = R / (1.5 K_t N),
        b = 2 K_t N, v_max = V, c = 1 / a, tau_max = N tau_m,max); a
        hydraulic one's a torque (a = c = 1, b = T / ((1 - fraction) S),
        v_max = b S, tau_max = T)."""
        gear = self.joint_gear_ratios()
        hydraulic = np.tile(self.hydraulic_joints(), 4)

        def tiled(name: str) -> np.ndarray:
            return np.tile(self.joint_values(name), 4)

        kt, resistance = tiled("torque_constant"), tiled("resistance")
        torque, speed = tiled("torque_limit"), tiled("speed_limit")
        damping = torque / ((1.0 - HYDRAULIC_FULL_TORQUE_SPEED_FRACTION) * speed)
        with np.errstate(invalid="ignore"):  # the NaN of the kind a joint is not
            drive = np.where(hydraulic, 1.0, resistance / (gear * 1.5 * kt))
            back_emf = np.where(hydraulic, damping, 2.0 * kt * gear)
            drive_limit = np.where(hydraulic, damping * speed, tiled("voltage"))
            gain = np.where(hydraulic, 1.0, 1.5 * kt * gear / resistance)
            limit = np.where(hydraulic, torque, gear * tiled("motor_torque_limit"))
        return drive, back_emf, drive_limit, gain, limit


def _electric_motor(gear: float, torque_limit: float, no_load_speed: float) -> dict[str, float]:
    """The motor of an electric joint known by its gear ratio N, its torque
    limit (N m at the joint) and its no-load speed (rad/s): tau_m,max the
    torque limit over N, K_t from the no-load speed V / (2 K_t N) at
    DERIVED_VOLTAGE, R holding the full torque up to
    DERIVED_FULL_TORQUE_SPEED_FRACTION of that speed."""
    motor_torque = torque_limit / gear
    torque_constant = DERIVED_VOLTAGE / (2.0 * no_load_speed * gear)
    full_torque_current = motor_torque / (1.5 * torque_constant)
    resistance = (1.0 - DERIVED_FULL_TORQUE_SPEED_FRACTION) * DERIVED_VOLTAGE / full_torque_current
    return {
        "motor_torque_limit": float(motor_torque),
        "torque_constant": float(torque_constant),
        "resistance": float(resistance),
        "voltage": DERIVED_VOLTAGE,
    }


def _layered(gears: np.ndarray, joints: list["JointActuator"], shared: dict[str, float] | None) -> "ActuatorConfig":
    """The ActuatorConfig of complete per-joint actuators `joints` (abad, hip,
    knee), on a shared motor: `shared` (the four MOTOR_FIELDS), else the
    first electric joint's; each joint keeps as its own what differs from it."""
    if shared is None:
        first = next((joint for joint in joints if not joint.hydraulic), None)
        shared = {} if first is None else {name: getattr(first, name) for name in MOTOR_FIELDS}
    own = {}
    for name, joint in zip(JOINTS, joints):
        if joint.hydraulic:
            own[name] = joint
            continue
        differing = {field: getattr(joint, field) for field in MOTOR_FIELDS if getattr(joint, field) != shared[field]}
        if differing:
            own[name] = JointActuator(**differing)
    return ActuatorConfig(gear_ratios=[float(g) for g in gears], **shared, **own)


def actuators_from_limits(
    gear_ratios: np.ndarray, effort_limits: np.ndarray, velocity_limits: np.ndarray
) -> "ActuatorConfig":
    """The actuators of a robot whose file gives none, from its joints'
    (abad, hip, knee: (3,) each) gear ratios N, effort limits (N m) and
    velocity limits (rad/s): each joint an electric motor whose torque
    limit is its effort limit over N and whose no-load speed is its
    velocity limit (_electric_motor). Where the three joints' motors come
    out the same, one motor model serves them all (as the Go1's); where not
    (HyQ's ab/ad behind 100:1 beside its 1:1 hip and knee), each joint keeps
    its own.
    ValueError when a limit is missing (not positive and finite)."""
    gears, efforts, speeds = (
        np.asarray(values, dtype=float) for values in (gear_ratios, effort_limits, velocity_limits)
    )
    for name, values in (("effort", efforts), ("velocity", speeds)):
        if not np.all(np.isfinite(values) & (values > 0)):
            raise ValueError(f"the URDF's {name} limits {values.tolist()} cannot give them")
    motors = [_electric_motor(*facts) for facts in zip(gears, efforts, speeds)]
    return _layered(gears, [JointActuator(**motor) for motor in motors], None)


def robot_actuators(robot: "RobotFile", description: RobotDescription) -> "ActuatorConfig":
    """The actuators of `robot` (its description gives the gear ratios and
    limits): its file's `actuators` (_file_actuators) on the robot's gear
    ratios, or, where the file has none, derived from the URDF's limits
    joint by joint (actuators_from_limits), with a note on the log; either
    way able to hold the robot standing (_check_standing).
    ValueError "actuators...: what is wrong" (one line)."""
    gears = description.gear_ratios[:3]
    if robot.actuators is None:
        try:
            config = actuators_from_limits(gears, description.effort_limits[:3], description.velocity_limits[:3])
        except ValueError as error:
            raise ValueError(f"actuators: missing, and {error}; give {', '.join(MOTOR_FIELDS)}") from None
        LOGGER.warning("robot %s: no actuators in its file; from the URDF's limits: %s", robot.name, _described(config))
    else:
        config = _file_actuators(robot.actuators, gears)
    _check_standing(config, description, robot.actuators)
    return config


def _described(config: ActuatorConfig) -> str:
    """The actuators in a few words: the one motor model, or each joint's."""
    if all(getattr(config, joint) is None for joint in JOINTS):
        return (
            f"motor_torque_limit {config.motor_torque_limit:.4g} N m, torque_constant {config.torque_constant:.4g} "
            f"N m/A, resistance {config.resistance:.4g} ohm at {config.voltage:g} V "
            f"(no-load speeds {', '.join(f'{v:.3g}' for v in config.no_load_speeds())} rad/s)"
        )
    parts = []
    for joint, gear, stall, speed in zip(JOINTS, config.gear_ratios, config.stall_torques(), config.no_load_speeds()):
        motor = config.joint_actuator(joint)
        parts.append(
            f"{joint} {stall:.4g} N m at {gear:g}:1 (motor_torque_limit {motor.motor_torque_limit:.4g} N m, "
            f"torque_constant {motor.torque_constant:.4g} N m/A, resistance {motor.resistance:.4g} ohm at "
            f"{motor.voltage:g} V), no-load speed {speed:.3g} rad/s"
        )
    return "each joint its own motor: " + "; ".join(parts)


def _number(where: str, value) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ValueError(f"{where}: must be a number, got {value!r}")
    return float(value)


def _check_gear_ratios(where: str, given, gears: np.ndarray) -> None:
    """ValueError where a robot file's actuators name gear ratios that are not the robot's."""
    if not np.allclose(given, gears, rtol=1e-6, atol=0.0):
        shown = list(given) if isinstance(given, (list, tuple)) else given
        robot_gears = gears.tolist() if np.ndim(gears) else float(gears)
        raise ValueError(
            f"{where}: {shown} are not the robot's gear ratios {robot_gears} (leave them out: the robot's are used)"
            if np.ndim(gears)
            else f"{where}: {shown} is not the robot's gear ratio {robot_gears} (leave it out: the robot's is used)"
        )


def _file_actuators(given: dict, gears: np.ndarray) -> ActuatorConfig:
    """The ActuatorConfig of a robot file's `actuators`: one motor model (the
    four MOTOR_FIELDS) for every joint, and/or each joint (abad, hip, knee)
    its own: `{motor: none, torque_limit, speed_limit}` (hydraulic),
    `{torque_limit, no_load_speed}` (an electric motor derived from them,
    as from a URDF's limits), or motor fields (those left out the shared
    motor's); a joint's `gear_ratio`, if given, must be the robot's."""
    fields = [field.name for field in dataclasses.fields(ActuatorConfig)]
    unknown = sorted(set(given) - set(fields))
    if unknown:
        raise ValueError(f"actuators.{unknown[0]}: no such field (known: {', '.join(fields)})")
    named = [joint for joint in JOINTS if joint in given]
    shared_given = [name for name in MOTOR_FIELDS if name in given]
    shared = None
    if shared_given or len(named) < len(JOINTS):
        missing = [name for name in MOTOR_FIELDS if name not in given]
        if missing:
            hint = ", or leave actuators out" if not named else f", or give {' and '.join(JOINTS)} each its own"
            raise ValueError(f"actuators.{missing[0]}: missing (give {', '.join(MOTOR_FIELDS)}{hint})")
        shared = {name: _number(f"actuators.{name}", given[name]) for name in MOTOR_FIELDS}
    if given.get("gear_ratios") is not None:
        if problem := rules_of(next(f for f in dataclasses.fields(ActuatorConfig) if f.name == "gear_ratios")).problem(
            given["gear_ratios"]
        ):
            raise ValueError(f"actuators.gear_ratios: {problem}")
        _check_gear_ratios("actuators.gear_ratios", given["gear_ratios"], gears)
    joints = []
    for index, joint in enumerate(JOINTS):
        entry = given.get(joint)
        if entry is None:
            joints.append(JointActuator(**shared))
            continue
        joints.append(_joint_actuator(f"actuators.{joint}", entry, float(gears[index]), shared))
    config = _layered(gears, joints, shared)
    if "enabled" in given:
        config.enabled = given["enabled"]
    validate(config, "actuators")
    return config


def _joint_actuator(where: str, entry, gear: float, shared: dict[str, float] | None) -> JointActuator:
    """One joint's complete actuator from its entry in a robot file's `actuators`."""
    known = ("motor", "gear_ratio", *MOTOR_FIELDS, *HYDRAULIC_FIELDS, "no_load_speed")
    if not isinstance(entry, dict):
        raise ValueError(f"{where}: must be a mapping of {', '.join(known)}")
    unknown = sorted(set(entry) - set(known))
    if unknown:
        raise ValueError(f"{where}.{unknown[0]}: no such field (known: {', '.join(known)})")
    values = {name: _number(f"{where}.{name}", value) for name, value in entry.items() if name != "motor"}
    if "gear_ratio" in values:
        _check_gear_ratios(f"{where}.gear_ratio", values.pop("gear_ratio"), np.float64(gear))
    motor = entry.get("motor", "electric")
    if motor not in MOTOR_KINDS:
        raise ValueError(f"{where}.motor: unknown value {motor!r}; choose one of {MOTOR_KINDS}")
    if motor == "none":
        extra = sorted(set(values) - set(HYDRAULIC_FIELDS))
        if extra:
            raise ValueError(f"{where}.{extra[0]}: a joint with motor: none has only {' and '.join(HYDRAULIC_FIELDS)}")
        missing = [name for name in HYDRAULIC_FIELDS if name not in values]
        if missing:
            raise ValueError(f"{where}.{missing[0]}: missing (motor: none needs {' and '.join(HYDRAULIC_FIELDS)})")
        return JointActuator(motor="none", **values)
    if "speed_limit" in values:
        raise ValueError(f"{where}.speed_limit: only for motor: none (an electric joint gives its no_load_speed)")
    facts = [name for name in ELECTRIC_FACTS if name in values]
    if facts:
        motor_given = sorted(set(values) & set(MOTOR_FIELDS))
        if motor_given:
            raise ValueError(f"{where}.{motor_given[0]}: give either {' and '.join(ELECTRIC_FACTS)} or motor fields")
        missing = [name for name in ELECTRIC_FACTS if name not in values]
        if missing:
            raise ValueError(f"{where}.{missing[0]}: missing (with {facts[0]}, give {' and '.join(ELECTRIC_FACTS)})")
        for name in ELECTRIC_FACTS:
            if not values[name] > 0:
                raise ValueError(f"{where}.{name}: must be positive, got {values[name]:g}")
        return JointActuator(**_electric_motor(gear, values["torque_limit"], values["no_load_speed"]))
    missing = [name for name in MOTOR_FIELDS if name not in values and (shared is None)]
    if missing:
        raise ValueError(
            f"{where}.{missing[0]}: missing (give {', '.join(MOTOR_FIELDS)}, or {' and '.join(ELECTRIC_FACTS)}, "
            f"or motor: none with {' and '.join(HYDRAULIC_FIELDS)})"
        )
    return JointActuator(**{**(shared or {}), **values})


def _check_standing(config: "ActuatorConfig", description: RobotDescription, given: dict | None) -> None:
    """ValueError (one line) where a joint's actuator, or its URDF effort
    limit, gives less torque than holding the robot standing at its
    nominal height needs (standing_joint_torques): a robot that could not
    stand, let alone walk."""
    needed = np.abs(standing_joint_torques(description)).reshape(4, 3).max(axis=0)
    efforts = description.effort_limits.reshape(4, 3).min(axis=0)
    available = np.minimum(config.stall_torques(), efforts)
    short = [index for index in range(len(JOINTS)) if available[index] < needed[index]]
    if not short:
        return
    joints = " and ".join(JOINTS[index] for index in short)
    torques = " and ".join(f"{available[index]:.3g}" for index in short)
    standing = (
        f"holding the robot standing at {description.nominal_body_height:.3g} m needs "
        f"{' and '.join(f'{needed[index]:.3g}' for index in short)} N m"
    )
    if any(efforts[index] < config.stall_torques()[index] for index in short):
        raise ValueError(f"effort_limits: the URDF's give the {joints} {torques} N m, and {standing}")
    if given is not None and not any(joint in given for joint in JOINTS):
        gears = ", ".join(f"{g:g}" for g in config.gear_ratios)
        raise ValueError(
            f"actuators: one motor model cannot fit these joints: at gear ratios {gears} it gives the {joints} "
            f"{torques} N m, and {standing}; give each joint its own (actuators: {{abad: ..., hip: ..., knee: ...}})"
        )
    verb = "gets" if len(short) == 1 else "get"
    raise ValueError(f"actuators.{JOINTS[short[0]]}: the {joints} {verb} {torques} N m, and {standing}")


def core_model(config: ActuatorConfig) -> _core.ActuatorModel:
    """The compiled model of `config` (cheetah3._core.ActuatorModel)."""
    parameters = _core.ActuatorParameters()
    parameters.joints = [
        _joint_parameters(config.joint_actuator(joint), gear) for joint, gear in zip(JOINTS, config.gear_ratios)
    ]
    parameters.enabled = config.enabled
    return _core.ActuatorModel(parameters)


def _joint_parameters(joint: JointActuator, gear_ratio: float) -> _core.JointActuatorParameters:
    """The core's parameters of one complete joint actuator, field by field
    (NaN in the fields of the kind it is not: the core ignores them)."""
    parameters = _core.JointActuatorParameters()
    parameters.electric = not joint.hydraulic
    parameters.gear_ratio = float(gear_ratio)
    for name in (*MOTOR_FIELDS, *HYDRAULIC_FIELDS):
        value = getattr(joint, name)
        setattr(parameters, name, np.nan if value is None else float(value))
    return parameters


def delivered_torques(config: ActuatorConfig, commanded: np.ndarray, joint_velocities: np.ndarray) -> np.ndarray:
    """(12,) joint torques the actuators deliver for the commanded ones at
    the given joint speeds (see the module docstring)."""
    return core_model(config).delivered_torques(np.asarray(commanded, dtype=float), np.asarray(joint_velocities))


def torque_limits(
    config: ActuatorConfig, joint_velocities: np.ndarray, effort_limits: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """(lower, upper), each (12,): the most negative and most positive joint
    torques the actuators can deliver at these joint speeds (N m), also
    within the joints' effort limits."""
    return core_model(config).torque_limits(
        np.asarray(joint_velocities, dtype=float), np.asarray(effort_limits, dtype=float)
    )
