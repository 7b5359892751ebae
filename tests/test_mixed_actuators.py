"""Each joint its own actuator: a robot file's `actuators` per joint (an
electric motor, or `motor: none` for a hydraulic joint), actuators derived
joint by joint from a URDF's limits, the one-line error where one motor
model cannot hold a robot standing, and a HyQ-like robot (an electric
ab/ad behind 100:1, hydraulic hip and knee at 1:1) trotting at its command.

The HyQ-like URDF is written here from IIT HyQ's published facts, as
example-robot-data's hyq_description gives them: a 60.96 kg trunk, 0.35 m
thighs of 2.638 kg, 0.346 m shanks of 0.881 kg, 2.93 kg hip assemblies,
ab/ad joints at (+-0.3735, +-0.207) m, 150 N m and 12 rad/s at every joint,
0.02175 m foot spheres: 86.8 kg in all.
"""

import logging

import numpy as np
import pytest
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import AddMultibodyPlantSceneGraph
from pydrake.systems.framework import DiagramBuilder

from cheetah3.diagrams.metrics import body_motion, compute_metrics
from cheetah3.diagrams.runner import build_diagram, run_diagram
from cheetah3.diagrams.scenario import ScenarioError, parse_scenario
from cheetah3.models.generate_mit_urdf import Inertial, QuadrupedParameters, urdf_text
from cheetah3.robot.actuator_model import (
    HYDRAULIC_FULL_TORQUE_SPEED_FRACTION,
    ActuatorConfig,
    JointActuator,
    delivered_torques,
    torque_limits,
)
from cheetah3.robot.canonical_urdf import add_robot_model
from cheetah3.robot.robot_description import RobotDescription, standing_joint_torques
from cheetah3.robot.robot_state import ROBOT_STATE_SIZE
from cheetah3.world.actuators import Actuators

HYQ_LIKE = QuadrupedParameters(
    name="hyq_like",
    title="IIT HyQ's published facts (example-robot-data's hyq_description)",
    body_mass=58.96,  # the trunk's 60.96 kg less its four ab/ad motors
    body_size=(0.9, 0.35, 0.15),
    body_inertia=(1.5726, 8.5016, 9.1955),  # the trunk's diagonal
    abad_location=(0.3735, 0.207, 0.0),
    abad_link_length=0.0,
    hip_link_length=0.35,
    knee_link_length=0.346,
    foot_offset=0.0,
    foot_radius=0.02175,
    abad_link=Inertial(2.93, (0.0, 0.0, -0.043), (0.00571, 0.05486, 0.05071, 0.0, 0.0, 0.0)),
    thigh_link=Inertial(2.638, (0.0, 0.0, -0.15074), (0.02811, 0.02719, 0.00368, 0.0, 0.0, 0.0)),
    shank_link=Inertial(0.881, (0.0, 0.0, -0.1254), (0.01256, 0.01233, 0.00047, 0.0, 0.0, 0.0)),
    gear_ratios=(100.0, 1.0, 1.0),  # an electric ab/ad behind a 100:1 harmonic drive; hydraulic hip and knee
    joint_torque_limits=(150.0, 150.0, 150.0),
    joint_velocity_limits=(12.0, 12.0, 12.0),
    joint_damping=0.1,
    joint_limits=((-1.2, 1.2), (-2.6, 2.6), (0.35, 2.44)),
    rotor_masses=(0.5, 0.0, 0.0),  # an ab/ad motor on the trunk; no rotor at a hydraulic joint
    rotor_spin_inertias=(1.0e-5, 0.0, 0.0),
    abad_rotor_location=(0.3735, 0.207, 0.0),
    hip_rotor_location=(0.0, 0.0, 0.0),
    thigh_collision_radius=0.03,
    shank_collision_radius=0.02,
)
# the HyQ's actuators as a new user writes them: the ab/ad from its joint facts, hip and knee hydraulic
PER_JOINT = (
    "actuators:\n"
    "  abad: {torque_limit: 150, no_load_speed: 12}\n"
    "  hip: {motor: none, torque_limit: 150, speed_limit: 12}\n"
    "  knee: {motor: none, torque_limit: 150, speed_limit: 12}\n"
)
# one motor model for the three joints, sized from the ab/ad: what the loader used to run
ONE_MOTOR = "actuators: {motor_torque_limit: 1.5, torque_constant: 0.01, resistance: 0.0064, voltage: 24}\n"
TROT = (
    "duration: 4.0\n"
    "commands:\n"
    "  - {time: 0.0, gait: stand}\n"
    "  - {time: 0.5, gait: trot}\n"
    "  - {time: 1.0, gait: trot, vx: 0.95}\n"
)


def write_hyq_like(folder, actuators: str = PER_JOINT, name: str = "hyq_like"):
    """The HyQ-like URDF and a robot file on it in `folder`; the robot file's path."""
    (folder / "hyq_like.urdf").write_text(urdf_text(HYQ_LIKE))
    robot = folder / f"{name}.yaml"
    robot.write_text("urdf: hyq_like.urdf\ncanonical: true\nmpc_steps_per_segment: 2\n" + actuators)
    return robot


def test_the_hyq_like_model_has_hyqs_mass_and_legs(tmp_path):
    description = RobotDescription.from_robot(str(write_hyq_like(tmp_path)))
    assert description.total_mass == pytest.approx(86.756, abs=1e-3)
    assert (description.thigh_length, description.shank_length) == (0.35, 0.346)
    np.testing.assert_array_equal(description.gear_ratios, [100.0, 1.0, 1.0] * 4)


def test_a_hydraulic_joint_has_its_torque_limit_up_to_half_its_speed_limit_and_none_at_it():
    hydraulic = JointActuator(motor="none", torque_limit=150.0, speed_limit=12.0)
    config = ActuatorConfig(gear_ratios=[100.0, 1.0, 1.0], hip=hydraulic, knee=hydraulic)
    speeds = np.array([0.0, 6.0 - 1e-9, 9.0, 12.0, 14.0])
    upper = [torque_limits(config, np.full(12, v), np.full(12, 1e4))[1][1] for v in speeds]
    lower = [torque_limits(config, np.full(12, v), np.full(12, 1e4))[0][1] for v in speeds]
    assert HYDRAULIC_FULL_TORQUE_SPEED_FRACTION == 0.5
    np.testing.assert_allclose(upper, [150.0, 150.0, 75.0, 0.0, -50.0], atol=1e-6)  # brakes past the limit
    np.testing.assert_allclose(lower, -150.0)  # braking keeps its full torque
    np.testing.assert_allclose(delivered_torques(config, np.full(12, 40.0), np.full(12, 10.0))[1::3], 40.0)
    np.testing.assert_allclose(config.no_load_speeds()[1:], 12.0)
    np.testing.assert_allclose(config.knee_speeds()[1:], 6.0)
    np.testing.assert_allclose(config.stall_torques(), [2720.0, 150.0, 150.0])  # the ab/ad on the shared motor


def test_a_joints_own_electric_motor_takes_the_shared_motors_fields_it_leaves_out():
    config = ActuatorConfig(knee=JointActuator(motor_torque_limit=40.0))
    assert config.joint_actuator("knee").torque_constant == 0.266
    assert config.joint_actuator("hip").motor_torque_limit == 27.2
    stall = delivered_torques(config, np.full(12, 1e4), np.zeros(12))
    np.testing.assert_allclose(stall[:3], [27.2 * 7.66666666667, 27.2 * 7.66666666667, 40.0 * 8.846])
    # a scenario's voltage feeds every electric joint, the knee's own motor too
    faster = ActuatorConfig(voltage=130.0, knee=JointActuator(motor_torque_limit=40.0))
    np.testing.assert_allclose(faster.no_load_speeds(), 2 * config.no_load_speeds())


def test_the_actuators_system_is_the_core_model_joint_by_joint(rng):
    hydraulic = JointActuator(motor="none", torque_limit=150.0, speed_limit=12.0)
    config = ActuatorConfig(gear_ratios=[100.0, 1.0, 1.0], motor_torque_limit=1.5, torque_constant=0.01)
    config.resistance, config.voltage, config.hip, config.knee = 0.0064, 24.0, hydraulic, hydraulic
    system = Actuators(config)
    context = system.CreateDefaultContext()
    for _ in range(50):
        commanded, speeds = rng.uniform(-300.0, 300.0, 12), rng.uniform(-16.0, 16.0, 12)
        state = np.zeros(ROBOT_STATE_SIZE)
        state[25:37] = speeds
        system.GetInputPort("robot_state").FixValue(context, state)
        system.GetInputPort("commanded_torques").FixValue(context, commanded)
        delivered = system.GetOutputPort("joint_torques").Eval(context)
        np.testing.assert_allclose(delivered, delivered_torques(config, commanded, speeds), rtol=1e-12, atol=1e-9)


def test_actuators_left_out_are_derived_joint_by_joint_from_the_urdfs_limits(tmp_path, caplog):
    with caplog.at_level("WARNING", logger="cheetah3.robot"):
        scenario = parse_scenario(f"robot: {write_hyq_like(tmp_path, actuators='')}")
    actuators = scenario.actuators
    # each joint its URDF's 150 N m and 12 rad/s, the ab/ad behind 100:1 as the hip and knee at 1:1
    np.testing.assert_allclose(actuators.stall_torques(), 150.0)
    np.testing.assert_allclose(actuators.no_load_speeds(), 12.0)
    assert actuators.motor_torque_limit == pytest.approx(1.5) and actuators.hip.motor_torque_limit == 150.0
    notes = [r.getMessage() for r in caplog.records if "no actuators in its file" in r.getMessage()]
    assert len(notes) == 1 and "each joint its own motor: abad 150 N m at 100:1" in notes[0]
    assert "no-load speed 12 rad/s; hip 150 N m at 1:1" in notes[0]


def test_the_robot_files_per_joint_actuators(tmp_path):
    scenario = parse_scenario(f"robot: {write_hyq_like(tmp_path)}")
    actuators = scenario.actuators
    np.testing.assert_array_equal(actuators.hydraulic_joints(), [False, True, True])
    np.testing.assert_allclose(actuators.stall_torques(), 150.0)
    np.testing.assert_allclose(actuators.no_load_speeds(), 12.0)
    assert (actuators.hip.torque_limit, actuators.hip.speed_limit) == (150.0, 12.0)


def test_one_motor_model_that_cannot_hold_the_robot_standing_is_a_one_line_error(tmp_path):
    robot = write_hyq_like(tmp_path, ONE_MOTOR, name="one_motor")
    with pytest.raises(ScenarioError) as error:
        parse_scenario(f"robot: {robot}")
    message = str(error.value)
    assert "\n" not in message
    assert message.startswith(
        "<scenario>: robot one_motor: actuators: one motor model cannot fit these joints: at gear ratios 100, 1, 1 "
        "it gives the hip and knee 1.5 and 1.5 N m, and holding the robot standing at 0.46 m needs 4.5 and "
    )
    assert message.endswith("give each joint its own (actuators: {abad: ..., hip: ..., knee: ...})")
    needed = np.abs(standing_joint_torques(RobotDescription.from_robot(str(write_hyq_like(tmp_path))))).max()
    assert 30.0 < needed < 150.0  # the knee's share of 86.8 kg, which HyQ's 150 N m holds


@pytest.mark.parametrize(
    "actuators, message",
    [
        (
            "{abad: {torque_limit: 150}}",
            "actuators.motor_torque_limit: missing (give motor_torque_limit, "
            "torque_constant, resistance, voltage, or give abad and hip and knee each its own)",
        ),
        (
            "{abad: {torque_limit: 150, no_load_speed: 12}, hip: {motor: none, torque_limit: 150}, "
            "knee: {motor: none, torque_limit: 150, speed_limit: 12}}",
            "actuators.hip.speed_limit: missing (motor: none needs torque_limit and speed_limit)",
        ),
        (
            "{abad: {torque_limit: 150, no_load_speed: 12}, hip: {motor: none, torque_limit: 150, speed_limit: 12, "
            "voltage: 24}, knee: {motor: none, torque_limit: 150, speed_limit: 12}}",
            "actuators.hip.voltage: a joint with motor: none has only torque_limit and speed_limit",
        ),
        (
            "{abad: {torque_limit: 150, no_load_speed: 12, gear_ratio: 50}, hip: {motor: none, torque_limit: 150, "
            "speed_limit: 12}, knee: {motor: none, torque_limit: 150, speed_limit: 12}}",
            "actuators.abad.gear_ratio: 50.0 is not the robot's gear ratio 100.0 (leave it out: the robot's is used)",
        ),
        (
            "{abad: {torque_limit: true, no_load_speed: 12}, hip: {motor: none, torque_limit: 150, speed_limit: 12}, "
            "knee: {motor: none, torque_limit: 150, speed_limit: 12}}",
            "actuators.abad.torque_limit: must be a number, got True",
        ),
        (
            "{abad: {torque_limit: 150, no_load_speed: 12}, hip: {motor: hydraulic, torque_limit: 150, "
            "speed_limit: 12}, knee: {motor: none, torque_limit: 150, speed_limit: 12}}",
            "actuators.hip.motor: unknown value 'hydraulic'; choose one of ('electric', 'none')",
        ),
        (
            "{abad: {torque_limit: 150, no_load_speed: 12}, hip: {motor: none, torque_limit: 150, speed_limit: 12}, "
            "knee: {motor: none, torque_limit: 20, speed_limit: 12}}",
            "actuators.knee: the knee gets 20 N m, and holding the robot standing at 0.46 m needs ",
        ),
    ],
)
def test_per_joint_actuators_given_wrong_are_a_one_line_error(tmp_path, actuators, message):
    robot = write_hyq_like(tmp_path, f"actuators: {actuators}\n", name="wrong")
    with pytest.raises(ScenarioError) as error:
        parse_scenario(f"robot: {robot}")
    assert str(error.value).startswith(f"<scenario>: robot wrong: {message}") and "\n" not in str(error.value)


def test_drakes_parser_warnings_are_one_line_naming_the_links(tmp_path, caplog):
    # HyQ's massless dummy links carry an inertia of 1e-6 in every entry, which Drake warns about (8 lines each)
    dummy = '<inertia ixx="1e-6" ixy="1e-6" ixz="1e-6" iyy="1e-6" iyz="1e-6" izz="1e-6"/>'
    text = urdf_text(HYQ_LIKE)
    for leg in ("FR", "HL"):
        link = f'<link name="{leg}_foot">'
        text = text.replace(link, f'{link}\n    <inertial><mass value="1e-6"/>{dummy}</inertial>')
    urdf = tmp_path / "dummies.urdf"
    urdf.write_text(text)
    with caplog.at_level(logging.DEBUG, logger="cheetah3.robot"):
        plant, _ = AddMultibodyPlantSceneGraph(DiagramBuilder(), 0.001)  # the collision filters need a scene graph
        add_robot_model(Parser(plant), urdf)
    drake = [r for r in caplog.records if r.name == "drake"]
    ours = [r.getMessage() for r in caplog.records if r.name == "cheetah3.robot" and r.levelno == logging.WARNING]
    assert drake == [] and len(ours) == 1
    assert ours[0].startswith(
        "Drake warns 2 times on dummies.urdf, on the links FR_foot, HL_foot: While parsing inertia matrix: "
        "MakeFromMomentsAndProductsOfInertia(): The rotational inertia did not pass the test CouldBePhysicallyValid()"
    )
    assert len([r for r in caplog.records if r.name == "cheetah3.robot" and r.levelno == logging.DEBUG]) == 2


@pytest.mark.closed_loop
def test_the_hyq_like_robot_with_hydraulic_hip_and_knee_trots_at_its_command(tmp_path):
    scenario = parse_scenario(f"robot: {write_hyq_like(tmp_path)}\n" + TROT, folder=tmp_path)
    run = run_diagram(build_diagram(scenario))
    metrics = compute_metrics(scenario, run)
    assert not metrics["fell"] and metrics["duration"] == pytest.approx(4.0)
    assert metrics["mean_vx"] == pytest.approx(0.95, rel=0.15)  # over the last 2 s (0.953 measured)
    assert abs(metrics["mean_vy"]) < 0.1
    # it pitches to 10.9 deg as it speeds up at 2 m/s^2, 1 deg once at speed
    assert np.degrees(max(metrics["max_abs_roll"], metrics["max_abs_pitch"])) < 15.0
    # and stands tall while trotting: not the 0.33 m crouch of one motor model sized from the ab/ad
    height = body_motion(run)["height"][run.times >= 3.0]
    assert np.mean(height) == pytest.approx(scenario.nominal_body_height, rel=0.05)
    assert metrics["mpc_failures"] == 0 and not any(metrics["non_finite"].values())
