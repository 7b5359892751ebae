"""Robot files (models/robots/): every robot loads from its URDF and its
file, in this code base's conventions, with one-line errors for bad files;
the controller and the gaits are scaled to each robot from the Cheetah 3's."""

import re
from pathlib import Path

import numpy as np
import pytest
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import AddMultibodyPlantSceneGraph, MultibodyPlant
from pydrake.systems.framework import DiagramBuilder

from cheetah3.controller_config import ControllerConfig
from cheetah3.controller_scaling import RobotScale, scaled_controller_config, scaled_gait
from cheetah3.diagrams.scenario import ScenarioError, load_scenario, parse_scenario
from cheetah3.gait.gait_table import GAITS
from cheetah3.robot.actuator_model import delivered_torques
from cheetah3.robot.canonical_urdf import canonical_urdf
from cheetah3.robot.leg_kinematics import LegKinematics
from cheetah3.robot.robot_description import JOINT_NAMES, RobotDescription, standing_body_height
from cheetah3.robot.robot_file import RobotFileError, load_robot_file, robot_names

REPOSITORY_ROOT = Path(__file__).resolve().parents[1]

# total masses as the URDFs give them (kg)
MASSES = {
    "cheetah3": 47.395,
    "mini_cheetah": 8.912,
    "go1": 13.101,
    "a1": 13.741,
    "go2": 16.085,
    "solo12": 2.5,
    "anymal_c": 52.135,
}


def test_the_shipped_robots():
    assert set(robot_names()) == set(MASSES)


@pytest.fixture(scope="module", params=sorted(MASSES))
def robot(request):
    return request.param, RobotDescription.from_robot(request.param)


def test_drake_reads_the_canonical_model_with_every_actuator(robot):
    name, description = robot
    plant = MultibodyPlant(0.001)
    (model,) = Parser(plant).AddModels(str(description.urdf_path))
    plant.Finalize()
    assert plant.num_actuators() == 12 and plant.num_positions() == 19
    assert plant.GetBodyByName("body", model).is_floating_base_body()
    assert {plant.get_joint_actuator(i).joint().name() for i in plant.GetJointActuatorIndices()} == set(JOINT_NAMES)
    assert plant.CalcTotalMass(plant.CreateDefaultContext()) == pytest.approx(MASSES[name], abs=1e-3)
    assert description.total_mass == pytest.approx(MASSES[name], abs=1e-3)


def test_standing_puts_each_foot_below_its_hip_at_the_nominal_height(robot):
    _, description = robot
    height = description.nominal_body_height
    feet = LegKinematics(description).foot_positions(description.standing_joint_positions(height))
    np.testing.assert_allclose(feet[:, 0], description.hip_positions[:, 0], atol=1e-9)
    np.testing.assert_allclose(feet[:, 2], -(height - description.foot_radius), atol=1e-9)
    q = description.standing_joint_positions(height)
    assert np.all(q >= description.joint_lower_limits) and np.all(q <= description.joint_upper_limits)


def test_unitree_thigh_and_calf_are_turned_to_the_canonical_axes():
    go1 = RobotDescription.from_robot("go1")
    # the URDF's calf turns about +y within [-2.818, -0.888]; the canonical knee about -y
    np.testing.assert_allclose([go1.joint_lower_limits[2], go1.joint_upper_limits[2]], [0.888, 2.818])
    np.testing.assert_allclose([go1.joint_lower_limits[1], go1.joint_upper_limits[1]], [-4.501, 0.686])
    # a positive canonical hip angle swings the foot forward, as on the Cheetah 3
    kinematics = LegKinematics(go1)
    q = go1.standing_joint_positions(go1.nominal_body_height)
    swung = q.copy()
    swung[1] += 0.1
    assert kinematics.foot_positions(swung)[0, 0] > kinematics.foot_positions(q)[0, 0] + 0.01
    np.testing.assert_allclose(go1.gear_ratios[:3], [6.33, 6.33, 9.495])
    np.testing.assert_allclose(go1.reflected_inertias[2], 1.11842e-4 * 9.495**2)


def test_solo12s_hind_knees_bend_in_front_of_the_feet():
    solo = RobotDescription.from_robot("solo12")
    np.testing.assert_array_equal(solo.knee_directions, [1.0, 1.0, -1.0, -1.0])
    standing = solo.standing_joint_positions(solo.nominal_body_height).reshape(4, 3)
    assert np.all(standing[:2, 2] > 1.5) and np.all(standing[2:, 2] < -1.5)  # the package's pose: +-1.6 rad
    # the robot file's limits replace the URDF's +-10 rad placeholders, mirrored on the hind legs
    np.testing.assert_allclose(solo.joint_lower_limits[[2, 8]], [0.1, -3.0])
    np.testing.assert_allclose(solo.joint_upper_limits[[2, 8]], [3.0, -0.1])
    np.testing.assert_allclose(solo.effort_limits, 2.7)


def test_anymals_shanks_point_off_straight_down_and_it_still_stands_feet_below_hips():
    anymal = RobotDescription.from_robot("anymal_c")
    np.testing.assert_allclose(anymal.shank_vectors[:, 0], [0.08795, 0.08795, -0.08795, -0.08795])
    # the legs' planes lie 0.113 m outside the hip joints: the nominal footholds follow them
    np.testing.assert_allclose(np.abs(anymal.leg_plane_origins[:, 1]), 0.3012, atol=1e-4)
    q = anymal.standing_joint_positions(0.5)
    feet = LegKinematics(anymal).foot_positions(q)
    np.testing.assert_allclose(feet[:, 0], anymal.hip_positions[:, 0], atol=1e-9)
    np.testing.assert_allclose(feet[:, 2], -0.47, atol=1e-9)
    assert np.all(q[[2, 5]] > 0) and np.all(q[[8, 11]] < 0)  # hind knees forward


def test_the_canonical_copy_is_written_once_per_content():
    go1 = load_robot_file("go1")
    first = canonical_urdf(go1)
    mtime = first.stat().st_mtime_ns
    assert canonical_urdf(go1) == first and first.stat().st_mtime_ns == mtime
    text = first.read_text()
    assert "<mesh" not in text and "friction=" not in text  # no meshes, no joint friction


@pytest.mark.parametrize(
    "robot, message",
    [
        ("unicorn", "robot: unknown robot 'unicorn' (known: a1, anymal_c, cheetah3, go1, go2, mini_cheetah, solo12)"),
        ("{dir}/extra.yaml", "robot extra: unknown field 'wings'"),
        ("{dir}/signs.yaml", "robot signs: joint_signs: each must be 1 or -1"),
        ("{dir}/joint.yaml", "robot joint: joints: the URDF has no joint 'FR_thigh' (the FR hip)"),
    ],
)
def test_a_bad_robot_file_is_one_line_naming_the_field(tmp_path, robot, message):
    go1 = (load_robot_file("go1").path).read_text()
    (tmp_path / "extra.yaml").write_text(go1 + "wings: 2\n")
    (tmp_path / "signs.yaml").write_text(go1.replace("joint_signs: [1, -1, -1]", "joint_signs: [1, -2, -1]"))
    (tmp_path / "joint.yaml").write_text(go1.replace('hip: "{leg}_thigh_joint"', 'hip: "{leg}_thigh"'))
    with pytest.raises(RobotFileError) as error:
        RobotDescription.from_robot(robot.format(dir=tmp_path))
    assert str(error.value) == message and "\n" not in str(error.value)


def test_a_scenario_on_an_unknown_robot_is_rejected_in_one_line():
    with pytest.raises(ScenarioError, match=r"^<scenario>: robot: unknown robot 'unicorn' \(known: .*\)$"):
        parse_scenario("robot: unicorn")


def test_the_cheetah3_keeps_the_tuned_configuration():
    scenario = parse_scenario("robot: cheetah3")
    assert scenario.controller == ControllerConfig()
    assert scenario.gait_library() == GAITS


def test_the_configuration_scales_by_dynamic_similarity():
    scale = RobotScale(mass=0.25, length=0.64, inertia=(1.0, 1.2, 1.0))
    config = scaled_controller_config(ControllerConfig(), scale)
    base = ControllerConfig()
    assert config.mpc.f_max == pytest.approx(0.25 * base.mpc.f_max)  # forces by mass
    assert config.swing.swing_height == pytest.approx(0.64 * base.swing.swing_height)  # lengths by length
    assert config.swing.natural_frequency[0] == pytest.approx(base.swing.natural_frequency[0] / 0.8)  # 1 / sqrt(0.64)
    assert config.contact_detection.late_touchdown_speed == pytest.approx(0.8 * 0.6)  # speeds by sqrt(length)
    assert config.mpc.force_weight == pytest.approx(16.0 * base.mpc.force_weight)
    weights, base_weights = np.array(config.mpc.state_weights), np.array(base.mpc.state_weights)
    np.testing.assert_allclose(weights[[0, 1, 2]], base_weights[[0, 1, 2]] * [1.0, 1.44, 1.0])  # angles by s_I^2
    assert weights[5] == pytest.approx(base_weights[5] / 0.64**2)  # height by 1 / s_L^2
    assert weights[9] == pytest.approx(base_weights[9] / 0.64)  # velocity by s_t^2 / s_L^2
    assert weights[6] == pytest.approx(base_weights[6] * 0.64)  # roll rate by s_I^2 s_t^2
    assert base == ControllerConfig()  # the tuned configuration itself is left alone
    trot = scaled_gait(GAITS["trot"], scale, mpc_steps_per_segment=2)
    assert trot.segments == 20 and trot.mpc_step == pytest.approx(0.013)  # 33 ms x 0.8 / 2, to the ms
    assert trot.period == pytest.approx(0.26) and trot.top_speed == pytest.approx(0.8 * GAITS["trot"].top_speed)


def test_a_go1_scenario_gets_the_scaled_configuration_and_its_own_overrides():
    scenario = parse_scenario("robot: go1\ncontroller: {swing: {swing_height: 0.05}}")
    description = scenario.robot_description()
    reference = RobotDescription.from_robot("cheetah3")
    assert scenario.controller.swing.swing_height == 0.05  # the scenario's own field wins
    ratio = description.total_mass / reference.total_mass
    assert scenario.controller.mpc.f_max == pytest.approx(666.0 * ratio, rel=1e-3)
    assert scenario.controller.mpc.horizon == 20  # the Go1 cuts each segment into two MPC steps
    assert scenario.gait_library()["trot"].mpc_step == pytest.approx(0.013)
    assert scenario.actuators.gear_ratios == [6.33, 6.33, 9.495]  # the robot's actuators
    assert scenario.starting_body_height == pytest.approx(0.29)
    with pytest.raises(ScenarioError, match=r"commands\[0\]\.body_height: 0\.45 m is outside \(0\.145, 0\.406\)"):
        parse_scenario("robot: go1\ncommands: [{time: 0.0, gait: stand, body_height: 0.45}]")


def test_a_robot_files_controller_fields_apply(tmp_path):
    text = load_robot_file("go1").path.read_text() + "controller: {stance: {foot_damping: 9.0}}\n"
    (tmp_path / "go1_damped.yaml").write_text(text)
    scenario = parse_scenario(f"robot: {tmp_path / 'go1_damped.yaml'}")
    assert scenario.controller.stance.foot_damping == 9.0
    (tmp_path / "go1_bad.yaml").write_text(text.replace("foot_damping", "foot_dampng"))
    with pytest.raises(ScenarioError, match=r"robot go1_bad: controller\.stance\.foot_dampng: no such field$"):
        parse_scenario(f"robot: {tmp_path / 'go1_bad.yaml'}")
    (tmp_path / "go1_old.yaml").write_text(text.replace("stance: {foot_damping: 9.0}", "mpc: {dt: 0.02}"))
    with pytest.raises(ScenarioError, match=r"robot go1_old: controller\.mpc\.dt: renamed to controller\.mpc\.step$"):
        parse_scenario(f"robot: {tmp_path / 'go1_old.yaml'}")


def test_another_robots_envelope_runs_at_the_cheetah3s_froude_numbers():
    from analysis.gait_envelope import BEYOND_THE_TOP, STUDIES, for_robot, froude_factor

    trot = next(study for study in STUDIES if study.name == "trot")
    go1 = for_robot(trot, "go1")
    factor = froude_factor("go1")
    assert factor == pytest.approx(np.sqrt(0.29 / 0.45))
    scaled = [round(v * factor, 2) for v in trot.speeds]
    assert go1.speeds == scaled + [round(step * scaled[-1], 2) for step in BEYOND_THE_TOP]
    assert go1.yaw_rates[0] == pytest.approx(trot.yaw_rates[0] / factor, abs=0.01)
    assert go1.robot == "go1" and go1.target_speed is None
    # no level beyond what a scenario accepts (6 rad/s)
    assert max(for_robot(trot, "solo12").yaw_rates) <= 6.0


def test_the_hardwares_gains_scale_with_the_robot():
    from cheetah3.config_fields import dimensions
    from cheetah3.controller_scaling import scaled_fields
    from cheetah3.hardware.safety_supervisor import SafetyLimits

    cheetah, mini = parse_scenario("robot: cheetah3"), parse_scenario("robot: mini_cheetah")
    scale = mini.robot_scale()
    stiffness = scale.mass * scale.length**2 / scale.time**2  # N m / rad
    assert mini.hardware.modes.kp[0] == pytest.approx(cheetah.hardware.modes.kp[0] * stiffness)
    assert mini.hardware.modes.stand_up_duration == pytest.approx(cheetah.hardware.modes.stand_up_duration * scale.time)
    limits = scaled_fields(SafetyLimits.from_model(mini.robot_description()), dimensions(SafetyLimits), scale)
    assert limits.damping_kd == pytest.approx(3.0 * scale.mass * scale.length**2 / scale.time)
    # a scenario's own field still wins over the scaled default
    own = parse_scenario("robot: mini_cheetah\nhardware: {modes: {kd: [1.0, 1.0, 1.0]}}")
    assert own.hardware.modes.kd == [1.0] * 3


# --- robots a new user adds: small synthetic quadrupeds written in tmp_path ---

LEG_PLACES = {"fr": (0.2, -0.08), "fl": (0.2, 0.08), "rr": (-0.2, -0.08), "rl": (-0.2, 0.08)}
THIGH, SHANK, FOOT_RADIUS = 0.2, 0.2, 0.02


def _inertial(mass: float | str, inertia: float = 1e-3) -> str:
    return (
        f'<inertial><mass value="{mass}"/><origin xyz="0 0 0"/>'
        f'<inertia ixx="{inertia}" ixy="0" ixz="0" iyy="{inertia}" iyz="0" izz="{inertia}"/></inertial>'
    )


def synthetic_urdf(
    hip_z: float = 0.0,
    left_abad_axis: str = "1 0 0",
    transmissions: str = "",
    materials: str = "",
    shank_mass: float | str = 0.2,
) -> str:
    """A 9.4 kg quadruped in Unitree's conventions (legs fr, fl, rr, rl; hip and
    knee about +y; 0.2 m thigh and shank), its hip joints `hip_z` above the
    body origin, its left ab/ad joints about `left_abad_axis`; limits 20 N m
    and 20 rad/s everywhere; no transmissions but `transmissions`."""
    legs = []
    for leg, (x, y) in LEG_PLACES.items():
        axis = left_abad_axis if y > 0 else "1 0 0"
        legs.append(
            f'<link name="{leg}_hip">{_inertial(0.5)}</link>'
            f'<joint name="{leg}_haa" type="revolute"><parent link="trunk"/><child link="{leg}_hip"/>'
            f'<origin xyz="{x} {y} {hip_z}"/><axis xyz="{axis}"/>'
            '<limit lower="-0.8" upper="0.4" effort="20" velocity="20"/></joint>'
            f'<link name="{leg}_thigh">{_inertial(0.6)}'
            '<collision><origin xyz="0 0 -0.1"/>'
            '<geometry><cylinder radius="0.02" length="0.2"/></geometry></collision>'
            "</link>"
            f'<joint name="{leg}_hfe" type="revolute"><parent link="{leg}_hip"/><child link="{leg}_thigh"/>'
            f'<origin xyz="0 {0.05 if y > 0 else -0.05} 0"/><axis xyz="0 1 0"/>'
            '<limit lower="-3" upper="3" effort="20" velocity="20"/></joint>'
            f'<link name="{leg}_shank">{_inertial(shank_mass)}</link>'
            f'<joint name="{leg}_kfe" type="revolute"><parent link="{leg}_thigh"/><child link="{leg}_shank"/>'
            f'<origin xyz="0 0 -{THIGH}"/><axis xyz="0 1 0"/>'
            '<limit lower="-2.6" upper="-0.2" effort="20" velocity="20"/></joint>'
            f'<link name="{leg}_foot">{_inertial(0.01)}</link>'
            f'<joint name="{leg}_foot_fixed" type="fixed"><parent link="{leg}_shank"/><child link="{leg}_foot"/>'
            f'<origin xyz="0 0 -{SHANK}"/></joint>'
        )
    body = (
        f'<link name="trunk">{_inertial(4.2)}'
        '<collision><geometry><box size="0.5 0.2 0.1"/></geometry></collision></link>'
    )
    return f'<?xml version="1.0"?><robot name="synthetic">{materials}{body}{"".join(legs)}{transmissions}</robot>'


SYNTHETIC_ROBOT_FILE = """\
urdf: synthetic.urdf
body_link: trunk
legs: {FR: fr, FL: fl, HR: rr, HL: rl}
joints: {abad: "{leg}_haa", hip: "{leg}_hfe", knee: "{leg}_kfe"}
joint_signs: [1, -1, -1]
foot_link: "{leg}_foot"
foot_radius: 0.02
rotor_inertias: [1.0e-5, 1.0e-5, 1.0e-5]
gear_ratios: [10.0, 10.0, 10.0]
"""


def write_robot(folder, urdf: str = None, robot_file: str = SYNTHETIC_ROBOT_FILE, name: str = "synthetic"):
    """The robot file's path, `urdf` (default: synthetic_urdf()) beside it."""
    (folder / "synthetic.urdf").write_text(synthetic_urdf() if urdf is None else urdf)
    path = folder / f"{name}.yaml"
    path.write_text(robot_file)
    return path


def test_the_standing_height_rule_is_measured_from_the_hip_joints(tmp_path):
    # hips 5 cm below the body origin: the rule stands them at 63 % of the legs, not 51 %
    robot = write_robot(tmp_path, synthetic_urdf(hip_z=-0.05))
    description = RobotDescription.from_robot(str(robot))
    assert load_robot_file(str(robot)).nominal_body_height is None  # no "nominal_body_height: missing"
    assert description.nominal_body_height == pytest.approx(0.05 + FOOT_RADIUS + 0.63 * (THIGH + SHANK))
    assert description.nominal_body_height == pytest.approx(
        standing_body_height(description.hip_positions[:, 2], THIGH + SHANK, FOOT_RADIUS)
    )
    q = description.standing_joint_positions(description.nominal_body_height)
    feet = LegKinematics(description).foot_positions(q)
    np.testing.assert_allclose(description.hip_positions[:, 2] - feet[:, 2], 0.63 * (THIGH + SHANK), atol=1e-9)
    # a robot file's own height still wins
    robot.write_text(SYNTHETIC_ROBOT_FILE + "nominal_body_height: 0.3\n")
    assert RobotDescription.from_robot(str(robot)).nominal_body_height == 0.3


def test_per_leg_joint_signs_describe_mirrored_abad_axes(tmp_path):
    # the left ab/ad joints turn about -x, the right ones about +x
    urdf = synthetic_urdf(left_abad_axis="-1 0 0")
    per_leg = SYNTHETIC_ROBOT_FILE.replace(
        "joint_signs: [1, -1, -1]",
        "joint_signs: {FR: [1, -1, -1], FL: [-1, -1, -1], HR: [1, -1, -1], HL: [-1, -1, -1]}",
    )
    mirrored = RobotDescription.from_robot(str(write_robot(tmp_path, urdf, per_leg)))
    np.testing.assert_allclose(mirrored.joint_axes[0::3], [[1.0, 0.0, 0.0]] * 4, atol=1e-12)
    kinematics = LegKinematics(mirrored)
    q = mirrored.standing_joint_positions(0.3)
    rolled = q.copy()
    rolled[0::3] += 0.1  # every ab/ad joint +0.1 rad: canonically, every foot moves to +y
    shift = kinematics.foot_positions(rolled)[:, 1] - kinematics.foot_positions(q)[:, 1]
    assert np.all(shift > 0.02)
    # the URDF's FL limits [-0.8, 0.4] about -x are [-0.4, 0.8] about +x; FR's stay
    np.testing.assert_allclose([mirrored.joint_lower_limits[3], mirrored.joint_upper_limits[3]], [-0.4, 0.8])
    np.testing.assert_allclose([mirrored.joint_lower_limits[0], mirrored.joint_upper_limits[0]], [-0.8, 0.4])
    # one sign for all four legs cannot describe it: one line naming the signs that can
    with pytest.raises(RobotFileError) as error:
        RobotDescription.from_robot(str(write_robot(tmp_path, urdf, name="one_for_all")))
    assert str(error.value) == (
        "robot one_for_all: joint_signs: the FL abad joint ('fl_haa') turns about -x in the body frame, the "
        "canonical abad about +x; joint_signs: {FR: [1, -1, -1], FL: [-1, -1, -1], HR: [1, -1, -1], "
        "HL: [-1, -1, -1]} turns every joint so"
    )
    with pytest.raises(RobotFileError, match=r"^robot unsigned: joint_signs: the FR hip joint \('fr_hfe'\) turns "):
        RobotDescription.from_robot(str(write_robot(tmp_path, robot_file=per_leg.replace("-1", "1"), name="unsigned")))
    bad = per_leg.replace("FL: [-1, -1, -1]", "FL: [-1, 0, -1]")
    with pytest.raises(RobotFileError, match=r"^robot bad: joint_signs\.FL: each must be 1 or -1$"):
        load_robot_file(str(write_robot(tmp_path, urdf, bad, name="bad")))
    with pytest.raises(
        RobotFileError, match=r"^robot three: joint_signs: per leg needs exactly the keys FR, FL, HR, HL$"
    ):
        load_robot_file(str(write_robot(tmp_path, urdf, per_leg.replace(", HL: [-1, -1, -1]", ""), name="three")))


def test_knee_directions_follow_the_knee_limits_or_the_file_and_must_agree(tmp_path):
    # hind knees that bend in front of the feet: the URDF's limits say so about +y
    urdf = synthetic_urdf()
    hind = urdf.split('<link name="rr_hip">')[1]
    urdf = urdf.replace(hind, hind.replace('lower="-2.6" upper="-0.2"', 'lower="0.2" upper="2.6"'))
    description = RobotDescription.from_robot(str(write_robot(tmp_path, urdf)))
    np.testing.assert_array_equal(description.knee_directions, [1.0, 1.0, -1.0, -1.0])
    q = description.standing_joint_positions(0.3)
    assert np.all(q[[2, 5]] > 0.5) and np.all(q[[8, 11]] < -0.5)
    given = SYNTHETIC_ROBOT_FILE + "knees_forward: [HR]\n"
    with pytest.raises(RobotFileError) as error:
        RobotDescription.from_robot(str(write_robot(tmp_path, urdf, given, name="forward")))
    assert str(error.value) == (
        "robot forward: knees_forward: the HL knee's limits [-2.6, -0.2] rad bend it in front of the foot only; "
        "add it to knees_forward"
    )


DRAKE_TRANSMISSIONS = "".join(
    f'<transmission name="{leg}_{joint}_t"><joint name="{leg}_{joint}"/>'
    f'<actuator name="{leg}_{joint}_m"><drake:rotor_inertia value="2e-05"/><drake:gear_ratio value="{gear}"/>'
    "</actuator></transmission>"
    for leg in LEG_PLACES
    for joint, gear in (("haa", 6.0), ("hfe", 6.0), ("kfe", 9.0))
)
ROS_TRANSMISSIONS = "".join(
    f'<transmission name="{leg}_{joint}_t"><type>transmission_interface/SimpleTransmission</type>'
    f'<joint name="{leg}_{joint}"><hardwareInterface>EffortJointInterface</hardwareInterface></joint>'
    f'<actuator name="{leg}_{joint}_m"><mechanicalReduction>{gear}</mechanicalReduction></actuator></transmission>'
    for leg in LEG_PLACES
    for joint, gear in (("haa", 7.0), ("hfe", 7.0), ("kfe", 11.0))
)
WITHOUT_ROTORS = SYNTHETIC_ROBOT_FILE.replace("rotor_inertias: [1.0e-5, 1.0e-5, 1.0e-5]\n", "").replace(
    "gear_ratios: [10.0, 10.0, 10.0]\n", ""
)


def test_transmissions_come_from_the_urdf_where_it_declares_them(tmp_path):
    urdf = synthetic_urdf(transmissions=DRAKE_TRANSMISSIONS).replace(
        '<robot name="synthetic">', '<robot name="synthetic" xmlns:drake="http://drake.mit.edu">'
    )
    description = RobotDescription.from_robot(str(write_robot(tmp_path, urdf, WITHOUT_ROTORS)))
    np.testing.assert_allclose(description.gear_ratios, [6.0, 6.0, 9.0] * 4)
    np.testing.assert_allclose(description.reflected_inertias[:3], [2e-5 * 36, 2e-5 * 36, 2e-5 * 81])
    # the robot file's values replace the URDF's
    replaced = RobotDescription.from_robot(str(write_robot(tmp_path, urdf, name="replaced")))
    np.testing.assert_allclose(replaced.gear_ratios, 10.0)
    # a ROS transmission gives the gear ratio; the rotor inertia is then the file's to give
    ros = synthetic_urdf(transmissions=ROS_TRANSMISSIONS)
    rotors_only = WITHOUT_ROTORS + "rotor_inertias: [3.0e-5, 3.0e-5, 3.0e-5]\n"
    description = RobotDescription.from_robot(str(write_robot(tmp_path, ros, rotors_only, name="ros")))
    np.testing.assert_allclose(description.gear_ratios, [7.0, 7.0, 11.0] * 4)
    np.testing.assert_allclose(description.rotor_inertias, 3e-5)
    with pytest.raises(RobotFileError) as error:
        RobotDescription.from_robot(str(write_robot(tmp_path, ros, WITHOUT_ROTORS, name="norotor")))
    assert str(error.value) == (
        "robot norotor: rotor_inertias: the URDF declares no rotor inertia for 'fr_haa' (the FR abad); "
        "give rotor_inertias (abad, hip, knee) in the robot file"
    )
    with pytest.raises(
        RobotFileError, match=r"^robot nogear: gear_ratios: the URDF declares no gear ratio for 'fr_haa'"
    ):
        RobotDescription.from_robot(str(write_robot(tmp_path, None, rotors_only, name="nogear")))


def test_a_robot_file_without_actuators_has_them_from_the_urdfs_limits_and_says_so(tmp_path, caplog):
    robot = write_robot(tmp_path)
    with caplog.at_level("WARNING", logger="cheetah3.robot"):
        scenario = parse_scenario(f"robot: {robot}")
    actuators = scenario.actuators
    assert "robot synthetic: no actuators in its file; from the URDF's limits" in caplog.text
    # not the Cheetah 3's 27.2 N m, 65 V and 7.67:1
    assert actuators.gear_ratios == [10.0, 10.0, 10.0] and actuators.voltage == 24.0
    assert actuators.motor_torque_limit == pytest.approx(2.0)  # 20 N m over 10:1
    np.testing.assert_allclose(actuators.no_load_speeds(), 20.0)  # the URDF's velocity limit
    np.testing.assert_allclose(actuators.knee_speeds(), 12.0)  # full torque up to 60 % of it
    stall = delivered_torques(actuators, np.full(12, 100.0), np.zeros(12))
    np.testing.assert_allclose(stall, 20.0)  # the URDF's effort limit


def test_a_robot_file_without_actuators_nor_the_urdfs_limits_is_a_one_line_error(tmp_path):
    urdf = synthetic_urdf().replace('velocity="20"', 'velocity="0"')
    with pytest.raises(ScenarioError) as error:
        parse_scenario(f"robot: {write_robot(tmp_path, urdf)}")
    assert str(error.value) == (
        "<scenario>: robot synthetic: actuators: missing, and the URDF's velocity limits [0.0, 0.0, 0.0] cannot "
        "give them; give motor_torque_limit, torque_constant, resistance, voltage"
    )


@pytest.mark.parametrize(
    "actuators, message",
    [
        (
            "{motor_torque_limit: 2.0, torque_constant: 0.06, resistance: 0.4}",
            "robot synthetic: actuators.voltage: missing (give motor_torque_limit, torque_constant, resistance, "
            "voltage, or leave actuators out)",
        ),
        (
            "{gear_ratios: [7.67, 7.67, 8.85], motor_torque_limit: 2.0, torque_constant: 0.06, resistance: 0.4, "
            "voltage: 24}",
            "robot synthetic: actuators.gear_ratios: [7.67, 7.67, 8.85] are not the robot's gear ratios "
            "[10.0, 10.0, 10.0] (leave them out: the robot's are used)",
        ),
        (
            "{motor_torque_limit: 2.0, torque_constant: 0.06, resistance: -0.4, voltage: 24}",
            "robot synthetic: actuators.resistance: must be positive, got -0.4",
        ),
    ],
)
def test_actuators_given_in_part_are_a_one_line_error(tmp_path, actuators, message):
    robot = write_robot(tmp_path, robot_file=SYNTHETIC_ROBOT_FILE + f"actuators: {actuators}\n")
    with pytest.raises(ScenarioError) as error:
        parse_scenario(f"robot: {robot}")
    assert str(error.value) == f"<scenario>: {message}"


def test_a_robot_files_actuators_run_on_its_own_gear_ratios(tmp_path):
    given = "actuators: {motor_torque_limit: 2.0, torque_constant: 0.06, resistance: 0.4, voltage: 24}\n"
    scenario = parse_scenario(f"robot: {write_robot(tmp_path, robot_file=SYNTHETIC_ROBOT_FILE + given)}")
    assert scenario.actuators.gear_ratios == [10.0, 10.0, 10.0]
    assert (scenario.actuators.torque_constant, scenario.actuators.resistance) == (0.06, 0.4)


def test_a_materials_name_defined_twice_is_renamed_apart_in_the_canonical_copy(tmp_path):
    # example-robot-data's ... : `black` at the top, and again, 0.9 opaque, in a link's visual
    materials = '<material name="black"><color rgba="0 0 0 1"/></material>'
    urdf = synthetic_urdf(materials=materials)
    urdf = urdf.replace(
        '<link name="trunk">',
        '<link name="trunk"><visual><geometry><box size="0.5 0.2 0.1"/></geometry><material name="black"/></visual>',
    ).replace(
        '<link name="fr_hip">',
        '<link name="fr_hip"><visual><geometry><sphere radius="0.04"/></geometry>'
        '<material name="black"><color rgba="0 0 0 0.9"/></material></visual>',
    )
    (tmp_path / "raw.urdf").write_text(urdf)
    with pytest.raises(RuntimeError, match="Material 'black' was previously defined"):
        Parser(AddMultibodyPlantSceneGraph(DiagramBuilder(), 0.001)[0]).AddModels(str(tmp_path / "raw.urdf"))
    description = RobotDescription.from_robot(str(write_robot(tmp_path, urdf)))
    plant = MultibodyPlant(0.001)
    Parser(plant).AddModels(str(description.urdf_path))
    plant.Finalize()
    assert plant.num_actuators() == 12
    text = description.urdf_path.read_text()
    assert text.count('<material name="black">') == 1 and '<color rgba="0 0 0 1" />' in text
    assert text.count('<material name="black_2">') == 1 and '<color rgba="0 0 0 0.9" />' in text


@pytest.mark.parametrize(
    "urdf, message",
    [
        ("<robot><link", r"^robot synthetic: urdf: synthetic\.urdf is not valid XML \(unclosed token: line 1"),
        ("<sdf/>", r"^robot synthetic: urdf: synthetic\.urdf is not a URDF \(its root element is <sdf>"),
        (
            synthetic_urdf(shank_mass="heavy"),
            r"^robot synthetic: urdf: Drake cannot read the canonical copy of synthetic\.urdf: .*heavy",
        ),
    ],
)
def test_a_urdf_the_canonical_copy_cannot_handle_is_a_one_line_error(tmp_path, urdf, message):
    robot = write_robot(tmp_path, urdf)
    with pytest.raises(ScenarioError) as error:
        parse_scenario(f"robot: {robot}")
    assert re.search(message, str(error.value).removeprefix("<scenario>: ")) and "\n" not in str(error.value)


def test_a_relative_robot_path_is_taken_from_the_scenarios_folder(tmp_path, monkeypatch, caplog):
    project = tmp_path / "project"
    (project / "robots").mkdir(parents=True)
    (project / "scenarios").mkdir()
    robot = write_robot(project / "robots")
    scenario_file = project / "scenarios" / "trot.yaml"
    scenario_file.write_text("robot: ../robots/synthetic.yaml\n")
    monkeypatch.chdir(tmp_path)  # from here, neither ../robots/ nor robots/ holds the file
    scenario = load_scenario(scenario_file)
    assert scenario.robot == str(robot.resolve()) and scenario.robot_description().name == "synthetic"
    # a path that is not beside the scenario is taken from the working directory, with a warning
    scenario_file.write_text("robot: models/robots/go1.yaml\n")
    monkeypatch.chdir(REPOSITORY_ROOT)
    with caplog.at_level("WARNING", logger="cheetah3.robot"):
        assert load_scenario(scenario_file).robot_description().name == "go1"
    assert "robot: models/robots/go1.yaml is not beside the scenario" in caplog.text
    scenario_file.write_text("robot: robots/synthetic.yaml\n")
    with pytest.raises(
        ScenarioError, match=r"trot\.yaml: robot: no robot file robots/synthetic\.yaml beside the scenario"
    ):
        load_scenario(scenario_file)


def test_the_walkthroughs_hyq_is_read_from_its_urdf():
    # IIT's HyQ (examples/add_your_robot/hyq.yaml): its URDF defines `black` twice (Drake rejects it as it
    # is), turns its left and right ab/ad joints about -x and +x, and has its hip joints 8 cm below the body
    scenario = load_scenario(REPOSITORY_ROOT / "examples" / "add_your_robot" / "trot.yaml")
    hyq = scenario.robot_description()
    plant = MultibodyPlant(0.001)
    Parser(plant).AddModels(str(hyq.urdf_path))
    plant.Finalize()
    assert plant.num_actuators() == 12 and hyq.total_mass == pytest.approx(86.774, abs=1e-3)
    np.testing.assert_allclose(hyq.joint_axes, [[1, 0, 0], [0, -1, 0], [0, -1, 0]] * 4, atol=1e-9)
    np.testing.assert_allclose(hyq.hip_positions[:, 2], -0.08)
    assert hyq.foot_radius == 0.02175  # the URDF's foot sphere
    assert hyq.nominal_body_height == pytest.approx(0.08 + 0.02175 + 0.63 * (0.35 + 0.346))  # 0.540 m
    np.testing.assert_array_equal(hyq.knee_directions, [1.0, 1.0, -1.0, -1.0])  # from the knees' limits
    assert scenario.actuators.motor_torque_limit == pytest.approx(150.0)  # from the URDF's 150 N m, 1:1
    np.testing.assert_allclose(scenario.actuators.no_load_speeds(), 12.0)  # and its 12 rad/s


@pytest.mark.parametrize(
    "field, message",
    [
        ("nominal_body_height: true", "nominal_body_height: must be a number, got True"),
        ("nominal_body_height: .inf", "nominal_body_height: must be a finite number, got inf"),
        ("nominal_body_height: 3", "nominal_body_height: must lie in (0.05, 2) m, got 3"),
        ("foot_radius: true", "foot_radius: must be a number, got True"),
        ("body_size: [true, 0.2, 0.1]", "body_size: needs 3 numbers, got [True, 0.2, 0.1]"),
        ("effort_limits: [20, 20, false]", "effort_limits: needs 3 numbers, got [20, 20, False]"),
        ("joint_limits: [[true, 2.0], null, null]", "joint_limits: needs 3 [lower, upper] pairs or nulls"),
        ("joint_limits: [['a', 'b'], null, null]", "joint_limits: needs 3 [lower, upper] pairs or nulls"),
        ("mpc_steps_per_segment: true", "mpc_steps_per_segment: must be an integer, got True"),
        ("mpc_steps_per_segment: 5", "mpc_steps_per_segment: must lie in [1, 4], got 5"),
        ("gear_ratios: [10, 0, 10]", "gear_ratios: each value must be positive, got 0"),
        ("knees_forward: [HR, XX]", "knees_forward: each value must be one of FR, FL, HR, HL, got 'XX'"),
        ("legs: {FR: fr}", "legs: needs exactly the keys FR, FL, HR, HL"),
        ("canonical: 'yes'", "canonical: must be true or false, got 'yes'"),
        ("body_link: 3", "body_link: must be a string, got 3"),
    ],
)
def test_a_bool_or_other_non_number_where_a_robot_file_needs_a_number_is_a_one_line_error(tmp_path, field, message):
    # YAML's true is the bool True, which Python also counts as the number 1
    robot = write_robot(tmp_path, robot_file=SYNTHETIC_ROBOT_FILE.replace("foot_radius: 0.02\n", "") + field + "\n")
    with pytest.raises(RobotFileError) as error:
        load_robot_file(str(robot))
    assert str(error.value).startswith(f"robot synthetic: {message}") and "\n" not in str(error.value)


@pytest.mark.parametrize(
    "field, message",
    [
        ("controller: {mpc: {force_weight: true}}", "controller.mpc.force_weight: must be a number, got True"),
        ("controller: {mpc: {horizon: '10'}}", "controller.mpc.horizon: must be a number, got '10'"),
        (
            "actuators: {motor_torque_limit: true, torque_constant: 0.06, resistance: 0.4, voltage: 24}",
            "actuators.motor_torque_limit: must be a number, got True",
        ),
    ],
)
def test_a_bool_in_a_robot_files_controller_or_actuators_is_a_one_line_error(tmp_path, field, message):
    robot = write_robot(tmp_path, robot_file=SYNTHETIC_ROBOT_FILE + field + "\n")
    with pytest.raises(ScenarioError) as error:
        parse_scenario(f"robot: {robot}")
    assert str(error.value) == f"<scenario>: robot synthetic: {message}"
