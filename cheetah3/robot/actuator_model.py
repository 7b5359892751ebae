"""The leg actuators' torque-speed limits: a permanent-magnet motor behind a
gearbox, fed from a battery through a current-controlled drive.

For a joint torque command tau at joint speed qdot, with gear ratio N, motor
torque constant K_t, winding resistance R, supply voltage V and motor torque
limit tau_m,max (the MIT ActuatorModel's physics, Cheetah 3 constants):

  current for the command   i   = tau / (N * 1.5 K_t)
  back-EMF                  e   = 2 K_t N qdot
  drive voltage             v   = clip(i R + e, -V, V)
  delivered joint torque    tau_out = N * clip(1.5 K_t (v - e) / R, +-tau_m,max)

so full torque holds up to the knee speed and falls linearly to zero at the
no-load speed V / (2 K_t N): 15.9 rad/s at the Cheetah 3's hips and 13.8 rad/s
at its knees at 65 V. Twice the voltage doubles those speeds ("30 rad/s legs").

The model is computed by the compiled core (cheetah3._core.ActuatorModel).

A robot's actuators (robot_actuators) are its robot file's `actuators`,
with the robot's own gear ratios; a robot file that gives none has them
derived from its URDF's effort and velocity limits (actuators_from_limits),
with a note saying so. ActuatorConfig's defaults are the Cheetah 3's, for
code that builds a configuration by hand; no robot file falls back on them.
"""

import dataclasses
import logging
from typing import TYPE_CHECKING

import numpy as np

from cheetah3 import _core
from cheetah3.config_fields import rules_of, setting, validate

if TYPE_CHECKING:
    from cheetah3.robot.robot_description import RobotDescription
    from cheetah3.robot.robot_file import RobotFile

LOGGER = logging.getLogger("cheetah3.robot")
# the motor facts a robot file's `actuators` must give (gear ratios are the robot's)
MOTOR_FIELDS = ("motor_torque_limit", "torque_constant", "resistance", "voltage")
# actuators derived from a URDF's limits (actuators_from_limits): the supply
# voltage assumed (the curve does not depend on it: the torque constant and
# resistance scale with it) and the part of the no-load speed up to which
# the full torque holds (as estimated for the Go1, models/robots/go1.yaml)
DERIVED_VOLTAGE = 24.0
DERIVED_FULL_TORQUE_SPEED_FRACTION = 0.6


@dataclasses.dataclass
class ActuatorConfig:
    """Motor constants per joint (abad, hip, knee), repeated for every leg.

    gear_ratios: N. motor_torque_limit: tau_m,max (N m at the motor).
    torque_constant: K_t (N m / A). resistance: R (ohm). voltage: V (V).
    enabled: false passes torques through unchanged (only the plant's effort
    limits then apply).
    """

    gear_ratios: list[float] = setting(
        default_factory=lambda: [7.66666666667, 7.66666666667, 8.846], length=3, above=0.0
    )
    motor_torque_limit: float = setting(27.2, unit="N m", above=0.0)
    torque_constant: float = setting(0.266, unit="N m/A", above=0.0)
    resistance: float = setting(0.45, unit="ohm", above=0.0)
    voltage: float = setting(65.0, unit="V", above=0.0)
    enabled: bool = True

    def joint_gear_ratios(self) -> np.ndarray:
        """(12,) gear ratio of every joint, canonical order."""
        return np.array(list(self.gear_ratios) * 4, dtype=float)

    def no_load_speeds(self) -> np.ndarray:
        """(3,) joint speeds (rad/s) at which no torque is left: V / (2 K_t N)."""
        return self.voltage / (2.0 * self.torque_constant * np.asarray(self.gear_ratios, dtype=float))

    def knee_speeds(self) -> np.ndarray:
        """(3,) highest joint speeds (rad/s) at which the full torque is available."""
        full_torque_current = self.motor_torque_limit / (1.5 * self.torque_constant)
        return (self.voltage - full_torque_current * self.resistance) / (
            2.0 * self.torque_constant * np.asarray(self.gear_ratios, dtype=float)
        )


def actuators_from_limits(
    gear_ratios: np.ndarray, effort_limits: np.ndarray, velocity_limits: np.ndarray
) -> "ActuatorConfig":
    """The actuators of a robot whose file gives none, from its joints'
    (abad, hip, knee: (3,) each) gear ratios N, effort limits (N m) and
    velocity limits (rad/s): the motor torque limit is the least effort
    limit over N; the no-load speed V / (2 K_t N) the least velocity limit
    (at the motor, over N), at DERIVED_VOLTAGE; the resistance holds the
    full torque up to DERIVED_FULL_TORQUE_SPEED_FRACTION of that speed.
    ValueError when a limit is missing (not positive and finite)."""
    gears, efforts, speeds = (
        np.asarray(values, dtype=float) for values in (gear_ratios, effort_limits, velocity_limits)
    )
    for name, values in (("effort", efforts), ("velocity", speeds)):
        if not np.all(np.isfinite(values) & (values > 0)):
            raise ValueError(f"the URDF's {name} limits {values.tolist()} cannot give them")
    motor_torque = float(np.min(efforts / gears))
    torque_constant = DERIVED_VOLTAGE / (2.0 * float(np.min(speeds * gears)))
    full_torque_current = motor_torque / (1.5 * torque_constant)
    resistance = (1.0 - DERIVED_FULL_TORQUE_SPEED_FRACTION) * DERIVED_VOLTAGE / full_torque_current
    return ActuatorConfig(
        gear_ratios=[float(g) for g in gears],
        motor_torque_limit=motor_torque,
        torque_constant=torque_constant,
        resistance=resistance,
        voltage=DERIVED_VOLTAGE,
    )


def robot_actuators(robot: "RobotFile", description: "RobotDescription") -> "ActuatorConfig":
    """The actuators of `robot` (its description gives the gear ratios and
    limits): its file's `actuators`, each of MOTOR_FIELDS given, on the
    robot's gear ratios; or, where the file has no `actuators`, derived from
    the URDF's limits (actuators_from_limits), with a note on the log.
    ValueError "actuators...: what is wrong" (one line)."""
    gears = description.gear_ratios[:3]
    if robot.actuators is None:
        try:
            config = actuators_from_limits(gears, description.effort_limits[:3], description.velocity_limits[:3])
        except ValueError as error:
            raise ValueError(f"actuators: missing, and {error}; give {', '.join(MOTOR_FIELDS)}") from None
        LOGGER.warning(
            "robot %s: no actuators in its file; from the URDF's limits: motor_torque_limit %.4g N m, "
            "torque_constant %.4g N m/A, resistance %.4g ohm at %g V (no-load speeds %s rad/s)",
            robot.name,
            config.motor_torque_limit,
            config.torque_constant,
            config.resistance,
            config.voltage,
            ", ".join(f"{v:.3g}" for v in config.no_load_speeds()),
        )
        return config
    fields = {field.name: field for field in dataclasses.fields(ActuatorConfig)}
    unknown = sorted(set(robot.actuators) - set(fields))
    if unknown:
        raise ValueError(f"actuators.{unknown[0]}: no such field (known: {', '.join(fields)})")
    missing = [name for name in MOTOR_FIELDS if name not in robot.actuators]
    if missing:
        raise ValueError(f"actuators.{missing[0]}: missing (give {', '.join(MOTOR_FIELDS)}, or leave actuators out)")
    for name in MOTOR_FIELDS:
        value = robot.actuators[name]
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ValueError(f"actuators.{name}: must be a number, got {value!r}")
    given = robot.actuators.get("gear_ratios")
    if given is not None:
        if problem := rules_of(fields["gear_ratios"]).problem(given):
            raise ValueError(f"actuators.gear_ratios: {problem}")
        if not np.allclose(given, gears, rtol=1e-6, atol=0.0):
            raise ValueError(
                f"actuators.gear_ratios: {list(given)} are not the robot's gear ratios {gears.tolist()} "
                "(leave them out: the robot's are used)"
            )
    config = ActuatorConfig(**{**robot.actuators, "gear_ratios": [float(g) for g in gears]})
    validate(config, "actuators")
    return config


def core_model(config: ActuatorConfig) -> _core.ActuatorModel:
    """The compiled model of `config` (cheetah3._core.ActuatorModel)."""
    return _core.ActuatorModel(
        np.asarray(config.gear_ratios, dtype=float),
        config.motor_torque_limit,
        config.torque_constant,
        config.resistance,
        config.voltage,
        config.enabled,
    )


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
