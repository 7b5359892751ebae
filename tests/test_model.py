"""The model file: generated from the published parameters, and read the
same way by Drake and by Pinocchio."""

import importlib.util
import sys

import numpy as np
import pinocchio
import pytest
from pydrake.math import RigidTransform
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import MultibodyPlant

from cheetah3 import CHEETAH3_URDF, MODELS_DIR
from cheetah3.robot.robot_description import FOOT_FRAME_NAMES, JOINT_NAMES, RobotDescription


def _generator():
    spec = importlib.util.spec_from_file_location("generate_mit_urdf", MODELS_DIR / "generate_mit_urdf.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module
    spec.loader.exec_module(module)
    return module


@pytest.fixture(scope="module")
def drake_plant():
    plant = MultibodyPlant(0.0)
    (model,) = Parser(plant).AddModels(str(CHEETAH3_URDF))
    plant.Finalize()
    return plant, model


@pytest.mark.parametrize("name", ["cheetah3", "mini_cheetah"])
def test_committed_urdf_is_what_the_generator_writes(name):
    generator = _generator()
    robot = next(robot for robot in generator.ROBOTS if robot.name == name)
    assert (MODELS_DIR / f"{name}.urdf").read_text() == generator.urdf_text(robot)


def test_mini_cheetah_published_parameters():
    mini = RobotDescription.from_robot("mini_cheetah")
    assert mini.total_mass == pytest.approx(8.912, abs=1e-3)  # 3.3 + 4 x 1.238 + 12 x 0.055
    assert (mini.thigh_length, mini.shank_length) == pytest.approx((0.209, 0.195))
    np.testing.assert_allclose(mini.effort_limits[:3], [17.0, 17.0, 26.0])
    np.testing.assert_allclose(mini.gear_ratios[:3], [6.0, 6.0, 9.33])
    np.testing.assert_allclose(mini.reflected_inertias[:3], [2.268e-3, 2.268e-3, 5.484e-3], rtol=1e-3)
    np.testing.assert_allclose(mini.abad_positions[1], [0.19, 0.049, 0.0])


def test_published_parameters(description):
    assert description.body_mass == pytest.approx(26.6 + 4 * 0.49999)  # body + ab/ad rotors
    assert description.total_mass == pytest.approx(47.395, abs=1e-3)
    np.testing.assert_allclose(np.abs(description.abad_positions), [[0.30, 0.128, 0.0]] * 4)
    assert description.thigh_length == pytest.approx(0.342)
    assert description.shank_length == pytest.approx(0.345)
    np.testing.assert_allclose(description.effort_limits[:3], [27.2 * 7.66666666667] * 2 + [27.2 * 8.846], rtol=1e-5)
    np.testing.assert_allclose(description.reflected_inertias[:3], [0.0582, 0.0597, 0.0680], atol=2e-4)
    assert description.body_size == (0.6, 0.256, 0.2)


def test_leg_order_and_sides(description):
    # FR, FL, HR, HL: front legs at +x, right legs at -y.
    np.testing.assert_array_less(0, description.abad_positions[:2, 0])
    np.testing.assert_array_less(description.abad_positions[2:, 0], 0)
    np.testing.assert_array_less(description.abad_positions[[0, 2], 1], 0)
    np.testing.assert_array_less(0, description.abad_positions[[1, 3], 1])


def test_positive_hip_swings_the_foot_forward(kinematics, description):
    q = description.standing_joint_positions(0.45)
    forward = q.copy()
    forward[1::3] += 0.1
    assert np.all(kinematics.foot_positions(forward)[:, 0] > kinematics.foot_positions(q)[:, 0] + 0.03)


def test_drake_and_pinocchio_agree_on_mass_com_and_feet(drake_plant, description, rng):
    plant, model = drake_plant
    context = plant.CreateDefaultContext()
    free = pinocchio.buildModelFromUrdf(str(CHEETAH3_URDF), pinocchio.JointModelFreeFlyer())
    data = free.createData()
    assert plant.CalcTotalMass(context) == pytest.approx(sum(i.mass for i in free.inertias), rel=1e-12)
    for _ in range(5):
        q = rng.uniform(description.joint_lower_limits, description.joint_upper_limits)
        plant.SetFreeBodyPose(context, plant.GetBodyByName("body"), RigidTransform())
        for name, value in zip(JOINT_NAMES, q):
            plant.GetJointByName(name).set_angle(context, value)
        q_pin = pinocchio.neutral(free)
        for name, value in zip(JOINT_NAMES, q):
            q_pin[free.joints[free.getJointId(name)].idx_q] = value
        pinocchio.framesForwardKinematics(free, data, q_pin)
        com_pin = pinocchio.centerOfMass(free, data, q_pin)
        np.testing.assert_allclose(plant.CalcCenterOfMassPositionInWorld(context), com_pin, atol=1e-12)
        for name in FOOT_FRAME_NAMES:
            drake_foot = plant.GetBodyByName(name).EvalPoseInWorld(context).translation()
            np.testing.assert_allclose(drake_foot, data.oMf[free.getFrameId(name)].translation, atol=1e-12)


def test_standing_pose_puts_feet_below_hips(kinematics, description):
    for height in (0.35, 0.45, 0.55):
        feet = kinematics.foot_positions(description.standing_joint_positions(height))
        np.testing.assert_allclose(feet[:, :2], description.hip_positions[:, :2], atol=1e-12)
        np.testing.assert_allclose(feet[:, 2], -(height - description.foot_radius), atol=1e-12)
    with pytest.raises(ValueError, match="reach"):
        description.standing_joint_positions(0.8)
