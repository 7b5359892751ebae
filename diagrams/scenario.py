"""Scenario files: what to simulate, as typed dataclasses loaded from YAML
with `pydrake.common.yaml.yaml_load_typed`.

A bad file or value raises ScenarioError with one line that names the file,
the field and what is wrong. Each field declares its rules beside it
(cheetah3.config_fields.setting), each type the rules between its fields
(`check`); `validate_scenario` applies them all, through the nested
configurations (controller, actuators, terrain, sensors, hardware)."""

import dataclasses
import functools
import logging
from collections.abc import Sequence
from pathlib import Path

import yaml
from pydrake.common.yaml import yaml_load_typed

from cheetah3.config_fields import dimensions, is_multiple, setting, validate
from cheetah3.controller.operator_command import MAX_SPEED as MAX_SPEED  # the commands' limits, read from here too
from cheetah3.controller.operator_command import MAX_YAW_RATE as MAX_YAW_RATE
from cheetah3.controller.operator_command import CommandRateLimits, CommandSegment
from cheetah3.controller_config import ControllerConfig
from cheetah3.controller_scaling import (
    REFERENCE_ROBOT,
    RobotScale,
    scaled_controller_config,
    scaled_fields,
    scaled_gait_library,
    with_overrides,
)
from cheetah3.diagrams.physics_engines import PHYSICS_ENGINES  # the one registry of engines
from cheetah3.diagrams.schema_check import SchemaError, check_against_schema
from cheetah3.diagrams.settings import SettingError, apply_settings
from cheetah3.diagrams.terrain import Terrain
from cheetah3.gait.gait_table import GAITS, GaitTable
from cheetah3.hardware.operator_modes import OperatorModeConfig
from cheetah3.robot.actuator_model import ActuatorConfig, robot_actuators
from cheetah3.robot.robot_description import LEG_NAMES, ModelError, RobotDescription
from cheetah3.robot.robot_file import RobotFile, RobotFileError, load_robot_file, resolve_robot
from cheetah3.world.simulated_sensors import EncoderConfig, ImuConfig

LOGGER = logging.getLogger("cheetah3.scenario")
STATE_SOURCES = ("ground_truth", "estimator")
# MultibodyPlant discrete contact approximations. "similar" is the default:
# "lagged" bounds friction by the normal force of the previous step, and the
# impacts of a gallop's single-foot landings then slide the foot (the
# gallop fell at 2 m/s on it, and holds 2.9 m/s on "similar" or "sap").
CONTACT_APPROXIMATIONS = ("similar", "sap", "lagged", "tamsi")
PLANNER_BELOW_LOOP = 1  # SCHED_FIFO levels between the loop and the planner process
DEFAULT_CONTACT_APPROXIMATION = "similar"


class ScenarioError(ValueError):
    """A scenario file that cannot be run; the message is one line."""


@dataclasses.dataclass
class Disturbance:
    """A force (N) and torque (N m), world frame, on the body from `time` for
    `duration` seconds (a kick). Drawn per run from the run's seed (the
    sensors' seed, or each trial's in Drake's Monte Carlo): with
    `time_window` [earliest, latest] (s) the kick starts at a time drawn
    uniformly within it instead of `time`; with `random_direction` its force
    and torque are reversed in half the runs."""

    time: float = setting(0.0, unit="s")
    duration: float = setting(0.1, unit="s", above=0.0)
    force: list[float] = setting(default_factory=lambda: [0.0, 0.0, 0.0], unit="N", length=3)
    torque: list[float] = setting(default_factory=lambda: [0.0, 0.0, 0.0], unit="N m", length=3)
    time_window: list[float] | None = setting(None, unit="s", length=2, entries=("earliest", "latest"), minimum=0.0)
    random_direction: bool = False

    def check(self) -> None:
        """The rules between fields (validate() checks each field first)."""
        if self.time_window is not None and not self.time_window[0] <= self.time_window[1]:
            raise ValueError(f"time_window: needs earliest <= latest (s), got {self.time_window}")


@dataclasses.dataclass
class Payload:
    """An unmodelled point-like mass (kg) fixed to the body at `position`
    (body frame, m); the controller is not told about it."""

    mass: float = setting(0.0, unit="kg", minimum=0.0)
    position: list[float] = setting(default_factory=lambda: [0.0, 0.0, 0.1], unit="m", length=3)


@dataclasses.dataclass
class Sensors:
    """The simulated IMU and joint encoders (used when the estimator feeds
    the controller), and the seed of the run's random generator, from which
    all their noise is drawn (one seed, one trial)."""

    imu: ImuConfig = dataclasses.field(default_factory=ImuConfig)
    encoders: EncoderConfig = dataclasses.field(default_factory=EncoderConfig)
    seed: int = setting(1, minimum=0)


@dataclasses.dataclass
class HardwareSettings:
    """The robot's buses, for `cheetah3 hardware`.

    interface: the python-can interface ("socketcan" on a robot,
    "unix_datagram" for the emulator process, or any other; --emulate
    ignores it). channels: one bus per leg (FR, FL,
    HR, HL); empty means "<channel_prefix>_<leg>". ranges: "cheetah3" or
    "mini_cheetah" motor encoding ranges. transmissions: per joint of a leg
    (abad, hip, knee), the motor output's turns per joint turn (the Mini
    Cheetah's knee belt: 1.555). directions and offsets: per joint
    (canonical order, 12 each; empty: +1 and 0 rad), the motor's sign and
    its angle at joint zero. reply_budget: how long to wait for
    the replies after sending (s). exchange: "lock_step" (each tick sends
    the motors' frames and waits, up to reply_budget, for their replies) or
    "pipelined" (MIT's SPIne: each tick takes the replies of the last
    round, queued during the period, and sends this round's without
    waiting; the reply wait leaves the period, the measurements are a
    period older; see cheetah3.hardware.can_leg_hardware). The loop runs at
    controller.leg_control_period. imu_port, imu_baud: the serial port of the
    VectorNav IMU in the Cheetah 3's binary output (cheetah3.hardware.vectornav);
    empty for none (only --emulate then runs). modes: the operator modes'
    gains and postures (the commands' `mode` fields ask for the modes).
    realtime_priority: the SCHED_FIFO priority `cheetah3 hardware` runs its
    loop at, with its memory locked (cheetah3.hardware.realtime; MIT's 49;
    0 leaves the scheduler alone); the MPC's planner process plans
    PLANNER_BELOW_LOOP below it (planner_priority()), and `cheetah3 emulate`
    runs the emulated robot at the planner's (emulator_priority()).
    """

    interface: str = "virtual"
    channels: list[str] = setting(default_factory=list, length=(0, 4), entries=LEG_NAMES)
    channel_prefix: str = "leg"
    ranges: str = setting("cheetah3", choices=("cheetah3", "mini_cheetah"), noun="ranges")
    transmissions: list[float] = setting(
        default_factory=lambda: [1.0, 1.0, 1.0], length=3, entries=("abad", "hip", "knee"), above=0.0
    )
    directions: list[float] = setting(default_factory=list, length=(0, 12), choices=(1.0, -1.0))
    offsets: list[float] = setting(default_factory=list, unit="rad", length=(0, 12))
    reply_budget: float = setting(0.0006, unit="s", above=0.0)
    exchange: str = setting("lock_step", choices=("lock_step", "pipelined"), noun="exchange")
    imu_port: str = ""
    imu_baud: int = setting(115200, above=0)
    modes: OperatorModeConfig = dataclasses.field(default_factory=OperatorModeConfig)
    realtime_priority: int = setting(49, minimum=0, maximum=98)  # SCHED_FIFO's 1 to 98; 0: none

    def planner_priority(self) -> int:
        """The planner process's SCHED_FIFO priority (0: ordinary)."""
        return max(self.realtime_priority - PLANNER_BELOW_LOOP, 0) if self.realtime_priority else 0

    def emulator_priority(self) -> int:
        """The emulator process's SCHED_FIFO priority (0: ordinary): the
        planner's, one below the loop. On two cores with the loop, neither
        may starve the other: an emulator above the planner left it plans
        130 ms late (the emulated trot fell in 1 of 20 cross-process runs),
        one below it waited out the planner's solves for 10 rounds (the
        supervisor found motors not answering in 2 of 10); at one priority
        neither preempts the other (10 of 10)."""
        return self.planner_priority()


@dataclasses.dataclass
class Scenario:
    """One simulation run.

    robot: the robot, a file of models/robots/ by name (cheetah3, go1, ...)
        or a robot file's path, relative to the scenario file's folder (held
        here made absolute); it sets the model, the standing height and
        the actuators' defaults (the `actuators` given here override them).
    duration: simulated seconds. commands: the operator's schedule.
    command_limits: how fast commands change. initial_body_height: where the
    body starts (m; default: the first command's height). plant_time_step:
    the plant's step (s). physics: the engine of a simulated robot, one of
    PHYSICS_ENGINES ("drake", the default, or "mujoco"). contact_approximation:
    the MultibodyPlant's discrete contact approximation, one of
    CONTACT_APPROXIMATIONS (Drake's only). state_source: what feeds the controller:
    "estimator" (the default: the StateEstimator on the simulated IMU and
    encoders, configured by `sensors`, as on the robot) or "ground_truth"
    (the plant's state, for studies that leave estimation out). log_period: sampling
    of the recorded signals (s).
    """

    robot: str = "cheetah3"
    duration: float = setting(10.0, unit="s", above=0.0)
    commands: list[CommandSegment] = dataclasses.field(default_factory=lambda: [CommandSegment()])
    command_limits: CommandRateLimits = dataclasses.field(default_factory=CommandRateLimits)
    initial_body_height: float | None = setting(None, unit="m", above=0.2, below=0.65)
    terrain: Terrain = dataclasses.field(default_factory=Terrain)
    disturbances: list[Disturbance] = dataclasses.field(default_factory=list)
    payload: Payload | None = None
    controller: ControllerConfig = dataclasses.field(default_factory=ControllerConfig)
    actuators: ActuatorConfig = dataclasses.field(default_factory=ActuatorConfig)
    sensors: Sensors = dataclasses.field(default_factory=Sensors)
    hardware: HardwareSettings = dataclasses.field(default_factory=HardwareSettings)
    plant_time_step: float = setting(0.001, unit="s", above=0.0)
    physics: str = setting("drake", choices=PHYSICS_ENGINES, noun="physics engine")
    contact_approximation: str = setting(
        DEFAULT_CONTACT_APPROXIMATION, choices=CONTACT_APPROXIMATIONS, noun="approximation"
    )
    state_source: str = setting("estimator", choices=STATE_SOURCES, noun="source")
    log_period: float = setting(0.01, unit="s", above=0.0)

    def __post_init__(self) -> None:
        """On a robot other than the Cheetah 3, each of the robot-dependent
        fields (actuators, controller, hardware) left at the class's default
        (the Cheetah 3's) takes the robot's default instead, as a scenario
        file naming the robot does: `Scenario(robot="go1")` gets the Go1's
        gains, not the Cheetah 3's. A field given otherwise stays as given.
        `robot` is read here, at construction: to move a scenario to another
        robot, build a new one (for_robot, or dataclasses.replace)."""
        if not isinstance(self.robot, str) or self.robot == REFERENCE_ROBOT:
            return
        plain = [name for name in _ROBOT_FIELDS if getattr(self, name) == _PLAIN_DEFAULTS[name]]
        if plain:
            robot_defaults = _robot_default_fields(self.robot)
            for name in plain:
                setattr(self, name, robot_defaults[name])

    def check(self) -> None:
        """The rules between fields and those that depend on the robot
        (validate() checks each field first): a schedule
        of at least one segment, in time order, each segment's body height
        one of the robot's gaits and its body height within the robot's
        range (body_height_range); the operator modes'
        body height too; the controller's tick a whole number of plant steps
        and, where the MPC takes each gait's own step, a divisor of the
        commanded gaits' steps."""
        if not self.commands:
            raise ValueError("commands: the schedule needs at least one segment")
        low, high = self.body_height_range()
        robot = self.robot_file().name
        gaits = self.gait_library()
        for index, (segment, previous) in enumerate(zip(self.commands, [None, *self.commands])):
            if segment.gait not in gaits:
                raise ValueError(
                    f"commands[{index}].gait: unknown gait {segment.gait!r}; choose one of {', '.join(sorted(gaits))}"
                )
            if previous is not None and segment.time < previous.time:
                raise ValueError(
                    f"commands[{index}].time: {segment.time} s comes before the previous segment's {previous.time} s"
                )
            height = segment.commanded_body_height(self.nominal_body_height, gaits)
            if not low < height < high:
                raise ValueError(
                    f"commands[{index}].body_height: {height} m is outside ({low:.3g}, {high:.3g}) "
                    f"(half to 1.4 times the {robot}'s standing height)"
                )
        modes = self.hardware.modes
        if modes.body_height is not None and not low < modes.body_height < high:
            raise ValueError(
                f"hardware.modes.body_height: must lie in ({low:.3g}, {high:.3g}) m on the {robot}, "
                f"got {modes.body_height}"
            )
        period = self.controller.leg_control_period
        if not is_multiple(period, self.plant_time_step):
            raise ValueError(f"controller.leg_control_period: {period} s is not a multiple of {self.plant_time_step} s")
        if self.controller.mpc.step is None:
            for name in dict.fromkeys(segment.gait for segment in self.commands):
                step = gaits[name].mpc_step
                if not is_multiple(step, period):
                    raise ValueError(
                        f"controller.leg_control_period: {period} s does not divide the {name} gait's MPC step "
                        f"({step:.3g} s) on the {robot}; set controller.mpc.step to a multiple of it"
                    )

    @classmethod
    def for_robot(cls, robot: str = "cheetah3", **fields) -> "Scenario":
        """A scenario on `robot` (a robot's name, `cheetah3`, `go1`, ..., or a
        robot file's path) with that robot's defaults applied, as a scenario
        file naming it gets them: its actuators, and the controller and
        operator modes scaled to it with its robot file's own fields over
        them. `fields` set the scenario's other fields (duration, commands,
        terrain, ...) over those defaults, and the result is validated as a
        file is; ScenarioError (one line) naming the field otherwise.
        `Scenario(robot="go1", ...)` takes the robot's defaults too
        (__post_init__) but checks nothing; this is the scenario a file
        with the same fields gives, the Cheetah 3's included (whose robot
        file's gear ratios differ from the class defaults' in the 11th
        digit)."""
        try:
            resolved = resolve_robot(robot) if isinstance(robot, str) else robot
        except RobotFileError as error:
            raise ScenarioError(str(error)) from None
        if not isinstance(resolved, str):
            raise ScenarioError(f"robot: must be a robot's name or a robot file's path, got {robot!r}")
        names = {field.name for field in dataclasses.fields(cls)}
        unknown = sorted(set(fields) - names)
        if unknown:
            raise ScenarioError(f"{unknown[0]}: no such scenario field (fields: {', '.join(sorted(names))})")
        for name, value in fields.items():
            _check_type(name, value, _PLAIN_DEFAULTS[name])
        try:
            scenario = cls(robot=resolved, **(_robot_default_fields(resolved) | fields))
            validate_scenario(scenario)
        except ValueError as error:
            raise ScenarioError(str(error).splitlines()[0]) from None
        return scenario

    def robot_file(self) -> RobotFile:
        """The robot file of `robot` (read once per process)."""
        return _robot_file(self.robot)

    def robot_description(self) -> RobotDescription:
        """The description of the robot, from its canonical URDF (read once
        per process)."""
        return _robot_description(self.robot)

    @property
    def nominal_body_height(self) -> float:
        """The robot's standing height (m): its robot file's, else the
        standing-height rule's (RobotDescription.nominal_body_height)."""
        return self.robot_description().nominal_body_height

    def body_height_range(self) -> tuple[float, float]:
        """The body heights (m) a command or a mode may ask for: half to 1.4
        times the robot's standing height."""
        return 0.5 * self.nominal_body_height, 1.4 * self.nominal_body_height

    @property
    def starting_body_height(self) -> float:
        """Where the body starts (m): initial_body_height, else the first
        command's height."""
        first = self.commands[0].commanded_body_height(self.nominal_body_height, self.gait_library())
        return self.initial_body_height or first

    def robot_scale(self) -> RobotScale:
        """The robot against the Cheetah 3 (cheetah3.controller_scaling)."""
        return _robot_scale(self.robot)

    def gait_library(self) -> dict[str, GaitTable]:
        """The gait tables scaled to the robot (cheetah3.controller_scaling)."""
        return _gait_library(self.robot)


@functools.cache
def _robot_file(robot: str) -> RobotFile:
    return load_robot_file(robot)


@functools.cache
def _robot_description(robot: str) -> RobotDescription:
    return RobotDescription.from_robot(_robot_file(robot))


@functools.cache
def _robot_scale(robot: str) -> RobotScale:
    """The robot against the Cheetah 3, on which the defaults were tuned."""
    if _robot_file(robot).name == REFERENCE_ROBOT:
        return RobotScale()
    return RobotScale.between(_robot_description(robot), _robot_description(REFERENCE_ROBOT))


@functools.cache
def _gait_library(robot: str) -> dict[str, GaitTable]:
    return scaled_gait_library(GAITS, _robot_scale(robot), _robot_file(robot).mpc_steps_per_segment)


@functools.cache
def _robot_actuators(robot: str) -> ActuatorConfig:
    """The robot's actuators (derived ones noted once per process)."""
    return robot_actuators(_robot_file(robot), _robot_description(robot))


def _robot_defaults(robot: str) -> Scenario:
    """The defaults of a scenario on `robot` (resolved): its actuators from
    the robot file, and the controller configuration scaled to it, with the
    robot file's own fields over that."""
    return Scenario(robot=robot, **_robot_default_fields(robot))


def _robot_default_fields(robot: str) -> dict:
    """The robot-dependent fields of a scenario on `robot` (_ROBOT_FIELDS),
    each a new object; ScenarioError (one line) for a robot that cannot be
    read."""
    try:
        robot_file = _robot_file(robot)
        description = _robot_description(robot)
    except (RobotFileError, ModelError) as error:
        raise ScenarioError(str(error)) from None
    try:
        shared = _robot_actuators(robot)
        actuators = dataclasses.replace(shared, gear_ratios=list(shared.gear_ratios))
        derived = scaled_controller_config(ControllerConfig(), _robot_scale(robot), robot_file.mpc_steps_per_segment)
        controller = with_overrides(derived, robot_file.controller, "controller")
    except (RobotFileError, ModelError) as error:
        raise ScenarioError(str(error)) from None
    except (TypeError, ValueError) as error:
        raise ScenarioError(f"robot {description.name}: {str(error).splitlines()[0]}") from None
    modes = scaled_fields(OperatorModeConfig(), dimensions(OperatorModeConfig), _robot_scale(robot))
    hardware = HardwareSettings(modes=modes)
    return {"actuators": actuators, "controller": controller, "hardware": hardware}


# the fields whose defaults depend on the robot (Scenario.__post_init__), and
# every field's default on the Cheetah 3
_ROBOT_FIELDS = ("actuators", "controller", "hardware")
_PLAIN_DEFAULTS = {field.name: getattr(Scenario(), field.name) for field in dataclasses.fields(Scenario)}


def _check_type(name: str, value, default) -> None:
    """A field given in Python has its default's type (a dataclass, a list
    of the default's items' type, or a number); ScenarioError naming it."""
    expected = type(default)
    if dataclasses.is_dataclass(default) or isinstance(default, list | str | bool):
        wrong = not isinstance(value, expected)
    elif isinstance(default, int | float):
        wrong = isinstance(value, bool) or not isinstance(value, int | float)
    else:  # a field whose default is None: its value is checked by validate_scenario
        return
    if not wrong and isinstance(default, list) and default and dataclasses.is_dataclass(default[0]):
        item_type = type(default[0])
        bad = next((item for item in value if not isinstance(item, item_type)), None)
        if bad is not None:
            raise ScenarioError(f"{name}: needs a list of {item_type.__name__}, got an item {bad!r}")
    if wrong:
        raise ScenarioError(f"{name}: needs a {expected.__name__}, got {value!r}")


def load_scenario(filename: str | Path, settings: Sequence[str] = ()) -> Scenario:
    """Reads and validates a scenario file (a relative `robot:` path is
    taken from its folder), with `settings` (`FIELD=VALUE`, the command
    line's --set, diagrams.settings) applied over it first; ScenarioError
    on any problem."""
    filename = Path(filename)
    try:
        text = filename.read_text(encoding="utf-8")
    except OSError as error:
        raise ScenarioError(f"{filename}: cannot read the scenario ({error.strerror})") from None
    except UnicodeDecodeError:
        raise ScenarioError(f"{filename}: not UTF-8 text") from None
    return parse_scenario(text, str(filename), folder=filename.parent, settings=settings)


def parse_scenario(
    text: str, source: str = "<scenario>", folder: Path | None = None, settings: Sequence[str] = ()
) -> Scenario:
    """Parses and validates scenario YAML text; ScenarioError on any problem.
    `folder`: where a relative `robot:` path is taken from (the scenario
    file's folder; None: the working directory, then the repository root).
    `settings`: `FIELD=VALUE` overrides applied to the YAML data before it
    is validated (diagrams.settings)."""
    try:
        data = yaml.safe_load(text)
    except RecursionError:
        raise ScenarioError(f"{source}: nested too deeply to be a scenario") from None
    except yaml.YAMLError as error:
        mark = getattr(error, "problem_mark", None)
        where = f" at line {mark.line + 1}" if mark is not None else ""
        raise ScenarioError(f"{source}: not valid YAML{where}: {getattr(error, 'problem', error)}") from None
    if settings:
        try:
            data = apply_settings(data, settings)
        except SettingError as error:
            raise ScenarioError(f"{source}: {error}") from None
        text = yaml.safe_dump(data, sort_keys=False)
    if data is None:
        data = {}
    try:
        check_against_schema(data, Scenario)
        robot = data.get("robot", "cheetah3") if isinstance(data, dict) else "cheetah3"
        if not isinstance(robot, str):
            raise ScenarioError(f"robot: must be a robot's name or a robot file's path, got {robot!r}")
        try:
            robot = resolve_robot(robot, folder)
        except RobotFileError as error:
            raise ScenarioError(str(error)) from None
        scenario = yaml_load_typed(schema=Scenario, data=text, defaults=_robot_defaults(robot))
        scenario.robot = robot
    except (SchemaError, ScenarioError) as error:
        raise ScenarioError(f"{source}: {error}") from None
    except RecursionError:
        raise ScenarioError(f"{source}: nested too deeply to be a scenario") from None
    except (RuntimeError, ValueError, TypeError) as error:
        raise ScenarioError(f"{source}: {str(error).splitlines()[0]}") from None
    try:
        validate_scenario(scenario)
    except ValueError as error:
        raise ScenarioError(f"{source}: {error}") from None
    return scenario


def validate_scenario(scenario: Scenario) -> None:
    """Checks every field of `scenario` against its rules and each type's
    rules between fields (cheetah3.config_fields.validate; ValueError, one
    line naming the field), then warns of commands beyond their gait's
    envelope."""
    validate(scenario)
    _warn_beyond_envelopes(scenario)


def _warn_beyond_envelopes(scenario: Scenario) -> None:
    """One warning per gait whose commands go faster than its measured
    envelope (GaitTable.top_speed, with the robot's default motors) scaled
    to the scenario's motors by their slowest no-load speed (the gallop's
    3 m/s on the Cheetah 3's 15 rad/s legs, 6 m/s on 30 rad/s): allowed, but
    the run may not hold it."""
    default, motors = _robot_actuators(scenario.robot), scenario.actuators
    scale = 1.0
    if default.enabled and motors.enabled:
        scale = min(float(m / d) for m, d in zip(motors.no_load_speeds(), default.no_load_speeds()))
    warned = set()
    for index, segment in enumerate(scenario.commands):
        top = scenario.gait_library()[segment.gait].top_speed
        if top is None or segment.gait in warned or abs(segment.vx) <= top * scale + 1e-9:
            continue
        warned.add(segment.gait)
        these = "" if abs(scale - 1.0) < 1e-9 else f", {top * scale:.3g} m/s scaled to these motors' no-load speeds"
        LOGGER.warning(
            "commands[%d].vx: %g m/s is beyond the %s's measured envelope (%g m/s with the default motors%s); "
            "running it anyway",
            index,
            segment.vx,
            segment.gait,
            top,
            these,
        )
