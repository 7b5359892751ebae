"""Footstep heuristic (eq. 33), and the core's swing trajectory, swing
(eq. 1-3) and stance (eq. 4) laws, foot by foot."""

import numpy as np

from cheetah3 import _core
from cheetah3.controller_config import SwingConfig
from cheetah3.legs.footstep_planner import footstep_targets
from cheetah3.robot.robot_state import rotation_z

HIPS = np.array([[0.3, -0.173, 0.0], [0.3, 0.173, 0.0], [-0.3, -0.173, 0.0], [-0.3, 0.173, 0.0]])


def swing_trajectory(
    start, target, height, phase, duration, horizontal_fraction=1.0, ramp_fraction=SwingConfig.horizontal_ramp_fraction
):
    """(positions, velocities, accelerations), each (n, 3), of n swing feet
    (`height`, `phase`, `duration` and `horizontal_fraction` one or n values)."""
    n = len(start)
    scalars = (height, phase, duration, horizontal_fraction)
    columns = [np.broadcast_to(np.asarray(value, dtype=float), (n,)) for value in scalars]
    references = [
        _core.swing_trajectory(start[i], target[i], *(float(column[i]) for column in columns), ramp_fraction)
        for i in range(n)
    ]
    return tuple(np.array([getattr(r, part) for r in references]) for part in ("position", "velocity", "acceleration"))


def swing_leg_torques(legs, position, velocity, acceleration, natural_frequency, damping_ratio):
    """(4, 3): eq. 1-3 of each leg, its references rows of (4, 3)."""
    swing = _core.SwingConfig()
    swing.natural_frequency = np.asarray(natural_frequency, dtype=float)
    swing.damping_ratio = damping_ratio
    return np.array(
        [_core.swing_leg_torques(legs, leg, position[leg], velocity[leg], acceleration[leg], swing) for leg in range(4)]
    )


def stance_leg_torques(legs, rotation, forces, planted=None, foot_damping=0.0):
    """(4, 3): eq. 4 of each leg with the foot damping (towards rest
    relative to the body with no planted velocities)."""
    planted = np.zeros((4, 3)) if planted is None else planted
    return np.array(
        [_core.stance_leg_torques(legs, leg, rotation, forces[leg], planted[leg], foot_damping) for leg in range(4)]
    )


def _targets(velocity, command, yaw_rate=0.0, yaw=0.0, time_to_touchdown=0.1, gain=0.03):
    return footstep_targets(
        np.array([1.0, 2.0, 0.45]),
        yaw,
        np.array([*velocity, 0.0]),
        np.array(command),
        yaw_rate,
        HIPS,
        np.full(4, time_to_touchdown),
        np.full(4, 0.165),
        gain,
        0.3,
    )


def test_footstep_below_the_hip_at_rest():
    targets = _targets([0, 0], [0, 0], time_to_touchdown=0.0)
    np.testing.assert_allclose(targets[:, :2], HIPS[:, :2] + [1.0, 2.0])
    np.testing.assert_allclose(targets[:, 2], 0.0)


def test_footstep_raibert_and_velocity_terms():
    # moving at 1 m/s as commanded: hip travels 0.1 s, then v dt/2
    targets = _targets([1.0, 0.0], [1.0, 0.0])
    np.testing.assert_allclose(targets[:, 0] - (HIPS[:, 0] + 1.0), 1.0 * 0.1 + 1.0 * 0.165 / 2)
    # too slow by 0.5 m/s: step 0.03 * 0.5 m shorter than the symmetric point
    slow = _targets([0.5, 0.0], [1.0, 0.0])
    np.testing.assert_allclose(slow[:, 0] - (HIPS[:, 0] + 1.0), 1.0 * 0.1 + 0.5 * 0.165 / 2 - 0.03 * 0.5)


def test_footstep_turns_with_the_body():
    targets = _targets([0, 0], [0, 0], yaw_rate=1.0, yaw=0.3, time_to_touchdown=0.2, gain=0.0)
    expected_hips = (rotation_z(0.5)[:2, :2] @ HIPS[:, :2].T).T
    tangential = 1.0 * np.stack([-expected_hips[:, 1], expected_hips[:, 0]], axis=1) * 0.165 / 2
    np.testing.assert_allclose(targets[:, :2], expected_hips + [1.0, 2.0] + tangential, atol=1e-12)


def test_swing_trajectory_ends_apex_and_derivatives():
    start = np.array([[0.0, 0.0, 0.02]] * 4)
    target = np.array([[0.2, -0.1, 0.02]] * 4)
    duration = np.full(4, 0.2)
    p0, v0, _ = swing_trajectory(start, target, 0.1, np.zeros(4), duration)
    p1, v1, _ = swing_trajectory(start, target, 0.1, np.ones(4), duration)
    mid, _, _ = swing_trajectory(start, target, 0.1, np.full(4, 0.5), duration)
    np.testing.assert_allclose(p0, start)
    np.testing.assert_allclose(p1, target)
    np.testing.assert_allclose(v0, 0.0, atol=1e-12)
    np.testing.assert_allclose(v1, 0.0, atol=1e-12)
    np.testing.assert_allclose(mid[:, 2], 0.12)
    np.testing.assert_allclose(mid[:, :2], (start + target)[:, :2] / 2)
    # velocity and acceleration are the time derivatives of the position
    for phase in (0.2, 0.4, 0.7):
        h = 1e-6
        ahead, v_ahead, _ = swing_trajectory(start, target, 0.1, np.full(4, phase + h / 0.2), duration)
        behind, v_behind, _ = swing_trajectory(start, target, 0.1, np.full(4, phase - h / 0.2), duration)
        _, v, a = swing_trajectory(start, target, 0.1, np.full(4, phase), duration)
        np.testing.assert_allclose(v, (ahead - behind) / (2 * h), rtol=1e-5, atol=1e-8)
        np.testing.assert_allclose(a, (v_ahead - v_behind) / (2 * h), rtol=1e-4, atol=1e-5)


def _rotation(axis_angle):
    """The rotation of a rotation vector (Rodrigues)."""
    angle = np.linalg.norm(axis_angle)
    k = np.asarray(axis_angle) / angle
    K = np.array([[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]])
    return np.eye(3) + np.sin(angle) * K + (1.0 - np.cos(angle)) * K @ K


def test_a_swing_reference_in_the_body_frame_is_the_turning_body_s_view():
    """A galloping body's view of a swing foot's world reference: relative
    to it, in its axes, and their time derivatives, while it moves at 6 m/s
    and pitches at 4 rad/s (the Coriolis and centripetal accelerations of
    its turning axes: here tens of m/s^2)."""
    start, target = np.array([-0.9, 0.17, 0.02]), np.array([0.7, 0.17, 0.02])
    velocity, omega = np.array([6.0, 0.0, 0.3]), np.array([0.5, 4.0, -0.3])
    rotation0 = _rotation([0.05, 0.2, 0.1])

    def seen(t):
        world = _core.swing_trajectory(start, target, 0.1, 0.4 + t / 0.19, 0.19, 0.9, 0.25)
        # the body turns at a constant omega (world): R(t) = exp(omega t) R0
        rotation = _rotation(omega * t) @ rotation0 if t else rotation0
        return _core.in_body_frame(world, velocity * t, rotation, velocity, omega)

    h = 1e-5
    now, ahead, behind = seen(0.0), seen(h), seen(-h)
    world = _core.swing_trajectory(start, target, 0.1, 0.4, 0.19, 0.9, 0.25)
    np.testing.assert_allclose(now.position, rotation0.T @ world.position, atol=1e-12)
    np.testing.assert_allclose(now.velocity, (ahead.position - behind.position) / (2 * h), rtol=1e-6, atol=1e-7)
    np.testing.assert_allclose(now.acceleration, (ahead.velocity - behind.velocity) / (2 * h), rtol=1e-5, atol=1e-4)
    # which the world reference's acceleration alone misses by tens of m/s^2
    assert np.linalg.norm(now.acceleration - rotation0.T @ world.acceleration) > 20.0


def test_swing_trajectory_covers_its_horizontal_travel_first():
    start = np.array([[0.0, 0.0, 0.02]] * 4)
    target = np.array([[0.3, 0.1, 0.02]] * 4)
    duration = np.full(4, 0.2)
    # by three quarters of the swing the foot is over its foothold, at rest
    # horizontally, and still coming down
    p, v, a = swing_trajectory(start, target, 0.1, np.full(4, 0.8), duration, horizontal_fraction=0.75)
    np.testing.assert_allclose(p[:, :2], target[:, :2], atol=1e-12)
    np.testing.assert_allclose(v[:, :2], 0.0, atol=1e-12)
    np.testing.assert_allclose(a[:, :2], 0.0, atol=1e-12)
    assert np.all(p[:, 2] > 0.05) and np.all(v[:, 2] < -0.5)
    # halfway through its horizontal travel at 3/8 of the swing, at its peak
    # speed travel / ((1 - ramp) 0.75 duration), reached after a quarter of it
    travel = np.hypot(0.3, 0.1)
    for phase in (0.375, 0.25, 0.5):
        p, v, a = swing_trajectory(start, target, 0.1, np.full(4, phase), duration, horizontal_fraction=0.75)
        np.testing.assert_allclose(np.linalg.norm(v[:, :2], axis=1), travel / (0.75 * 0.15), rtol=1e-9)
        np.testing.assert_allclose(a[:, :2], 0.0, atol=1e-12)
    np.testing.assert_allclose(
        swing_trajectory(start, target, 0.1, np.full(4, 0.375), duration, 0.75)[0][:, :2],
        (start + target)[:, :2] / 2,
        atol=1e-12,
    )
    # while it speeds up, a constant acceleration of travel / (r (1 - r) T^2)
    _, _, a = swing_trajectory(start, target, 0.1, np.full(4, 0.1), duration, horizontal_fraction=0.75)
    np.testing.assert_allclose(np.linalg.norm(a[:, :2], axis=1), travel / (0.25 * 0.75 * 0.15**2), rtol=1e-9)
    # velocity and acceleration are the time derivatives of the position
    for phase in (0.1, 0.3, 0.6, 0.9):
        h = 1e-6
        ahead, v_ahead, _ = swing_trajectory(start, target, 0.1, np.full(4, phase + h / 0.2), duration, 0.75)
        behind, v_behind, _ = swing_trajectory(start, target, 0.1, np.full(4, phase - h / 0.2), duration, 0.75)
        _, v, a = swing_trajectory(start, target, 0.1, np.full(4, phase), duration, 0.75)
        np.testing.assert_allclose(v, (ahead - behind) / (2 * h), rtol=1e-5, atol=1e-8)
        np.testing.assert_allclose(a, (v_ahead - v_behind) / (2 * h), rtol=1e-4, atol=1e-5)


def test_swing_trajectory_ramp_fraction_sets_its_peak_speed():
    phases = np.linspace(0.0, 1.0, 2001)  # one foot per phase
    start = np.tile([0.0, 0.0, 0.02], (len(phases), 1))
    target = np.tile([0.4, 0.0, 0.02], (len(phases), 1))
    duration = np.full(len(phases), 0.2)
    peaks = [
        np.max(np.abs(swing_trajectory(start, target, 0.1, phases, duration, 1.0, ramp)[1][:, 0]))
        for ramp in (0.1, 0.25, 0.5)
    ]
    # travel / ((1 - r) T): 2.22, 2.67 and 4 m/s; a cubic blend peaks at 3 m/s
    np.testing.assert_allclose(peaks, [0.4 / (0.9 * 0.2), 0.4 / (0.75 * 0.2), 0.4 / (0.5 * 0.2)], rtol=1e-3)


def test_swing_gains_scale_with_apparent_mass(kinematics, description):
    # eq. 3: an error dp along each axis pushes with J^T (omega^2 Lambda_ii dp),
    # a velocity error dv damps with J^T (2 zeta omega Lambda_ii dv)
    legs = kinematics.evaluate(description.standing_joint_positions(0.45), np.zeros(12))
    lambdas = np.diagonal(legs.operational_space_inertias, axis1=1, axis2=2)
    zero = np.zeros((4, 3))
    on_target = swing_leg_torques(legs, legs.foot_positions, zero, zero, [30.0, 30.0, 30.0], 0.8)
    error = np.array([0.01, -0.02, 0.03])
    pushed = swing_leg_torques(legs, legs.foot_positions + error, zero, zero, [30.0, 30.0, 30.0], 0.8)
    damped = swing_leg_torques(legs, legs.foot_positions, zero + error, zero, [30.0, 30.0, 30.0], 0.8)
    np.testing.assert_allclose(
        pushed - on_target, np.einsum("lji,lj->li", legs.jacobians, 900.0 * lambdas * error), rtol=1e-9
    )
    np.testing.assert_allclose(
        damped - on_target, np.einsum("lji,lj->li", legs.jacobians, 2 * 0.8 * 30.0 * lambdas * error), rtol=1e-9
    )


def test_swing_torque_on_target_is_the_feedforward(kinematics, description, rng):
    q = description.standing_joint_positions(0.45)
    qd = rng.normal(0, 1, 12)
    legs = kinematics.evaluate(q, qd)
    acceleration = rng.normal(0, 2, (4, 3))
    torque = swing_leg_torques(legs, legs.foot_positions, legs.foot_velocities, acceleration, np.full(3, 30.0), 0.8)
    for leg in range(4):
        J, Lambda = legs.jacobians[leg], legs.operational_space_inertias[leg]
        expected = J.T @ Lambda @ (acceleration[leg] - legs.bias_accelerations[leg]) + legs.coriolis_gravity[leg]
        np.testing.assert_allclose(torque[leg], expected, rtol=1e-10)  # eq. 2
    pushed = swing_leg_torques(
        legs, legs.foot_positions + [0, 0, 0.01], legs.foot_velocities, acceleration, np.full(3, 30.0), 0.8
    )
    kp = 900.0 * np.diagonal(legs.operational_space_inertias, axis1=1, axis2=2)
    np.testing.assert_allclose(
        pushed - torque, np.einsum("lji,lj->li", legs.jacobians, kp * [0, 0, 0.01]), rtol=1e-9, atol=1e-12
    )


def test_stance_torques_against_finite_difference_jacobian(kinematics, description, rng):
    q = description.standing_joint_positions(0.45) + rng.uniform(-0.2, 0.2, 12)
    legs = kinematics.evaluate(q, np.zeros(12))
    rotation = rotation_z(0.4) @ np.array([[1, 0, 0], [0, np.cos(0.1), -np.sin(0.1)], [0, np.sin(0.1), np.cos(0.1)]])
    forces = rng.normal(0, 30, (4, 3)) + [0, 0, 100]
    torques = stance_leg_torques(legs, rotation, forces)
    step = 1e-6
    for leg in range(4):
        jacobian = np.empty((3, 3))
        for joint in range(3):
            dq = np.zeros(12)
            dq[3 * leg + joint] = step
            jacobian[:, joint] = (kinematics.foot_positions(q + dq) - kinematics.foot_positions(q - dq))[leg] / (
                2 * step
            )
        # virtual work: the foot pushes the ground with -f, in body coordinates
        expected = legs.coriolis_gravity[leg] + jacobian.T @ (rotation.T @ -forces[leg])
        np.testing.assert_allclose(torques[leg], expected, rtol=1e-6, atol=1e-6)


def test_stance_controller_damps_feet_towards_standing_still(kinematics, description):
    q = description.standing_joint_positions(0.45)
    qd = np.tile([0.0, 0.5, -0.5], 4)
    legs = kinematics.evaluate(q, qd)
    forces = np.tile([0.0, 0.0, 116.0], (4, 1))
    plain = stance_leg_torques(legs, np.eye(3), forces)

    def damped(planted=None):
        return stance_leg_torques(legs, np.eye(3), forces, planted, foot_damping=40.0)

    # feet moving as feet standing on the ground do feel nothing
    np.testing.assert_allclose(damped(legs.foot_velocities), plain, atol=1e-12)
    # a foot that moves otherwise (slips, or is in the air) is held back
    planted = legs.foot_velocities + [0.0, 0.0, 0.5]
    expected = 40.0 * np.einsum("lji,lj->li", legs.jacobians, np.tile([0.0, 0.0, 0.5], (4, 1)))
    np.testing.assert_allclose(damped(planted) - plain, expected, atol=1e-12)
    assert np.max(np.abs(expected)) > 1.0
    # with no planted velocities, towards rest relative to the body
    rest = -40.0 * np.einsum("lji,lj->li", legs.jacobians, legs.foot_velocities)
    np.testing.assert_allclose(damped() - plain, rest, atol=1e-12)
