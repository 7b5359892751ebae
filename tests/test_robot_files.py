"""Robot files (models/robots/): every robot loads from its URDF and its
file, in this code base's conventions, with one-line errors for bad files;
the controller and the gaits are scaled to each robot from the Cheetah 3's."""

import numpy as np
import pytest
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import MultibodyPlant

from cheetah3.controller_config import ControllerConfig
from cheetah3.controller_scaling import RobotScale, scaled_controller_config, scaled_gait
from cheetah3.gait.gait_table import GAITS
from cheetah3.robot.canonical_urdf import canonical_urdf
from cheetah3.robot.leg_kinematics import LegKinematics
from cheetah3.robot.robot_description import JOINT_NAMES, RobotDescription
from cheetah3.robot.robot_file import RobotFileError, load_robot_file, robot_names
from diagrams.scenario import ScenarioError, parse_scenario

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
    assert trot.segments == 20 and trot.mpc_dt == pytest.approx(0.013)  # 33 ms x 0.8 / 2, to the ms
    assert trot.period == pytest.approx(0.26) and trot.top_speed == pytest.approx(0.8 * GAITS["trot"].top_speed)


def test_a_go1_scenario_gets_the_scaled_configuration_and_its_own_overrides():
    scenario = parse_scenario("robot: go1\ncontroller: {swing: {swing_height: 0.05}}")
    description = scenario.robot_description()
    reference = RobotDescription.from_robot("cheetah3")
    assert scenario.controller.swing.swing_height == 0.05  # the scenario's own field wins
    ratio = description.total_mass / reference.total_mass
    assert scenario.controller.mpc.f_max == pytest.approx(666.0 * ratio, rel=1e-3)
    assert scenario.controller.mpc.horizon == 20  # the Go1 cuts each segment into two MPC steps
    assert scenario.gait_library()["trot"].mpc_dt == pytest.approx(0.013)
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
