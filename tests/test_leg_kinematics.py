"""Per-leg Jacobian, operational-space inertia, bias acceleration and
Coriolis + gravity torque against finite differences and first principles."""

import numpy as np
import pinocchio
import pytest

from cheetah3.robot.robot_description import JOINT_NAMES, build_leg_model


@pytest.fixture(scope="module")
def pinocchio_legs(description):
    model = build_leg_model(description.urdf_path)
    order = [model.joints[model.getJointId(name)].idx_q for name in JOINT_NAMES]
    return model, model.createData(), order


def _random_configuration(description, rng):
    q = description.standing_joint_positions(0.45) + rng.uniform(-0.3, 0.3, 12)
    return q, rng.uniform(-3, 3, 12)


def test_jacobian_matches_finite_differences(kinematics, description, rng):
    q, qd = _random_configuration(description, rng)
    legs = kinematics.evaluate(q, qd)
    step = 1e-6
    for j in range(12):
        dq = np.zeros(12)
        dq[j] = step
        column = (kinematics.foot_positions(q + dq) - kinematics.foot_positions(q - dq)) / (2 * step)
        leg, joint = divmod(j, 3)
        np.testing.assert_allclose(legs.jacobians[leg][:, joint], column[leg], atol=1e-7)
        others = [i for i in range(4) if i != leg]
        np.testing.assert_allclose(column[others], 0.0, atol=1e-9)
    np.testing.assert_allclose(legs.foot_velocities, np.einsum("lij,lj->li", legs.jacobians, qd.reshape(4, 3)))


def test_operational_space_inertia(kinematics, description, rng, pinocchio_legs):
    model, data, order = pinocchio_legs
    q, qd = _random_configuration(description, rng)
    legs = kinematics.evaluate(q, qd)
    q_pin = np.zeros(12)
    q_pin[order] = q
    mass = pinocchio.crba(model, data, q_pin)
    mass = np.triu(mass) + np.triu(mass, 1).T
    for leg in range(4):
        columns = order[3 * leg : 3 * leg + 3]
        block = mass[np.ix_(columns, columns)]
        J = legs.jacobians[leg]
        expected = np.linalg.inv(J @ np.linalg.solve(block, J.T))
        np.testing.assert_allclose(legs.operational_space_inertias[leg], expected, rtol=1e-5)
        # The reflected rotor inertia (armature) is on the diagonal.
        assert np.all(np.diag(block) > description.reflected_inertias[3 * leg : 3 * leg + 3])


def test_bias_acceleration_is_the_derivative_of_foot_velocity(kinematics, description, rng):
    q, qd = _random_configuration(description, rng)
    legs = kinematics.evaluate(q, qd)
    h = 1e-6
    ahead = kinematics.evaluate(q + h * qd, qd)
    behind = kinematics.evaluate(q - h * qd, qd)
    np.testing.assert_allclose(
        legs.bias_accelerations, (ahead.foot_velocities - behind.foot_velocities) / (2 * h), atol=1e-5
    )


def test_gravity_torque_is_the_gradient_of_potential_energy(kinematics, description, pinocchio_legs):
    model, data, order = pinocchio_legs
    q = description.standing_joint_positions(0.45) + 0.2
    legs = kinematics.evaluate(q, np.zeros(12))
    q_pin = np.zeros(12)
    q_pin[order] = q
    step = 1e-6
    model.gravity.linear = np.array([0.0, 0.0, -9.81])
    for j in range(12):
        dq = np.zeros(12)
        dq[order[j]] = step
        dV = (
            pinocchio.computePotentialEnergy(model, data, q_pin + dq)
            - pinocchio.computePotentialEnergy(model, data, q_pin - dq)
        ) / (2 * step)
        leg, joint = divmod(j, 3)
        assert legs.coriolis_gravity[leg, joint] == pytest.approx(dV, abs=1e-5)
    tilted = kinematics.evaluate(q, np.zeros(12), gravity_in_body=np.array([0.0, 9.81, 0.0]))
    assert np.max(np.abs(legs.coriolis_gravity - tilted.coriolis_gravity)) > 1.0


def test_foot_motion_matches_the_full_evaluation(kinematics, description, rng):
    q, qd = _random_configuration(description, rng)
    full = kinematics.evaluate(q, qd)
    light = kinematics.core.foot_motion(q, qd)
    np.testing.assert_allclose(light.foot_positions, full.foot_positions, atol=1e-12)
    np.testing.assert_allclose(light.foot_velocities, full.foot_velocities, atol=1e-10)
    np.testing.assert_allclose(light.foot_angular_velocities, full.foot_angular_velocities, atol=1e-10)
