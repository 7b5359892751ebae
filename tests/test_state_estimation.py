"""Simulated sensors, the position/velocity filter and the state estimator,
alone and in the closed loop."""

import numpy as np
import pytest

from cheetah3.estimation.position_velocity_filter import PositionVelocityFilter, contact_trust, slip_trust
from cheetah3.robot.robot_state import RobotState
from cheetah3.systems import gait_clock
from cheetah3.systems.simulated_sensors import ImuConfig, SimulatedImu
from cheetah3.systems.state_estimator import StateEstimator
from diagrams import SCENARIOS_DIR
from diagrams.scenario import load_scenario
from diagrams.simulation import build_simulation, run_simulation
from tests.test_systems import standing_state


def test_contact_trust_window():
    trust = contact_trust(np.array([1, 1, 1, 0]), np.array([0.05, 0.5, 0.95, 0.5]), 0.2)
    np.testing.assert_allclose(trust, [0.25, 1.0, 0.25, 0.0])


def test_a_slipping_foot_loses_its_trust():
    velocities = np.array([[0.5, 0.0, 0.0], [0.52, 0.01, 0.0], [0.49, -0.01, 0.0], [1.4, 0.0, -0.5]])
    trust = slip_trust(np.ones(4), velocities, 0.3)
    assert np.all(trust[:3] > 0.99) and trust[3] < 0.02
    # two feet cannot outvote each other; swing feet do not vote
    np.testing.assert_array_equal(slip_trust(np.array([1.0, 0, 0, 0]), velocities, 0.3), [1.0, 0, 0, 0])


def test_filter_rejects_a_slipping_foot():
    dt = 0.001
    kalman = PositionVelocityFilter(dt)
    feet = np.array([[0.3, -0.17, 0.0], [0.3, 0.17, 0.0], [-0.3, -0.17, 0.0], [-0.3, 0.17, 0.0]])
    velocity = np.array([0.5, 0.0, 0.0])
    position = np.array([0.0, 0.0, 0.45])
    x, P = kalman.initial(position, feet, velocity)
    for _ in range(300):
        position = position + velocity * dt
        feet[3] += np.array([-1.0, 0.0, -0.3]) * dt  # the hind-left foot slides backwards and down
        measured = np.tile(-velocity, (4, 1))
        measured[3] += [-1.0, 0.0, -0.3]
        trust = slip_trust(np.ones(4), -measured, 0.3)
        x, P = kalman.step(x, P, np.zeros(3), feet - position, measured, trust)
    np.testing.assert_allclose(x[3:6], velocity, atol=0.02)


def test_filter_tracks_a_body_moving_over_planted_feet():
    dt = 0.001
    kalman = PositionVelocityFilter(dt)
    feet = np.array([[0.3, -0.17, 0.0], [0.3, 0.17, 0.0], [-0.3, -0.17, 0.0], [-0.3, 0.17, 0.0]])
    velocity = np.array([0.8, -0.2, 0.05])
    position = np.array([0.0, 0.0, 0.45])
    x, P = kalman.initial(position, feet)
    for _ in range(500):
        position = position + velocity * dt
        x, P = kalman.step(x, P, np.zeros(3), feet - position, np.tile(-velocity, (4, 1)), np.ones(4))
    np.testing.assert_allclose(x[3:6], velocity, atol=1e-3)
    # the body relative to each planted foot is what the legs measure
    for i in range(4):
        np.testing.assert_allclose(x[0:3] - x[6 + 3 * i : 9 + 3 * i], position - feet[i], atol=2e-3)
    # and the absolute position lags the sudden start by about a centimetre at most
    assert np.linalg.norm(x[0:3] - position) < 0.02


def test_imu_at_rest_measures_gravity(description):
    imu = SimulatedImu(ImuConfig(gyro_bias=[0.01, 0.0, 0.0], accelerometer_noise=0.0, gyro_noise=0.0))
    context = imu.CreateDefaultContext()
    imu.get_input_port().FixValue(context, standing_state(description))
    context.SetDiscreteState(imu.EvalUniquePeriodicDiscreteUpdate(context).Clone())
    context.SetDiscreteState(imu.EvalUniquePeriodicDiscreteUpdate(context).Clone())
    sample = imu.get_output_port().Eval(context)
    np.testing.assert_allclose(sample[7:10], [0.0, 0.0, 9.81], atol=1e-9)  # specific force
    np.testing.assert_allclose(sample[4:7], [0.01, 0.0, 0.0], atol=1e-9)
    np.testing.assert_allclose(np.abs(sample[0]), 1.0, atol=1e-4)


def test_estimator_rejects_non_finite_samples(description):
    estimator = StateEstimator(description, 0.001)
    context = estimator.CreateDefaultContext()
    truth = standing_state(description)
    imu = np.concatenate([truth[0:4], np.zeros(3), [0.0, 0.0, 9.81]])
    estimator.GetInputPort("imu").FixValue(context, imu)
    estimator.GetInputPort("joint_encoders").FixValue(context, np.concatenate([truth[7:19], truth[25:37]]))
    schedule = np.zeros(gait_clock.LEG_SCHEDULE_SIZE)
    schedule[gait_clock.CONTACT] = 1.0
    schedule[gait_clock.PHASE] = 0.5
    estimator.GetInputPort("leg_schedule").FixValue(context, schedule)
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


def test_trot_on_the_estimate():
    scenario = load_scenario(SCENARIOS_DIR / "trot.yaml")
    scenario.duration = 6.0
    scenario.state_source = "estimator"
    run = run_simulation(build_simulation(scenario))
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
