"""One controller configuration for every robot: the gains, weights and gait
timings tuned on the Cheetah 3, scaled to another robot from the two
robots' descriptions by dynamic similarity.

Three ratios, robot over Cheetah 3 (RobotScale):
  mass      s_m = m / m_ref, the total masses;
  length    s_L = l / l_ref, the legs' lengths (thigh + shank);
  time      s_t = sqrt(s_L): at the same Froude number v^2 / (g l) the
            motions are the same in shape, with times scaled by s_t,
            speeds by sqrt(s_L), and forces by s_m (gravity is the same);
and, per body axis, how the robot's inertia departs from that similarity,
  inertia   s_I = (I / I_ref) / (s_m s_L^2)   (the composite bodies standing).

Every dimensional field of ControllerConfig is scaled by its dimension
(its mass, length and time powers, declared on the field; DIMENSIONS): forces by s_m, lengths by s_L,
speeds by sqrt(s_L), rates by 1 / s_t, dampings accordingly. The MPC's cost
(eq. 29) keeps its balance between state errors and forces: the force
weight alpha goes with 1 / s_m^2, the position and velocity weights with
the squares of their scales, and each angle's weight with s_I^2 of its
axis (and its rate's weight with s_I^2 s_t^2), so that an angle error
costs what the forces that correct it cost. The swing gains need no more:
eq. 3's Kp = omega^2 Lambda already scales with the leg's own operational
space inertia, reflected rotor inertia included; omega goes with 1 / s_t.

A gait's period and its timings scale by s_t (its MPC step rounded to the
millisecond, the leg controller's period), its lengths by s_L, and its
measured top speed by sqrt(s_L) (only a guess for the warning, until that
robot's envelope is measured).
"""

import copy
import dataclasses
import math

import numpy as np

from cheetah3.config_fields import dimensions, renamed_field
from cheetah3.controller_config import ControllerConfig
from cheetah3.gait.gait_table import GaitTable
from cheetah3.robot.robot_description import RobotDescription, composite_rigid_body

REFERENCE_ROBOT = "cheetah3"  # the robot the defaults were tuned on
# (mass, length, time) powers of the scaled fields, as each field declares
# its own (cheetah3.config_fields.setting)
DIMENSIONS = dimensions(ControllerConfig)
# the MPC state (roll, pitch, yaw, x, y, z, omega_x, omega_y, omega_z, vx,
# vy, vz): 0 angle, 1 position, 2 angular rate, 3 velocity
STATE_KINDS = (0, 0, 0, 1, 1, 1, 2, 2, 2, 3, 3, 3)


@dataclasses.dataclass(frozen=True)
class RobotScale:
    """The ratios of a robot to the reference robot (see the module docstring)."""

    mass: float = 1.0
    length: float = 1.0
    inertia: tuple[float, float, float] = (1.0, 1.0, 1.0)

    @property
    def time(self) -> float:
        return math.sqrt(self.length)

    @classmethod
    def between(cls, robot: RobotDescription, reference: RobotDescription) -> "RobotScale":
        """`robot` over `reference`, each standing at its nominal height."""

        def lumped(description):
            body = composite_rigid_body(
                description, description.standing_joint_positions(description.nominal_body_height)
            )
            return body.mass, np.diag(body.inertia), description.thigh_length + description.shank_length

        mass, inertia, leg = lumped(robot)
        ref_mass, ref_inertia, ref_leg = lumped(reference)
        s_m, s_l = mass / ref_mass, leg / ref_leg
        s_i = (inertia / ref_inertia) / (s_m * s_l**2)
        return cls(float(s_m), float(s_l), tuple(float(v) for v in s_i))

    def factor(self, dimension: tuple[int, int, int]) -> float:
        m, length, t = dimension
        return self.mass**m * self.length**length * self.time**t


def _scaled(value, factor: float):
    if value is None:
        return None
    if isinstance(value, list):
        return [v * factor for v in value]
    return value * factor


def scaled_controller_config(
    config: ControllerConfig, scale: RobotScale, mpc_steps_per_segment: int = 1
) -> ControllerConfig:
    """`config` (tuned on the reference robot) for the robot of `scale`,
    its MPC horizon `mpc_steps_per_segment` times as many steps (of gaits
    cut that much finer, scaled_gait), so that it spans the same time."""
    reference = scale == RobotScale()
    config = scaled_fields(config, {} if reference else DIMENSIONS, scale)  # a copy either way
    config.mpc.horizon *= mpc_steps_per_segment
    if reference:
        return config
    mpc = config.mpc
    angle_factors = [value**2 for value in scale.inertia]
    kind_factors = {
        1: 1.0 / scale.length**2,
        3: scale.time**2 / scale.length**2,
    }
    weights = []
    for index, (weight, kind) in enumerate(zip(mpc.state_weights, STATE_KINDS)):
        if kind == 0:
            weights.append(weight * angle_factors[index])
        elif kind == 2:
            weights.append(weight * angle_factors[index - 6] * scale.time**2)
        else:
            weights.append(weight * kind_factors[kind])
    mpc.state_weights = weights
    mpc.force_weight = mpc.force_weight / scale.mass**2
    return config


def scaled_fields(value, dimensions: dict[str, tuple[int, int, int]], scale: RobotScale):
    """A copy of the dataclass `value` with each field of `dimensions` (a
    dotted path: its mass, length and time powers) scaled to the robot."""
    value = copy.deepcopy(value)
    for path, dimension in dimensions.items():
        *parents, name = path.split(".")
        owner = value
        for parent in parents:
            owner = getattr(owner, parent)
        setattr(owner, name, _scaled(getattr(owner, name), scale.factor(dimension)))
    return value


def scaled_gait(
    gait: GaitTable, scale: RobotScale, mpc_steps_per_segment: int = 1, step_resolution: float = 0.001
) -> GaitTable:
    """`gait` for the robot of `scale`: its period scaled by s_t, cut into
    `mpc_steps_per_segment` times its segments, and rounded so that its MPC
    step is a multiple of `step_resolution` (s)."""
    if scale == RobotScale() and mpc_steps_per_segment == 1:
        return gait
    segments = gait.segments * mpc_steps_per_segment
    step = max(step_resolution, round(gait.period * scale.time / segments / step_resolution) * step_resolution)
    lengths = {
        name: _scaled(getattr(gait, name), scale.length) for name in ("swing_height", "body_height", "foothold_offsets")
    }
    top_speed = _scaled(gait.top_speed, math.sqrt(scale.length))
    horizon = None if gait.horizon is None else gait.horizon * mpc_steps_per_segment
    return dataclasses.replace(
        gait, period=step * segments, segments=segments, top_speed=top_speed, horizon=horizon, **lengths
    )


def scaled_gait_library(
    gaits: dict[str, GaitTable], scale: RobotScale, mpc_steps_per_segment: int = 1
) -> dict[str, GaitTable]:
    return {name: scaled_gait(gait, scale, mpc_steps_per_segment) for name, gait in gaits.items()}


def _is_number(value) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def _kind_problem(current, value) -> str | None:
    """Why `value` cannot replace a field holding `current` (a flag, a
    number, a list of numbers or a name), or None: YAML's true is no number."""
    if value is None or current is None:
        return None
    if isinstance(current, bool):
        return None if isinstance(value, bool) else "must be true or false"
    if _is_number(current):
        return None if _is_number(value) else "must be a number"
    if isinstance(current, list) and all(map(_is_number, current)):
        return None if isinstance(value, list) and all(map(_is_number, value)) else "must be a list of numbers"
    if isinstance(current, str):
        return None if isinstance(value, str) else "must be a string"
    return None


def with_overrides(config, overrides: dict, where: str):
    """A copy of the dataclass `config` with the fields of `overrides` (a
    nested mapping, as in YAML) set; ValueError naming an unknown field or a
    value of the wrong kind (a bool for a number, ...)."""
    changes = {}
    names = {field.name for field in dataclasses.fields(config)}
    for name, value in overrides.items():
        if name not in names and (new := renamed_field(type(config), name)) is not None:
            raise ValueError(f"{where}.{name}: renamed to {where}.{new}")
        if name not in names:
            raise ValueError(f"{where}.{name}: no such field")
        current = getattr(config, name)
        if dataclasses.is_dataclass(current):
            if not isinstance(value, dict):
                raise ValueError(f"{where}.{name}: needs a mapping of fields")
            value = with_overrides(current, value, f"{where}.{name}")
        elif problem := _kind_problem(current, value):
            raise ValueError(f"{where}.{name}: {problem}, got {value!r}")
        changes[name] = value
    return dataclasses.replace(config, **changes)
