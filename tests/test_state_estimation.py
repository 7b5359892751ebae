"""Simulated sensors, the position/velocity filter and the state estimator,
alone and in the closed loop."""

import numpy as np
import pytest

from cheetah3 import _core
from cheetah3.controller.leg_controller import initial_leg_state
from cheetah3.controller.state_estimator import StateEstimator
from cheetah3.core_structs import core_struct
from cheetah3.diagrams import SCENARIOS_DIR
from cheetah3.diagrams.runner import build_diagram, run_diagram, start_simulator
from cheetah3.diagrams.scenario import load_scenario
from cheetah3.estimation.estimation_config import FilterNoise
from cheetah3.robot.robot_state import RobotState
from cheetah3.signals import FilterStateVector
from cheetah3.world.simulated_sensors import ImuConfig
from tests.conftest import standing_state

FILTER_SIZE = FilterStateVector.size()


def _kalman_filter(dt):
    """The core's position and velocity filter, with the default noises."""
    return _core.PositionVelocityFilter(dt, core_struct(FilterNoise()))


def _initial(position, feet, velocity=(0.0, 0.0, 0.0)):
    """The filter's (x, P) for a known pose (the core's), moving at `velocity`."""
    x, P = np.zeros(FILTER_SIZE), np.zeros((FILTER_SIZE, FILTER_SIZE))
    _core.PositionVelocityFilter.initial(position, feet, x, P)
    x[FilterStateVector.slice("velocity")] = velocity
    return x, P


def test_contact_trust_window():
    trust = _core.contact_trust(np.array([1.0, 1, 1, 0]), np.array([0.05, 0.5, 0.95, 0.5]), 0.2)
    np.testing.assert_allclose(trust, [0.25, 1.0, 0.25, 0.0])


def test_a_slipping_foot_loses_its_trust():
    velocities = np.array([[0.5, 0.0, 0.0], [0.52, 0.01, 0.0], [0.49, -0.01, 0.0], [1.4, 0.0, -0.5]])
    trust = _core.slip_trust(np.ones(4), velocities, 0.3)
    assert np.all(trust[:3] > 0.99) and trust[3] < 0.02
    # two feet cannot outvote each other; swing feet do not vote
    np.testing.assert_array_equal(_core.slip_trust(np.array([1.0, 0, 0, 0]), velocities, 0.3), [1.0, 0, 0, 0])


def test_filter_rejects_a_slipping_foot():
    dt = 0.001
    kalman = _kalman_filter(dt)
    feet = np.array([[0.3, -0.17, 0.0], [0.3, 0.17, 0.0], [-0.3, -0.17, 0.0], [-0.3, 0.17, 0.0]])
    velocity = np.array([0.5, 0.0, 0.0])
    position = np.array([0.0, 0.0, 0.45])
    x, P = _initial(position, feet, velocity)
    for _ in range(300):
        position = position + velocity * dt
        feet[3] += np.array([-1.0, 0.0, -0.3]) * dt  # the hind-left foot slides backwards and down
        measured = np.tile(-velocity, (4, 1))
        measured[3] += [-1.0, 0.0, -0.3]
        trust = _core.slip_trust(np.ones(4), -measured, 0.3)
        kalman.step(np.zeros(3), feet - position, measured, trust, x, P)
    np.testing.assert_allclose(x[3:6], velocity, atol=0.02)


def test_filter_tracks_a_body_moving_over_planted_feet():
    dt = 0.001
    kalman = _kalman_filter(dt)
    feet = np.array([[0.3, -0.17, 0.0], [0.3, 0.17, 0.0], [-0.3, -0.17, 0.0], [-0.3, 0.17, 0.0]])
    velocity = np.array([0.8, -0.2, 0.05])
    position = np.array([0.0, 0.0, 0.45])
    x, P = _initial(position, feet)
    for _ in range(500):
        position = position + velocity * dt
        kalman.step(np.zeros(3), feet - position, np.tile(-velocity, (4, 1)), np.ones(4), x, P)
    np.testing.assert_allclose(x[3:6], velocity, atol=1e-3)
    # the body relative to each planted foot is what the legs measure
    for i in range(4):
        np.testing.assert_allclose(x[0:3] - x[6 + 3 * i : 9 + 3 * i], position - feet[i], atol=2e-3)
    # and the absolute position lags the sudden start by about a centimetre at most
    assert np.linalg.norm(x[0:3] - position) < 0.02


def test_simulated_imu_measures_the_body_with_its_noise_and_bias():
    """A robot standing: the IMU sample of tick k is the body's motion at
    tick k - 1 (it holds each sample one period) plus the configured bias
    and noise: gravity as specific force, the angular velocity in body axes,
    the attitude; the noise has the configured spread and comes from the
    context's random generator (one seed, one realisation)."""
    scenario = load_scenario(SCENARIOS_DIR / "stand.yaml")
    scenario.sensors.imu = ImuConfig(gyro_bias=[0.01, 0.0, 0.0], accelerometer_noise=0.05, gyro_noise=0.02)
    simulation = build_diagram(scenario)
    station = simulation.station.world
    runs = {}
    for seed in (1, 2):
        scenario.sensors.seed = seed
        simulator = start_simulator(simulation)
        context = simulator.get_mutable_context()
        samples, states = [], []
        for step in range(1, 601):
            simulator.AdvanceTo(step * 0.001)
            station_context = station.GetMyContextFromRoot(context)
            samples.append(station.GetOutputPort("imu").Eval(station_context).copy())
            states.append(station.GetOutputPort("ground_truth").Eval(station_context).copy())
        runs[seed] = np.array(samples), np.array(states)
    samples, states = runs[1]
    settled = slice(300, None)  # after the start's transient
    body_rates = np.array([RobotState.from_vector(x).rotation.T @ x[19:22] for x in states])
    gyro_error = samples[1:, 4:7] - body_rates[:-1]
    np.testing.assert_allclose(gyro_error.mean(axis=0), [0.01, 0.0, 0.0], atol=0.005)
    np.testing.assert_allclose(gyro_error.std(axis=0), 0.02, rtol=0.2)
    # specific force: gravity in body axes (the body stands a little pitched)
    gravity_in_body = np.array([RobotState.from_vector(x).rotation[2] * 9.81 for x in states])
    np.testing.assert_allclose(samples[settled, 7:10].mean(axis=0), gravity_in_body[settled].mean(axis=0), atol=0.02)
    # its spread: the noise's 0.05 m/s^2 and the body's own small vibration
    assert np.all((samples[settled, 7:10].std(axis=0) > 0.045) & (samples[settled, 7:10].std(axis=0) < 0.1))
    # attitude: after normalising, a small rotation from the body's of the
    # configured 0.002 rad about each axis
    measured = samples[1:, 0:4] / np.linalg.norm(samples[1:, 0:4], axis=1, keepdims=True)
    errors = np.array(
        [
            RobotState.from_vector(np.r_[q, x[4:]]).rotation.T @ RobotState.from_vector(x).rotation
            for q, x in zip(measured, states[:-1])
        ]
    )
    angles = np.stack([errors[:, 2, 1], errors[:, 0, 2], errors[:, 1, 0]], axis=1)  # small-angle axis components
    np.testing.assert_allclose(angles.std(axis=0), 0.002, rtol=0.2)
    assert np.abs(angles.mean(axis=0)).max() < 3e-4
    assert np.abs(runs[1][0][:, 4:7] - runs[2][0][:, 4:7]).max() > 0.01


def test_estimator_rejects_non_finite_samples(description):
    estimator = StateEstimator(description, 0.001)
    context = estimator.CreateDefaultContext()
    truth = standing_state(description)
    imu = np.concatenate([truth[0:4], np.zeros(3), [0.0, 0.0, 9.81]])
    estimator.GetInputPort("imu").FixValue(context, imu)
    estimator.GetInputPort("joint_encoders").FixValue(context, np.concatenate([truth[7:19], truth[25:37]]))
    estimator.GetInputPort("leg_state").FixValue(context, initial_leg_state())
    for _ in range(3):
        context.SetDiscreteState(estimator.EvalUniquePeriodicDiscreteUpdate(context).Clone())
    good = estimator.get_output_port().Eval(context).copy()
    assert good[6] == pytest.approx(0.45, abs=1e-3)  # standing height from the kinematics
    bad = imu.copy()
    bad[8] = np.nan
    estimator.GetInputPort("imu").FixValue(context, bad)
    context.SetDiscreteState(estimator.EvalUniquePeriodicDiscreteUpdate(context).Clone())
    np.testing.assert_array_equal(estimator.get_output_port().Eval(context), good)
    assert estimator.rejected_samples(context) == 1


@pytest.mark.closed_loop
def test_trot_on_the_estimate():
    scenario = load_scenario(SCENARIOS_DIR / "trot.yaml")
    scenario.duration = 6.0
    scenario.state_source = "estimator"
    run = run_diagram(build_diagram(scenario))
    assert not run.fell
    estimate = run.signals["estimated_state"]
    n = min(len(estimate), len(run.robot_states))
    steady = (run.times[:n] > 3.0) & (run.times[:n] < 6.0)
    truth = run.robot_states[:n]
    assert np.mean(truth[steady, 22]) == pytest.approx(1.0, rel=0.1)  # walks at 1 m/s on its own estimate
    velocity_error = estimate[:n, 22:25] - truth[:, 22:25]
    assert np.sqrt(np.mean(velocity_error[steady] ** 2)) < 0.05
    tilt_true = np.array([RobotState.from_vector(x).rpy[:2] for x in truth[steady]])
    tilt_estimated = np.array([RobotState.from_vector(x).rpy[:2] for x in estimate[:n][steady]])
    assert np.degrees(np.max(np.abs(tilt_estimated - tilt_true))) < 1.0


def test_a_swinging_foots_position_variance_grows_and_it_does_not_pull_the_body():
    """The body moving at 0.5 m/s over three planted feet for 0.3 s while
    the front-right foot swings forward and up at (1.5, 0, 0.4) m/s, its
    contact trust 0: its process noise inflated by the suspicion, its
    position's variance grows (from the start's 1e-4 m^2 to past 2.5 times a
    planted foot's), so that its kinematics move its own estimate, not the
    body's. (Not inflated, its variance stays a planted foot's, and the same
    kinematics pull the body's estimate 7.6 cm off in the 0.3 s.)"""
    dt = 0.001
    kalman = _kalman_filter(dt)
    feet = np.array([[0.3, -0.17, 0.0], [0.3, 0.17, 0.0], [-0.3, -0.17, 0.0], [-0.3, 0.17, 0.0]])
    velocity = np.array([0.5, 0.0, 0.0])
    swing = np.array([1.5, 0.0, 0.4])
    position = np.array([0.0, 0.0, 0.45])
    x, P = _initial(position, feet, velocity)
    start_variance = P[6, 6]
    trust = np.array([0.0, 1.0, 1.0, 1.0])
    for _ in range(300):
        position = position + velocity * dt
        feet[0] += swing * dt
        measured = np.tile(-velocity, (4, 1))  # the foot velocities the legs measure, relative to the body
        measured[0] += swing
        kalman.step(np.zeros(3), feet - position, measured, trust, x, P)
    variance = np.diag(P)
    swinging, planted = variance[6:9], variance[9:18]
    assert swinging.min() > 4.0 * start_variance
    assert swinging.min() > 2.5 * planted.max()
    assert np.linalg.norm(x[0:3] - position) < 3e-3
    np.testing.assert_allclose(x[3:6], velocity, atol=0.01)
    # the swinging foot's estimate is where its kinematics put it
    np.testing.assert_allclose(x[6:9], feet[0], atol=0.01)
