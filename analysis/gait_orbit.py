"""A gait's return map on the full closed loop: one cycle of the plant
(Drake's MultibodyPlant or MuJoCo's) with the whole controller, from a state at a fixed phase to
the state at the same phase a cycle later.

The section is a fixed phase of the gait cycle (section_phase: the MPC
sample instant farthest from every foot's touchdown and lift-off), reached
after the robot has walked at the commanded speed for `settle` seconds.
Its first coordinates (PLANT_COORDINATES, 36) are the plant's: the body's
position and Z-Y-X angles, the joint angles, the body's angular and linear
velocity in its heading frame (the frame turned by the body's yaw), and the
joint speeds. Expressed in the heading frame, x, y and yaw enter nothing
the robot does on flat ground (the reference starts at the measured
position, Sec. IV-B, its heading at the held one, which is a coordinate
relative to the yaw, and the MPC weighs the state in its heading frame):
they are the neutral coordinates (NEUTRAL).

The controller's real-valued memory carries a perturbation from one cycle
into the next as the plant's state does, so it is part of the coordinates
too: every state group the diagram's systems declare (cheetah3.state_groups,
walked generically: section_coordinates), field by field, where what the
field holds carries the motion (the held torques, contact probabilities,
where the swing feet lifted off and the standing feet stood, the ground
plane, the detector's joint speeds and accelerations, the MPC's held heading,
the estimator's estimate and filter; world points relative to the body, in
the heading frame; a heading relative to the yaw). What is left out is what
the systems declare the orbit's: decisions (contact, schedule, counts,
stamps, the covariance, which follows the schedule alone), records for logs,
and the plan in use, which the MPC replaces at the section (its one tick in
use before is moved with the body: _move_plan). A new state group or layout
field enters the coordinates as its declaration says, with no edit here. The
validation (`mode_decay`, a perturbation left to run for several cycles in
one simulation) measures whether anything left out matters.

The plant is the simulated world's on the scenario's physics engine
(diagrams.simulated_world; Drake's MultibodyPlant or MuJoCo's MujocoPlant):
its state is read and set as the canonical robot state, through the
engine's EnginePlant (diagrams.physics_engines).

One evaluation of the map clones the context at the section, puts the
plant and the memory in the given state and advances the whole diagram one
gait period.
"""

from __future__ import annotations

import copy
import dataclasses
import math

import numpy as np
from pydrake.math import RollPitchYaw, RotationMatrix
from pydrake.systems.analysis import InitializeParams, Simulator

from cheetah3.gait.gait_table import GaitTable
from cheetah3.robot.robot_description import JOINT_NAMES
from cheetah3.robot.robot_state import (
    ANGULAR_VELOCITY,
    JOINT_POSITIONS,
    JOINT_VELOCITIES,
    LINEAR_VELOCITY,
    POSITION,
    QUATERNION,
    ROBOT_STATE_SIZE,
)
from cheetah3.signals import FilterStateVector
from cheetah3.state_groups import StateField, declared_state, undeclared_state

BODY_POSITIONS = ("x", "y", "z", "roll", "pitch", "yaw")
BODY_VELOCITIES = ("roll_rate", "pitch_rate", "yaw_rate", "forward_speed", "lateral_speed", "vertical_speed")
PLANT_COORDINATES: tuple[str, ...] = (
    *BODY_POSITIONS,
    *(f"{joint}_angle" for joint in JOINT_NAMES),
    *BODY_VELOCITIES,
    *(f"{joint}_speed" for joint in JOINT_NAMES),
)
VELOCITY_START = len(BODY_POSITIONS) + len(JOINT_NAMES)
# a typical size of each coordinate's motion on a gait (m, rad, m/s, rad/s):
# the scale on which a mode's coordinates are compared, its perturbation
# sized and its finite differences taken
POSITION_SCALE, ANGLE_SCALE, JOINT_SCALE = 0.01, 0.02, 0.02
RATE_SCALE, SPEED_SCALE, JOINT_SPEED_SCALE = 0.2, 0.1, 0.5
PLANT_SCALES = np.array(
    [POSITION_SCALE] * 3
    + [ANGLE_SCALE] * 3
    + [JOINT_SCALE] * len(JOINT_NAMES)
    + [RATE_SCALE] * 3
    + [SPEED_SCALE] * 3
    + [JOINT_SPEED_SCALE] * len(JOINT_NAMES)
)


# the typical size of a memory field's motion, by what it holds
# (cheetah3.state_groups.MEANINGS); a value of no declared kind on a scale of 1
MEMORY_SCALES = {
    "value": 1.0,
    "torque": 5.0,
    "probability": 0.1,
    "joint_speed": JOINT_SPEED_SCALE,
    "joint_acceleration": 20.0,
    "world_points": POSITION_SCALE,
    "world_vectors": 1.0,
    "ground_plane": POSITION_SCALE,
    "heading": ANGLE_SCALE,
    "angle": ANGLE_SCALE,
}
# the Kalman filter's state (FilterStateVector): body position, velocity, the feet
FILTER_POSITION = FilterStateVector.slice("position")
FILTER_VELOCITY = FilterStateVector.slice("velocity")
FILTER_FEET = FilterStateVector.slice("feet")
FILTER_SCALES = np.empty(FilterStateVector.size())
FILTER_SCALES[FILTER_POSITION] = POSITION_SCALE
FILTER_SCALES[FILTER_VELOCITY] = SPEED_SCALE
FILTER_SCALES[FILTER_FEET] = POSITION_SCALE
# what a section's coordinates leave out (the orbit's, see the module docstring)
LEFT_OUT = ("decision", "record", "plant")
# held relative to the plant's body (the estimator's world); the others are
# relative to the body as the controller sees it
PLANT_RELATIVE = ("robot_state", "filter")


# the plant's neutral coordinates (x, y, yaw; a memory's follow them)
NEUTRAL: tuple[int, ...] = tuple(PLANT_COORDINATES.index(name) for name in ("x", "y", "yaw"))


@dataclasses.dataclass(frozen=True)
class MemoryPart:
    """A field of a declared state group that the section's coordinates
    hold: the `entries` of the discrete state `group` of the system at
    `system` (its path in the diagram), named `name`, and what they hold
    (`meaning`, cheetah3.state_groups): values as they are; "world_points"
    (3 a point) and "world_vectors" relative to the body's position in its
    heading frame; "ground_plane" (a, b, c of z = a + b x + c y) as the
    plane's height below the body and its slopes along the heading frame's
    axes; "robot_state" (an estimate, 37) as the plant's coordinates (36)
    with its position and angles relative to the body's; "filter" (the
    Kalman filter's body position, velocity and feet) with its position
    relative to the body's and its feet to its own; "heading" (an angle, 1)
    as its turn from the body's yaw; so that the orbit repeats in them as the
    robot moves on."""

    name: str
    system: str
    group: str
    entries: slice
    meaning: str = "value"

    @property
    def size(self) -> int:
        """How many coordinates it is (an estimate's 37 entries are 36)."""
        if self.meaning == "robot_state":
            return len(PLANT_COORDINATES)
        return self.entries.stop - self.entries.start

    @property
    def scales(self) -> np.ndarray:
        if self.meaning == "robot_state":
            return PLANT_SCALES
        if self.meaning == "filter":
            return FILTER_SCALES
        return np.full(self.size, MEMORY_SCALES.get(self.meaning, 1.0))

    @property
    def names(self) -> tuple[str, ...]:
        if self.meaning == "robot_state":
            return tuple(f"{self.name}.{name}" for name in PLANT_COORDINATES)
        return tuple(f"{self.name}[{i}]" for i in range(self.size))

    @property
    def neutral(self) -> tuple[int, ...]:
        """Its coordinates that are neutral: an estimate's and the filter's
        position relative to the body (where the estimator's world lies
        moves nothing the robot does: the controller's world points, its
        ground plane among them, lie in it and are held relative to the
        estimated body)."""
        return (0, 1, 2) if self.meaning in PLANT_RELATIVE else ()


@dataclasses.dataclass(frozen=True)
class SectionCoordinates:
    """The section's coordinates: the plant's, then each memory part's;
    their names, scales and the neutral ones (x, y, yaw, and where the
    estimator's world lies)."""

    parts: tuple[MemoryPart, ...]

    @property
    def names(self) -> tuple[str, ...]:
        return PLANT_COORDINATES + tuple(name for part in self.parts for name in part.names)

    @property
    def scales(self) -> np.ndarray:
        return np.concatenate([PLANT_SCALES, *[part.scales for part in self.parts]])

    @property
    def neutral(self) -> tuple[int, ...]:
        indices = list(NEUTRAL)
        start = len(PLANT_COORDINATES)
        for part in self.parts:
            indices += [start + i for i in part.neutral]
            start += part.size
        return tuple(indices)


def _is_coordinate(field: StateField) -> bool:
    held = field.held
    return held.carried and held.meaning not in LEFT_OUT


def section_coordinates(diagram) -> SectionCoordinates:
    """The section's coordinates of `diagram`: the plant's, then every field
    of every discrete state group its systems declare that carries the
    motion from one cycle into the next (the systems by path, their groups
    in declaration order, a layout's fields in its order). A field's
    coordinates are named system.group.field (system.group for a group
    without a layout)."""
    parts = []
    for state in declared_state(diagram):
        for group in state.groups:
            if group.kind != "discrete":
                continue
            for field in group.fields:
                if _is_coordinate(field):
                    name = f"{state.path}.{group.name}" + ("" if field.name == group.name else f".{field.name}")
                    parts.append(MemoryPart(name, state.path, group.name, field.entries, field.held.meaning))
    return SectionCoordinates(tuple(parts))


MODE_WORDS = {
    "z": "height",
    "roll": "roll",
    "pitch": "pitch",
    "roll_rate": "roll rate",
    "pitch_rate": "pitch rate",
    "yaw_rate": "yaw rate",
    "forward_speed": "forward speed",
    "lateral_speed": "lateral speed",
    "vertical_speed": "vertical speed",
}


def _heading(yaw: float) -> np.ndarray:
    c, s = math.cos(yaw), math.sin(yaw)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def coordinates_from_robot_state(robot_state: np.ndarray) -> np.ndarray:
    """The section's plant coordinates (PLANT_COORDINATES, 36) of a
    canonical robot state (37)."""
    robot_state = np.asarray(robot_state, dtype=float)
    quaternion = robot_state[QUATERNION]
    rpy = RollPitchYaw(RotationMatrix(_quaternion(quaternion))).vector()
    turn = _heading(rpy[2]).T
    return np.concatenate(
        [
            robot_state[POSITION],
            rpy,
            robot_state[JOINT_POSITIONS],
            turn @ robot_state[ANGULAR_VELOCITY],
            turn @ robot_state[LINEAR_VELOCITY],
            robot_state[JOINT_VELOCITIES],
        ]
    )


def robot_state_from_coordinates(coordinates: np.ndarray) -> np.ndarray:
    """The canonical robot state (37) of the section's plant coordinates
    (the first 36 of `coordinates`)."""
    coordinates = np.asarray(coordinates, dtype=float)
    n = len(JOINT_NAMES)
    rpy = coordinates[3:6]
    quaternion = RollPitchYaw(rpy).ToQuaternion()
    turn = _heading(rpy[2])
    state = np.zeros(ROBOT_STATE_SIZE)
    state[QUATERNION] = [quaternion.w(), quaternion.x(), quaternion.y(), quaternion.z()]
    state[POSITION] = coordinates[0:3]
    state[JOINT_POSITIONS] = coordinates[6 : 6 + n]
    velocities = coordinates[VELOCITY_START:]
    state[ANGULAR_VELOCITY] = turn @ velocities[0:3]
    state[LINEAR_VELOCITY] = turn @ velocities[3:6]
    state[JOINT_VELOCITIES] = velocities[6 : 6 + n]
    return state


def _quaternion(wxyz: np.ndarray):
    from pydrake.common.eigen_geometry import Quaternion

    return Quaternion(np.asarray(wxyz, dtype=float) / np.linalg.norm(wxyz))


def mode_name(mode: np.ndarray, kept: np.ndarray, coordinates: SectionCoordinates) -> str:
    """The body coordinate that moves most in `mode` (on the kept
    coordinates; each compared on its scale), in words; a mode
    that is mostly the legs' says so and names the body's part too."""
    names = coordinates.names
    full = np.zeros(len(names), dtype=complex)
    full[np.asarray(kept)] = mode
    scaled = np.abs(full) / coordinates.scales
    body = [names.index(name) for name in MODE_WORDS]
    strongest = body[int(np.argmax(scaled[body]))]
    word = MODE_WORDS[names[strongest]]
    if np.max(scaled) > 3.0 * scaled[strongest]:
        other = names[int(np.argmax(scaled))]
        where = "legs" if other in PLANT_COORDINATES else "controller memory"
        return f"{where} ({other}), with {word}"
    return word


@dataclasses.dataclass(frozen=True)
class GaitCase:
    """One gait to analyse: the robot, the gait and its forward speed
    (m/s), the MPC step (ms; None: the gait's period / segments) and
    horizon (None: the robot's), what feeds the controller (the
    ground truth, or the estimator with its sensors' noise off), and the
    plant's physics engine ("drake" or "mujoco")."""

    robot: str = "cheetah3"
    gait: str = "trot"
    speed: float = 0.5
    mpc_step_ms: int | None = None
    horizon: int | None = None
    state_source: str = "ground_truth"
    solver: str | None = None
    phase: float | None = None
    physics: str = "drake"

    def commands(self) -> tuple[list, float]:
        """The scenario's commands (CommandSegments) and the time the final
        command's speed is reached (s). A gallop starts from a trot at
        1 m/s, as the paper's does (diagrams/scenarios/gallop.yaml)."""
        from cheetah3.diagrams.api import CommandSegment

        if self.gait == "gallop":
            return (
                [
                    CommandSegment(0.0, "stand"),
                    CommandSegment(0.5, "trot"),
                    CommandSegment(1.0, "trot", vx=1.0),
                    CommandSegment(2.5, "gallop", vx=1.0),
                    CommandSegment(3.5, "gallop", vx=self.speed),
                ],
                3.5 + abs(self.speed - 1.0) / ACCELERATION,
            )
        return (
            [
                CommandSegment(0.0, "stand"),
                CommandSegment(0.5, self.gait),
                CommandSegment(1.5, self.gait, vx=self.speed),
            ],
            1.5 + abs(self.speed) / ACCELERATION,
        )

    def scenario(self, duration: float):
        """The case's Scenario, `duration` s long (the estimator's sensors
        without noise or quantisation: a smooth map to differentiate)."""
        from cheetah3.diagrams.api import CommandRateLimits, Scenario
        from cheetah3.diagrams.scenario import Sensors
        from cheetah3.world.simulated_sensors import EncoderConfig, ImuConfig

        commands, _ = self.commands()
        fields = {"physics": self.physics}
        if self.state_source == "estimator":
            imu = ImuConfig(orientation_noise=0.0, gyro_noise=0.0, accelerometer_noise=0.0)
            fields["sensors"] = Sensors(imu=imu, encoders=EncoderConfig(resolution=0.0, velocity_noise=0.0))
        scenario = Scenario.for_robot(
            self.robot,
            duration=duration,
            log_period=0.01,
            state_source=self.state_source,
            command_limits=CommandRateLimits(acceleration=ACCELERATION),
            commands=commands,
            **fields,
        )
        mpc = scenario.controller.mpc
        if self.mpc_step_ms is not None:
            mpc.step = self.mpc_step_ms / 1e3
        if self.horizon is not None:
            mpc.horizon = self.horizon
        if self.solver is not None:
            mpc.solver = self.solver
        return scenario


ACCELERATION = 1.0  # m/s^2: the commanded speed's ramp


def section_phase(gait: GaitTable, mpc_step: float | None = None) -> float:
    """The phase of the gait's cycle at which to cut its orbit: the MPC
    step boundary farthest from every foot's touchdown and lift-off in the
    gait table. There the feet on the ground are well on it and those in
    the air well above it, so that a small change of the state changes no
    foot's contact and the map is smooth (at a touchdown a change of the
    body's height would decide whether the foot has landed yet); of those
    equally far, the one with the fewest feet down. With a
    fixed MPC step (mpc.step, which must divide the period for the orbit to
    repeat), its sample instants are the boundaries."""
    events = [
        phase % 1.0
        for offset, duty in zip(gait.offsets, gait.duty_factors)
        if 0.0 < duty < 1.0
        for phase in (offset, offset + duty)
    ]
    if not events:
        return 0.0

    def clearance(phase: float) -> float:
        return min(min(abs(phase - event), 1.0 - abs(phase - event)) for event in events)

    if mpc_step is None:
        boundaries = [k / gait.segments for k in range(gait.segments)]
    else:
        boundaries = [k * mpc_step / gait.period for k in range(round(gait.period / mpc_step))]

    def feet_down(phase: float) -> int:
        return sum(
            1 for offset, duty in zip(gait.offsets, gait.duty_factors) if (phase - offset) % 1.0 < duty or duty >= 1.0
        )

    # among equally clear ones, the fewest feet on the ground (in a flight
    # no contact at all can change), then the earliest
    return max(boundaries, key=lambda phase: (round(clearance(phase), 9), -feet_down(phase), -phase))


def _body_relative(part: MemoryPart, values: np.ndarray, plant: np.ndarray) -> np.ndarray:
    """A memory part's coordinates: its `values` as the controller holds
    them, relative to the body where its meaning says (plant: the plant's
    coordinates)."""
    turn = _heading(plant[5])
    if part.meaning == "robot_state":
        coordinates = coordinates_from_robot_state(values)
        coordinates[0:3] = turn.T @ (coordinates[0:3] - plant[0:3])
        coordinates[3:6] = np.angle(np.exp(1j * (coordinates[3:6] - plant[3:6])))
        return coordinates
    if part.meaning == "filter":
        body, velocity = values[FILTER_POSITION], values[FILTER_VELOCITY]
        coordinates = np.empty(len(values))
        coordinates[FILTER_POSITION] = turn.T @ (body - plant[0:3])
        coordinates[FILTER_VELOCITY] = turn.T @ velocity
        coordinates[FILTER_FEET] = ((values[FILTER_FEET].reshape(-1, 3) - body) @ turn).ravel()
        return coordinates
    if part.meaning == "heading":
        return np.remainder(np.asarray(values, dtype=float) - plant[5] + math.pi, 2.0 * math.pi) - math.pi
    if part.meaning == "world_points":
        return ((values.reshape(-1, 3) - plant[0:3]) @ turn).ravel()
    if part.meaning == "world_vectors":
        return (values.reshape(-1, 3) @ turn).ravel()
    if part.meaning == "ground_plane":
        height = values[0] + values[1] * plant[0] + values[2] * plant[1] - plant[2]
        return np.concatenate([[height], turn[:2, :2].T @ values[1:3]])
    return np.asarray(values, dtype=float).copy()


def _world(part: MemoryPart, coordinates: np.ndarray, plant: np.ndarray) -> np.ndarray:
    """The values the controller holds of a memory part's coordinates
    (the inverse of _body_relative)."""
    turn = _heading(plant[5])
    if part.meaning == "robot_state":
        absolute = np.asarray(coordinates, dtype=float).copy()
        absolute[0:3] = plant[0:3] + turn @ coordinates[0:3]
        absolute[3:6] = coordinates[3:6] + plant[3:6]
        return robot_state_from_coordinates(absolute)
    if part.meaning == "filter":
        body = plant[0:3] + turn @ coordinates[FILTER_POSITION]
        values = np.empty(len(coordinates))
        values[FILTER_POSITION] = body
        values[FILTER_VELOCITY] = turn @ coordinates[FILTER_VELOCITY]
        values[FILTER_FEET] = (coordinates[FILTER_FEET].reshape(-1, 3) @ turn.T + body).ravel()
        return values
    if part.meaning == "heading":
        return np.asarray(coordinates, dtype=float) + plant[5]
    if part.meaning == "world_points":
        return (coordinates.reshape(-1, 3) @ turn.T + plant[0:3]).ravel()
    if part.meaning == "world_vectors":
        return (coordinates.reshape(-1, 3) @ turn.T).ravel()
    if part.meaning == "ground_plane":
        slopes = turn[:2, :2] @ coordinates[1:3]
        return np.concatenate([[coordinates[0] + plant[2] - slopes[0] * plant[0] - slopes[1] * plant[1]], slopes])
    return np.asarray(coordinates, dtype=float).copy()


class GaitReturnMap:
    """The return map of `case`'s gait (see the module docstring): call it
    with section coordinates (`coordinates`: the plant's, then the declared
    memory's) for the coordinates a cycle later.
    `settled` holds the coordinates at the section on the settled orbit,
    `period` the gait's period (s) and `section_time` the section's time,
    a plant step's: the state there is the one the step starts from (the
    simulation is stopped half a step before it, where nothing happens: at
    the instant itself a rounding error would decide whether the step had
    been taken yet). `undeclared` names the systems whose state is not
    declared (Drake's own, as a sensor's hold): kept as at the section."""

    def __init__(self, case: GaitCase, settle: float = 3.0):
        from cheetah3.diagrams.runner import build_diagram, start_simulator

        _, moving_at = case.commands()
        self.case = case
        probe = case.scenario(1.0)
        gait = probe.gait_library()[case.gait]
        self.period = gait.period
        run = build_diagram(case.scenario(moving_at + settle + 20 * gait.period))
        self._run = run
        simulator = start_simulator(run)
        simulator.AdvanceTo(moving_at + settle)
        context = simulator.get_context()
        clock = run.controller.gait_clock
        active = clock.GetOutputPort("active_gait").Eval(clock.GetMyContextFromRoot(context))
        fixed_step = None if case.mpc_step_ms is None else case.mpc_step_ms / 1e3
        if fixed_step is not None and abs(gait.period / fixed_step - round(gait.period / fixed_step)) > 1e-9:
            raise ValueError(
                f"MPC step {case.mpc_step_ms} ms does not divide the {case.gait}'s period: no orbit repeats"
            )
        self.phase = section_phase(gait, fixed_step) if case.phase is None else case.phase
        cycles = math.ceil((float(context.get_time()) - active.cycle_start) / self.period - self.phase - 1e-9)
        step = run.scenario.plant_time_step
        self.section_time = round((active.cycle_start + (cycles + self.phase) * self.period) / step) * step
        self._half_step = 0.5 * step
        simulator.AdvanceTo(self.section_time - self._half_step)
        self._section = simulator.get_context().Clone()
        self._plant = run.station.world.plant  # the engine's: reads and sets the robot's state
        self._declared = declared_state(run.diagram)
        self._systems = {state.path: state.system for state in self._declared}
        plant_systems = {id(self._plant.system)}
        self.undeclared = tuple(
            path for path, system in undeclared_state(run.diagram) if id(system) not in plant_systems
        )
        self.coordinates = section_coordinates(run.diagram)
        self.standing_height = run.description.nominal_body_height
        self.settled = self._coordinates(self._section)
        self._orbit_frame = self._frame_of(self.settled)

    def _group_value(self, root_context, system_path: str, group: str) -> np.ndarray:
        system = self._systems[system_path]
        index = system.state_groups()[group].index
        return system.GetMyContextFromRoot(root_context).get_discrete_state(index).get_value()

    def _coordinates(self, root_context) -> np.ndarray:
        plant = coordinates_from_robot_state(self._plant.robot_state(root_context))
        held = [
            self._group_value(root_context, part.system, part.group)[part.entries] for part in self.coordinates.parts
        ]
        frame = self._controller_frame(
            plant,
            next((values for part, values in zip(self.coordinates.parts, held) if part.meaning == "robot_state"), None),
        )
        memory = [
            _body_relative(part, values, plant if part.meaning in PLANT_RELATIVE else frame)
            for part, values in zip(self.coordinates.parts, held)
        ]
        return np.concatenate([plant, *memory])

    def _part_starts(self) -> list[tuple[MemoryPart, int]]:
        """Each memory part and where its coordinates start."""
        starts = np.cumsum([len(PLANT_COORDINATES)] + [part.size for part in self.coordinates.parts])
        return [(part, int(start)) for part, start in zip(self.coordinates.parts, starts)]

    def _frame_of(self, coordinates: np.ndarray) -> np.ndarray:
        """The controller's frame (see _controller_frame) of section coordinates."""
        for part, start in self._part_starts():
            if part.meaning == "robot_state":
                estimate = _world(part, coordinates[start : start + part.size], coordinates)
                return self._controller_frame(coordinates, estimate)
        return self._controller_frame(coordinates, None)

    def _move_plan(self, context, frame: np.ndarray) -> None:
        """What the systems declare not carried (the plan in use: world
        forces and footholds, made on the orbit at the section) moved with
        the body across the ground and turned with its yaw, as the neutral
        coordinates say: its one tick in use before the MPC's update at the
        section then sees the same plan relative to the body wherever the
        body is."""
        shift = frame[0:2] - self._orbit_frame[0:2]
        turn = _heading(frame[5] - self._orbit_frame[5])
        if not (shift.any() or frame[5] != self._orbit_frame[5]):
            return
        for state in self._declared:
            system_context = state.system.GetMyMutableContextFromRoot(context)
            for group in state.groups:
                moved = [
                    f
                    for f in group.fields
                    if not f.held.carried and f.held.meaning in ("world_points", "world_vectors")
                ]
                if group.kind != "discrete" or not moved:
                    continue
                values = system_context.get_discrete_state(group.index).get_value().copy()
                for field in moved:
                    entries = values[field.entries].reshape(-1, 3).copy()
                    if field.held.meaning == "world_points":
                        entries[:, 0:2] -= self._orbit_frame[0:2]
                    entries = entries @ turn.T
                    if field.held.meaning == "world_points":
                        entries[:, 0:2] += self._orbit_frame[0:2] + shift
                    values[field.entries] = entries.ravel()
                system_context.get_mutable_discrete_state(group.index).SetFromVector(values)

    def _controller_frame(self, plant: np.ndarray, estimate: np.ndarray | None) -> np.ndarray:
        """The body as the controller sees it (the plant's coordinates on
        ground truth, the estimate's on the estimator): the leg controller's
        world points are held relative to it, in the world it believes."""
        return plant if estimate is None else coordinates_from_robot_state(estimate)

    def _start(self, coordinates: np.ndarray) -> Simulator:
        coordinates = np.asarray(coordinates, dtype=float)
        context = self._section.Clone()
        self._plant.set_robot_state(context, robot_state_from_coordinates(coordinates))
        frame = self._frame_of(coordinates)
        self._move_plan(context, frame)
        for part, start in self._part_starts():
            reference = coordinates if part.meaning in PLANT_RELATIVE else frame
            values = _world(part, coordinates[start : start + part.size], reference)
            system = self._systems[part.system]
            index = system.state_groups()[part.group].index
            group = system.GetMyMutableContextFromRoot(context).get_mutable_discrete_state(index)
            held = group.get_value().copy()
            held[part.entries] = values
            group.SetFromVector(held)
        simulator = Simulator(self._run.diagram, context)
        simulator.Initialize(InitializeParams(suppress_initialization_events=True))  # mid-run, not starting
        return simulator

    cycles_per_return = 1  # the map returns after this many cycles (2: a period-two orbit's)

    def returning_after(self, cycles: int) -> GaitReturnMap:
        """This map returning after `cycles` cycles (the same section and
        settled orbit): the map of an orbit that repeats every `cycles`."""
        other = copy.copy(self)
        other.cycles_per_return = cycles
        return other

    def __call__(self, coordinates: np.ndarray) -> np.ndarray:
        return self.cycles(coordinates, self.cycles_per_return)[-1]

    def cycles(self, coordinates: np.ndarray, count: int) -> np.ndarray:
        """(count + 1, coordinates): the coordinates at the section and at each of
        the next `count` sections of one continuous simulation from them
        (the controller's memory carried from cycle to cycle)."""
        simulator = self._start(coordinates)
        sections = [np.asarray(coordinates, dtype=float).copy()]
        for cycle in range(1, count + 1):
            simulator.AdvanceTo(self.section_time + cycle * self.period - self._half_step)
            sections.append(self._coordinates(simulator.get_context()))
        return np.array(sections)


def finite_difference_steps(kept: np.ndarray, fraction: float, coordinates: SectionCoordinates) -> np.ndarray:
    """A central difference's step per kept coordinate: `fraction` of its
    scale (0.1 mm, 0.2 mrad, 1 mm/s ... at 0.01)."""
    return fraction * coordinates.scales[np.asarray(kept)]


NOISE_FLOOR = 1e-4  # of the perturbation's start: where a decaying mode's fit stops


@dataclasses.dataclass(frozen=True)
class ModeDecay:
    """A perturbation along a mode left to run: its amplitude on the mode
    at each section (the mode's coordinate in the eigenvector basis) and
    the measured factor a cycle (least squares on its logarithm)."""

    amplitudes: np.ndarray
    factor: float


def mode_decay(
    return_map: GaitReturnMap,
    fixed_point: np.ndarray,
    kept: np.ndarray,
    modes: np.ndarray,
    index: int = 0,
    cycles: int = 4,
    size: float = 0.1,
) -> ModeDecay:
    """Starts at the fixed point moved along mode `index` (its real part,
    scaled so that its largest coordinate is `size` of that coordinate's
    scale) and runs `cycles` returns of the map in one
    simulation; the
    mode's amplitude at each section is its coordinate in the basis of
    `modes` (the other modes' parts, excited by what the linear map leaves
    out, are separated from it), and `factor` its growth a cycle."""
    kept = np.asarray(kept)
    direction = np.real(modes[:, index])
    if np.max(np.abs(direction)) < 1e-12:
        direction = np.imag(modes[:, index])
    scaled = np.abs(direction) / return_map.coordinates.scales[kept]
    start = np.asarray(fixed_point, dtype=float).copy()
    start[kept] += size * direction / np.max(scaled)
    every = return_map.cycles_per_return
    sections = return_map.cycles(start, cycles * every)[::every]
    deviations = sections[:, kept] - np.asarray(fixed_point)[kept]
    amplitudes = np.abs(np.linalg.solve(modes, deviations.T)[index])
    # a decaying mode soon reaches what the rounding of a cycle's
    # simulation leaves (1e-6 of the start and below): fitted until then
    fitted = amplitudes[: max(2, int(np.argmax(amplitudes < NOISE_FLOOR * amplitudes[0])) or len(amplitudes))]
    slope = np.polyfit(np.arange(len(fitted)), np.log(fitted), 1)[0]
    return ModeDecay(amplitudes, float(np.exp(slope)))
