"""The Python API, installed as ``cheetah3.diagrams.api``: build a scenario
for any robot, run it, read what it recorded as arrays or a pandas
DataFrame, its metrics and plots; or put the controller on a Drake plant of
one's own.

    from cheetah3.diagrams.api import CommandSegment, Scenario, simulate

    scenario = Scenario.for_robot("go1", duration=3.0, commands=[CommandSegment(gait="trot", vx=0.5)])
    result = simulate(scenario)
    print(result.metrics()["mean_vx"], result.dataframe()[["time", "vx", "command_vx"]].tail())

A Scenario is a dataclass (diagrams.scenario): change any field before
running it (`scenario.controller.mpc.horizon = 12`); `Scenario.for_robot`
applies the robot's defaults (its actuators, the controller scaled to it)
and validates the fields it is given, and `load_scenario` reads a file (a
shipped scenario by name with `scenario_file`). Units are SI throughout,
angles in radians, the legs in the order FR, FL, HR, HL.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from cheetah3.controller.operator_command import CommandRateLimits, CommandSegment
from cheetah3.diagrams.metrics import body_motion, compute_metrics
from cheetah3.diagrams.progress import simulation_progress
from cheetah3.diagrams.runner import ScenarioRun, build_diagram, run_diagram, scheduled_operator
from cheetah3.diagrams.scenario import Disturbance, Payload, Scenario, ScenarioError, load_scenario
from cheetah3.diagrams.terrain import Terrain
from cheetah3.gait.gait_table import GAITS
from cheetah3.package_data import scenario_path, shipped_scenarios
from cheetah3.robot.robot_description import LEG_NAMES, RobotDescription
from cheetah3.robot.robot_file import robot_names
from cheetah3.robot.robot_state import POSITION

if TYPE_CHECKING:
    from pydrake.geometry import Meshcat
    from pydrake.multibody.plant import MultibodyPlant
    from pydrake.multibody.tree import ModelInstanceIndex
    from pydrake.systems.framework import DiagramBuilder

    from cheetah3.controller.operator_input import OperatorInput
    from cheetah3.diagrams.controller import LocomotionController


def robots() -> list[str]:
    """The shipped robots' names (Scenario.for_robot's first argument)."""
    return robot_names()


def scenarios() -> list[str]:
    """The shipped scenarios' names (scenario_file's argument)."""
    return shipped_scenarios()


def gaits() -> list[str]:
    """The gaits a CommandSegment may name."""
    return sorted(GAITS)


def scenario_file(name: str) -> Path:
    """A shipped scenario's file by name (`trot`, `go1`, `robots/go1`), for
    load_scenario; ScenarioError naming the known ones if there is none."""
    try:
        return scenario_path(name)
    except FileNotFoundError as error:
        raise ScenarioError(f"scenario: {error}") from None


@dataclasses.dataclass
class Simulation:
    """A finished run: the scenario it ran, the robot's description and what
    it recorded (`run`, a diagrams.runner.ScenarioRun: `run.signals` holds
    the controller's logged signals by name, (n, size) arrays)."""

    scenario: Scenario
    description: RobotDescription
    run: ScenarioRun

    @property
    def fell(self) -> bool:
        """Whether the robot fell (the run stops there)."""
        return self.run.fell

    def metrics(self) -> dict:
        """The run's metrics (what `cheetah3 simulate` writes to metrics.json):
        fell, final_position, mean_vx/vy/yaw_rate over the last 2 s, per
        command segment the steady-state means, MPC solve times, ..."""
        return compute_metrics(self.scenario, self.run)

    def motion(self) -> dict[str, np.ndarray]:
        """Per logged sample: time (s), roll, pitch, yaw (rad), vx, vy in the
        body's heading frame (m/s), yaw_rate (the heading's rate, rad/s),
        omega_z (the angular velocity about the world's z axis, rad/s),
        height (m): cheetah3.diagrams.metrics.body_motion."""
        return body_motion(self.run)

    def dataframe(self):
        """A pandas DataFrame, a row per logged sample (scenario.log_period
        apart): time; x, y, z (m); the motion's columns (see motion());
        command_vx, command_vy (m/s), command_yaw_rate (rad/s),
        command_height (m); per leg (FR, FL, HR, HL) contact_LEG (1 in
        detected stance) and force_z_LEG, the MPC's vertical foot force (N)."""
        import pandas

        motion = self.motion()
        count = min(len(motion["time"]), len(self.run.signals["command"]))
        columns = {key: values[:count] for key, values in motion.items()}
        position = self.run.robot_states[:count, POSITION]
        columns |= {"x": position[:, 0], "y": position[:, 1], "z": position[:, 2]}
        command = self.run.signals["command"][:count]
        for index, name in enumerate(("vx", "vy", "yaw_rate", "height")):
            columns[f"command_{name}"] = command[:, index]
        forces = self.run.signals["foot_forces"][:count].reshape(-1, 4, 3)
        contact = self.run.signals["contact"][:count]
        for leg, name in enumerate(LEG_NAMES):
            columns[f"contact_{name}"] = contact[:, leg]
            columns[f"force_z_{name}"] = forces[:, leg, 2]
        order = ["time", "x", "y", "z"] + [key for key in columns if key not in ("time", "x", "y", "z")]
        return pandas.DataFrame({key: columns[key] for key in order})

    def plot(self, out_dir: str | Path) -> list[Path]:
        """Writes the run's PNG plots (velocity tracking, orientation and
        height, ground reaction forces, MPC solve times) into `out_dir`
        (made if missing) and returns their paths."""
        from cheetah3.diagrams.plots import write_plots

        out = Path(out_dir)
        out.mkdir(parents=True, exist_ok=True)
        return write_plots(self.run, out)


def simulate(
    scenario: Scenario, meshcat: Meshcat | None = None, real_time: bool = False, progress: bool = False
) -> Simulation:
    """Runs `scenario` (on its physics engine) and returns the Simulation.
    `meshcat`: a pydrake Meshcat to draw the run in (pydrake.geometry.
    StartMeshcat()); `real_time`: paced at the wall clock's rate; `progress`:
    a bar on stderr. A fall ends the run early (Simulation.fell). Build the
    diagram yourself (diagrams.runner.build_diagram, run_diagram) to run it
    more than once or to read its context."""
    run = build_diagram(scenario, real_time=real_time, meshcat=meshcat)
    try:
        with simulation_progress(scenario.duration, enabled=progress) as show:
            record = run_diagram(run, progress=lambda t, duration, timing, status: show(t))
    finally:
        run.close()
    return Simulation(scenario, run.description, record)


def add_controller_to_plant(
    builder: DiagramBuilder,
    scenario: Scenario,
    plant: MultibodyPlant,
    model_instance: ModelInstanceIndex,
    operator: OperatorInput | None = None,
) -> LocomotionController:
    """Adds the locomotion controller (diagrams.controller, configured by
    `scenario.controller` and `scenario.actuators`) to `builder` for one's
    own finalized MultibodyPlant `plant` whose `model_instance` is the
    scenario's robot as Parser(plant).AddModels(str(scenario.
    robot_description().urdf_path)) loads it (its floating `body` and the
    joints and `*_motor` actuators of that URDF). Wires the plant's state to
    the controller's robot_state (the canonical layout, a MatrixGain), the
    controller's joint_torques to the model's actuation input, and the same
    torques back to its measured_torques (ideal motors: put an actuator
    model between them to have one). The controller then plans from the
    plant's true state (no estimator). `operator`: who commands (default
    the scenario's schedule of commands, diagrams.runner.scheduled_operator). Returns the
    LocomotionController (its `diagram` holds the ports documented in
    diagrams.controller). The plant's time step should divide
    scenario.controller.leg_control_period."""
    from pydrake.systems.primitives import MatrixGain

    from cheetah3.diagrams.controller import make_locomotion_controller
    from cheetah3.diagrams.simulated_robot import permutation_matrix, state_permutation
    from cheetah3.robot.robot_description import NUM_JOINTS

    description = scenario.robot_description()
    if operator is None:
        operator = scheduled_operator(scenario)
    controller = make_locomotion_controller(description, scenario.controller, operator, scenario.actuators)
    control = builder.AddNamedSystem("controller", controller.diagram)
    state_rows, _, actuation_rows = state_permutation(plant, model_instance)
    state = builder.AddNamedSystem(
        "plant_state_to_robot_state",
        MatrixGain(permutation_matrix(state_rows, plant.num_multibody_states(model_instance))),
    )
    to_actuation = builder.AddNamedSystem(
        "joint_torques_to_actuation", MatrixGain(permutation_matrix(actuation_rows, NUM_JOINTS).T)
    )
    builder.Connect(plant.get_state_output_port(model_instance), state.get_input_port())
    builder.Connect(state.get_output_port(), control.GetInputPort("robot_state"))
    builder.Connect(control.GetOutputPort("joint_torques"), to_actuation.get_input_port())
    builder.Connect(to_actuation.get_output_port(), plant.get_actuation_input_port(model_instance))
    builder.Connect(control.GetOutputPort("joint_torques"), control.GetInputPort("measured_torques"))
    return controller


__all__ = [
    "CommandRateLimits",
    "CommandSegment",
    "Disturbance",
    "Payload",
    "Scenario",
    "ScenarioError",
    "Simulation",
    "Terrain",
    "add_controller_to_plant",
    "gaits",
    "load_scenario",
    "robots",
    "scenario_file",
    "scenarios",
    "simulate",
]
