"""The Python API (cheetah3.diagrams.api): a scenario for any robot with
that robot's defaults, a field changed and run, the recording as arrays, a
DataFrame, metrics and plots, and the controller on a Drake plant of one's
own."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from cheetah3.controller_config import ControllerConfig
from cheetah3.diagrams.api import (
    CommandSegment,
    Scenario,
    ScenarioError,
    add_controller_to_plant,
    gaits,
    robots,
    scenario_file,
    scenarios,
    simulate,
)
from cheetah3.diagrams.scenario import load_scenario, parse_scenario
from cheetah3.robot.robot_description import LEG_NAMES
from cheetah3.signals import MpcPlanVector

GO1_FOOT_DAMPING = 14.04  # N s/m: the Cheetah 3's 40 scaled to the Go1


def test_a_scenario_built_in_python_gets_its_robots_defaults():
    # the trap: robot defaults were applied only while parsing YAML
    from_file = parse_scenario("robot: go1")
    for scenario in (Scenario(robot="go1"), Scenario.for_robot("go1")):
        assert scenario.controller.stance.foot_damping == pytest.approx(GO1_FOOT_DAMPING, abs=0.01)
        assert scenario.controller == from_file.controller
        assert scenario.actuators == from_file.actuators
        assert scenario.hardware == from_file.hardware
    assert Scenario().controller.stance.foot_damping == 40.0
    assert Scenario.for_robot("go1").actuators.motor_torque_limit < 0.2 * Scenario().actuators.motor_torque_limit
    # a field given stays as given; the others still take the robot's
    mine = ControllerConfig()
    given = Scenario(robot="go1", controller=dataclasses.replace(mine, leg_control_period=0.002))
    assert given.controller.leg_control_period == 0.002 and given.controller.stance.foot_damping == 40.0
    assert given.actuators == from_file.actuators
    # for_robot's fields are set over the robot's defaults and validated
    trot = [CommandSegment(gait="trot", vx=0.5)]
    built = Scenario.for_robot("go1", duration=3.0, commands=trot)
    assert built == parse_scenario("robot: go1\nduration: 3.0\ncommands: [{gait: trot, vx: 0.5}]\n")


@pytest.mark.parametrize(
    "fields, message",
    [
        ({"duration": -1.0}, "duration: must be positive, got -1.0"),
        ({"durration": 3.0}, "durration: no such scenario field"),
        ({"commands": "trot"}, "commands: needs a list, got 'trot'"),
        ({"commands": [{"gait": "trot"}]}, "commands: needs a list of CommandSegment"),
        ({"duration": "3"}, "duration: needs a float, got '3'"),
        ({"commands": [CommandSegment(gait="moonwalk")]}, "commands[0].gait: unknown gait 'moonwalk'"),
    ],
)
def test_a_bad_field_is_named_in_one_line(fields, message):
    with pytest.raises(ScenarioError) as error:
        Scenario.for_robot("go1", **fields)
    assert message in str(error.value) and "\n" not in str(error.value)


def test_an_unknown_robot_names_the_known_ones():
    with pytest.raises(ScenarioError, match=r"robot: unknown robot 'robodog' \(known: .*go1"):
        Scenario.for_robot("robodog")


def test_the_catalogue_and_shipped_scenarios_by_name():
    assert {"cheetah3", "go1", "mini_cheetah", "anymal_c"} <= set(robots())
    assert {"stand", "trot", "bound", "gallop"} <= set(gaits())
    assert {"trot", "stand", "robots/go1"} <= set(scenarios())
    assert load_scenario(scenario_file("go1")).robot == "go1"
    with pytest.raises(ScenarioError, match="no shipped scenario 'trott'"):
        scenario_file("trott")


@pytest.fixture(scope="module")
def go1_trot():
    scenario = Scenario.for_robot("go1", duration=2.0, commands=[CommandSegment(gait="trot", vx=0.5)])
    scenario.controller.mpc.horizon = 16  # a field changed after building
    return simulate(scenario)


@pytest.mark.closed_loop
def test_a_run_from_python_walks_and_gives_arrays_a_dataframe_and_metrics(go1_trot):
    result = go1_trot
    assert not result.fell
    plan = result.run.signals["plan"]
    assert MpcPlanVector.horizon_of(plan.shape[1]) == 16
    table = result.dataframe()
    assert len(table) == len(result.run.times) == 201
    assert list(table.columns[:4]) == ["time", "x", "y", "z"]
    for leg in LEG_NAMES:
        assert {f"contact_{leg}", f"force_z_{leg}"} <= set(table.columns)
    metrics = result.metrics()
    final = table[table.time >= 0.0]
    assert final.vx.mean() == pytest.approx(metrics["mean_vx"], rel=1e-9)
    assert metrics["final_position"][0] == pytest.approx(table.x.iloc[-1])
    moving = table[table.time >= 1.0]
    assert moving.vx.mean() == pytest.approx(0.5, rel=0.15)
    assert (moving.command_vx == 0.5).all() and abs(moving.vy.mean()) < 0.05
    assert moving.z.min() > 0.8 * result.scenario.nominal_body_height
    for leg in LEG_NAMES:
        # a trot: each foot planted about half the time, carrying the body's weight with its diagonal pair
        assert 0.3 < moving[f"contact_{leg}"].mean() < 0.7
        planted = moving[moving[f"contact_{leg}"] > 0.5][f"force_z_{leg}"]
        assert planted.median() > 0.25 * result.description.total_mass * 9.81
    assert np.array_equal(table.roll.to_numpy(), result.motion()["roll"])


@pytest.mark.closed_loop
def test_a_run_from_python_writes_its_plots(go1_trot, tmp_path):
    paths = go1_trot.plot(tmp_path / "plots")
    names = sorted(path.stem for path in paths)
    assert names == ["ground_reaction_forces", "mpc_solve_times", "orientation", "velocity_tracking"]
    assert all(path.stat().st_size > 10_000 for path in paths)


@pytest.mark.closed_loop
def test_the_controller_stands_a_drake_plant_of_ones_own():
    from pydrake.geometry import HalfSpace
    from pydrake.math import RigidTransform
    from pydrake.multibody.parsing import Parser
    from pydrake.multibody.plant import AddMultibodyPlantSceneGraph, CoulombFriction
    from pydrake.systems.analysis import Simulator
    from pydrake.systems.framework import DiagramBuilder
    from pydrake.systems.primitives import LogVectorOutput

    from cheetah3.diagrams.simulated_robot import place_standing, state_permutation

    scenario = Scenario.for_robot("cheetah3", state_source="ground_truth", commands=[CommandSegment(gait="stand")])
    description = scenario.robot_description()
    builder = DiagramBuilder()
    plant, _ = AddMultibodyPlantSceneGraph(builder, time_step=0.001)
    (model,) = Parser(plant).AddModels(str(description.urdf_path))
    plant.RegisterCollisionGeometry(
        plant.world_body(), RigidTransform(), HalfSpace(), "ground", CoulombFriction(0.8, 0.8)
    )
    plant.Finalize()
    controller = add_controller_to_plant(builder, scenario, plant, model)
    logger = LogVectorOutput(plant.get_state_output_port(model), builder, 0.01)
    diagram = builder.Build()
    context = diagram.CreateDefaultContext()
    height = scenario.nominal_body_height
    _, drake_positions, _ = state_permutation(plant, model)
    body = plant.GetBodyByName("body", model)
    # crouched 5 cm below its standing height: the controller stands it up
    place_standing(plant, body, drake_positions, description, context, height - 0.05)
    simulator = Simulator(diagram, context)
    simulator.AdvanceTo(1.5)
    z = logger.FindLog(context).data()[6]  # the floating body's z (quaternion first)
    assert z[-1] == pytest.approx(height, abs=0.02)
    assert z[0] < height - 0.04
    assert controller.mpc is not None and controller.horizon >= scenario.controller.mpc.horizon
