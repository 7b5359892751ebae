"""Contact detection: the fused probability on synthetic schedule, height and
force signals (on time, early, late), the force implied by the torques, the
ground plane, and the core's contact detector's decisions."""

import numpy as np
import pytest

from cheetah3 import _core
from cheetah3.controller_config import ControllerConfig
from cheetah3.core_structs import core_struct
from cheetah3.estimation.contact_detection import plane_height
from cheetah3.estimation.estimation_config import ContactDetectionConfig
from cheetah3.robot.leg_kinematics import LegKinematics
from cheetah3.robot.robot_description import GRAVITY
from cheetah3.robot.robot_state import JOINT_POSITIONS, JOINT_VELOCITIES, RobotState
from tests.conftest import standing_state

# early touchdowns on, and counted even at the ground plane's height (the
# synthetic feet stand on level ground)
CONFIG = ContactDetectionConfig(early_touchdown=True, early_min_height=-1.0)


def _fused(scheduled, phase, height, force):
    return _core.fuse_probabilities(
        _core.phase_probability(bool(scheduled), phase, CONFIG.phase_sigma),
        _core.height_probability(height, CONFIG.height_offset, CONFIG.height_sigma),
        _core.force_probability(force, CONFIG.force_threshold, CONFIG.force_sigma),
    )


def test_the_schedule_alone_is_uncertain_at_the_ends_of_each_phase():
    stance = [_core.phase_probability(True, phase, 0.1) for phase in (0.0, 0.5, 1.0)]
    swing = [_core.phase_probability(False, phase, 0.1) for phase in (0.0, 0.5, 1.0)]
    np.testing.assert_allclose(stance, [0.75, 1.0, 0.75], atol=1e-6)
    np.testing.assert_allclose(swing, [0.25, 0.0, 0.25], atol=1e-6)


@pytest.mark.parametrize(
    "case, scheduled, phase, height, force, down",
    [
        ("on time, mid-stance", 1, 0.5, 0.0, 250.0, True),
        ("on time, mid-swing", 0, 0.5, 0.12, 0.0, False),
        ("early: on a stair it did not expect", 0, 0.8, 0.10, 120.0, True),
        ("early: the force alone is not enough mid-swing", 0, 0.3, 0.10, 60.0, False),
        ("late: stance began, the foot is still in the air", 1, 0.1, 0.04, 0.0, False),
        ("late: lower than the plane, but no force yet", 1, 0.2, -0.05, 5.0, False),
        ("late foot lands", 1, 0.25, -0.05, 90.0, True),
    ],
)
def test_fused_probability_on_synthetic_signals(case, scheduled, phase, height, force, down):
    assert (_fused(scheduled, phase, height, force) > 0.5) == down, case


def test_ground_forces_invert_eq_4(kinematics, description, rng):
    q, qd = description.standing_joint_positions(0.45), np.zeros(12)
    robot = RobotState.from_vector(standing_state(description))
    rotation, gravity = robot.rotation, robot.gravity_in_body
    legs = kinematics.evaluate(q, qd, gravity)
    forces = rng.normal(0.0, 50.0, (4, 3)) + [0.0, 0.0, 120.0]
    torques = legs.coriolis_gravity - np.einsum("lji,lj->li", legs.jacobians, forces @ rotation)
    estimated = _core.ground_forces(legs, rotation, torques.ravel(), np.zeros(12))
    np.testing.assert_allclose(estimated, forces, atol=1e-6)
    # a swinging leg accelerating its foot upwards needs torque that is no ground force
    accelerations = np.linalg.solve(legs.jacobians, np.tile([0.0, 0.0, 30.0], (4, 1))[:, :, None])[:, :, 0]
    swing = legs.coriolis_gravity + np.einsum(
        "lji,lj->li", legs.jacobians, np.einsum("lij,lj->li", legs.operational_space_inertias, [[0, 0, 30.0]] * 4)
    )
    estimated = _core.ground_forces(legs, rotation, swing.ravel(), accelerations.ravel())
    np.testing.assert_allclose(estimated, 0.0, atol=1e-3)


def test_ground_plane_through_footholds_on_stairs():
    # four feet on a staircase rising 0.16 m per 0.3 m tread
    feet = np.array([[1.45, -0.17, 0.32], [1.75, 0.17, 0.48], [0.85, -0.17, 0.0], [1.15, 0.17, 0.16]])
    plane = _core.fit_ground_plane(feet)
    assert plane[1] == pytest.approx(0.16 / 0.3, rel=0.1)
    assert abs(plane[2]) < 0.05
    np.testing.assert_allclose(plane_height(plane, feet[:, 0], feet[:, 1]), feet[:, 2], atol=0.04)
    level = _core.fit_ground_plane(np.array([[0.3, 0.0, 0.1], [-0.3, 0.0, 0.1], [0.3, 0.2, 0.1], [0.0, 0.1, 0.1]]))
    np.testing.assert_allclose(level, [0.1, 0.0, 0.0], atol=1e-9)


def test_ground_forces_of_a_straight_leg_stay_finite(kinematics, description):
    # a straight leg (knee at 0) has a singular Jacobian: the pseudo-inverse
    # branch gives the force along the directions the leg can push in
    q = description.standing_joint_positions(0.45)
    q[2] = 0.0  # the first leg's knee
    level = np.array([0.0, 0.0, -9.81])
    legs = kinematics.evaluate(q, np.zeros(12), level)
    assert abs(np.linalg.det(legs.jacobians[0])) < _core.SINGULAR_DETERMINANT
    rotation = np.eye(3)
    forces = np.array([[0.0, 0.0, 150.0]] * 4)
    torques = legs.coriolis_gravity - np.einsum("lji,lj->li", legs.jacobians, forces)
    estimated = _core.ground_forces(legs, rotation, torques.ravel(), np.zeros(12))
    assert np.all(np.isfinite(estimated))
    np.testing.assert_allclose(estimated[1:], forces[1:], atol=1e-6)  # the bent legs, exactly
    # the straight leg's joint torques are reproduced by the estimate
    np.testing.assert_allclose(legs.jacobians[0].T @ estimated[0], legs.jacobians[0].T @ forces[0], atol=1e-6)


def test_ground_plane_fit_is_the_ridge_least_squares_solution(rng):
    points = rng.normal(0.0, 0.3, (4, 3))
    center = points[:, :2].mean(axis=0)
    design = np.column_stack([np.ones(4), points[:, :2] - center])
    prior = np.diag([0.0, *_core.SLOPE_PRIORS])
    local = np.linalg.solve(design.T @ design + prior, design.T @ points[:, 2])
    expected = [local[0] - local[1] * center[0] - local[2] * center[1], local[1], local[2]]
    np.testing.assert_allclose(_core.fit_ground_plane(points), expected, atol=1e-12)


class _Detector:
    """The core's detector on fixed inputs, one tick per `update()`: its
    decisions, probabilities, surprises (detected - scheduled) and plane."""

    def __init__(self, description, config, robot_state, scheduled, phase, torques):
        self.core = _core.ContactDetector(
            LegKinematics(description).core, core_struct(config), description.foot_radius, 0.001, GRAVITY
        )
        self.state = _core.ContactDetectorState()
        self.robot_state = robot_state
        self.scheduled = np.asarray(scheduled, dtype=float)
        self.phase = np.asarray(phase, dtype=float)
        self.torques = torques

    def update(self):
        self.core.update(self.robot_state, self.scheduled, self.phase, np.full(4, 0.165), self.torques, self.state)

    @property
    def contact(self):
        return self.state.contact

    @property
    def probability(self):
        return self.state.probability

    @property
    def surprise(self):
        return self.contact - (self.scheduled > 0.5)

    @property
    def plane(self):
        return self.state.plane


def _detector(description, schedule_contact, phase, torques, state=None, config=CONFIG):
    return _Detector(
        description, config, standing_state(description) if state is None else state, schedule_contact, phase, torques
    )


def test_detector_finds_an_early_and_a_late_foot(description, kinematics):
    legs = kinematics.evaluate(description.standing_joint_positions(0.45), np.zeros(12))
    # every foot stands on the ground; FL pushes with 120 N, the others carry the body
    weight = np.array([[0, 0, 150.0], [0, 0, 120.0], [0, 0, 150.0], [0, 0, 0.0]])
    torques = (legs.coriolis_gravity - np.einsum("lji,lj->li", legs.jacobians, weight)).ravel()
    # the schedule: FR in stance, FL late in its swing (it has landed early),
    # HR in stance, HL in stance but carrying nothing: its foot is up (lifted 5 cm)
    state = standing_state(description)
    detector = _detector(description, [1, 0, 1, 1], [0.5, 0.8, 0.5, 0.3], torques, state)
    detector.update()
    assert list(detector.contact[:3]) == [1, 1, 1]
    assert detector.probability[1] > 0.5 and detector.probability[3] < detector.probability[0]
    # a surprise for the MPC: FL is down early (it joins the stance of the first step)
    assert detector.surprise[1] == 1.0
    np.testing.assert_allclose(detector.plane, 0.0, atol=1e-3)
    # by default a foot landing early at the ground plane's height stays on schedule, and
    # with early touchdowns off altogether so does any swing foot
    for config in (ContactDetectionConfig(early_touchdown=True), ContactDetectionConfig()):
        detector = _detector(description, [1, 0, 1, 1], [0.5, 0.8, 0.5, 0.3], torques, state, config)
        detector.update()
        assert detector.contact[1] == 0.0


def test_detector_holds_a_late_foot_up_until_it_has_searched_far_enough(description, kinematics):
    legs = kinematics.evaluate(description.standing_joint_positions(0.45), np.zeros(12))
    torques = legs.coriolis_gravity.ravel()  # no foot pushes: all in the air as far as force goes
    # standing first (the ground plane at z = 0), then a flight phase 6 cm up
    detector = _detector(description, [1, 1, 1, 1], [0.5] * 4, torques)
    detector.update()
    state = standing_state(description)
    state[6] += 0.06
    detector.robot_state = state
    detector.scheduled = np.zeros(4)
    detector.update()
    # stance begins with every foot still 6 cm above the ground: all late
    detector.scheduled = np.ones(4)
    detector.phase = np.full(4, 0.02)
    detector.update()
    detector.update()
    assert list(detector.contact) == [0, 0, 0, 0]
    assert list(detector.surprise) == [-1, -1, -1, -1]
    # a late foot is put down once it has gone max_extension below its foothold
    overdue = CONFIG.max_extension / CONFIG.late_touchdown_speed / 0.165 + 0.01
    detector.phase = np.full(4, overdue)
    detector.update()
    assert list(detector.contact) == [1, 1, 1, 1]


def _standing_torques(legs, loads):
    """Joint torques with which each foot pushes down with its load (N)."""
    forces = np.zeros((4, 3))
    forces[:, 2] = loads
    return (legs.coriolis_gravity - np.einsum("lji,lj->li", legs.jacobians, forces)).ravel()


def _raise_front_right_foot(description, state, lift):
    """The state with FR's foot `lift` (m) higher under its hip."""
    raised = state.copy()
    raised[JOINT_POSITIONS][:3] = description.standing_joint_positions(0.45 - lift)[:3]
    return raised


@pytest.mark.parametrize("early_liftoff", [True, False])
def test_detector_lifts_a_stance_foot_that_left_the_ground_early(description, kinematics, early_liftoff):
    config = ContactDetectionConfig(early_liftoff=early_liftoff)
    legs = kinematics.evaluate(description.standing_joint_positions(0.45), np.zeros(12))
    detector = _detector(description, [1] * 4, [0.5] * 4, _standing_torques(legs, 105.0), config=config)
    detector.update()
    assert list(detector.contact) == [1, 1, 1, 1]
    # mid-stance FR's foot is 6 cm up with nothing under it: its leg ran out of reach
    detector.robot_state = _raise_front_right_foot(description, standing_state(description), 0.06)
    detector.torques = _standing_torques(legs, [0.0, 140.0, 140.0, 140.0])
    detector.update()
    assert list(detector.contact) == ([0, 1, 1, 1] if early_liftoff else [1, 1, 1, 1])
    if early_liftoff:
        # late as far as the MPC goes: no force planned for it in the first step
        assert detector.surprise[0] == -1.0
    # the foot in the air does not drag the ground plane up with it
    np.testing.assert_allclose(detector.plane, 0.0, atol=2e-3)


def test_ground_plane_moves_only_under_feet_that_stand_still(description, kinematics):
    legs = kinematics.evaluate(description.standing_joint_positions(0.45), np.zeros(12))
    torques = _standing_torques(legs, 105.0)
    detector = _detector(description, [1] * 4, [0.5] * 4, torques)
    detector.update()
    # FR's foot, loaded, is 5 cm higher but still moving (1.6 rad/s at the knee: about 0.5 m/s)
    state = _raise_front_right_foot(description, standing_state(description), 0.05)
    state[JOINT_VELOCITIES][2] = 1.6
    detector.robot_state = state
    detector.update()
    assert detector.contact[0] == 1.0
    np.testing.assert_allclose(detector.plane, 0.0, atol=2e-3)
    # once it stands still there, the ground under it is higher
    state[JOINT_VELOCITIES] = 0.0
    detector.update()
    assert detector.plane[0] > 0.01


def test_disabled_detection_passes_the_schedule_through(description):
    config = ControllerConfig().contact_detection
    config.enabled = False
    detector = _detector(description, [1, 0, 0, 1], [0.5] * 4, np.zeros(12), config=config)
    detector.update()
    assert list(detector.contact) == [1, 0, 0, 1]
