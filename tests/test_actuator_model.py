"""The motor torque-speed model and its system."""

import numpy as np
import pytest

from cheetah3.robot.actuator_model import ActuatorConfig, delivered_torques, torque_limits
from cheetah3.robot.robot_state import ROBOT_STATE_SIZE
from cheetah3.world.actuators import Actuators

CHEETAH3 = ActuatorConfig()


def _at_speed(speed: float, torque: float = 1000.0) -> np.ndarray:
    return delivered_torques(CHEETAH3, np.full(12, torque), np.full(12, speed))


def test_full_torque_at_zero_speed():
    np.testing.assert_allclose(_at_speed(0.0)[:3], [208.533, 208.533, 240.611], rtol=1e-5)
    np.testing.assert_allclose(_at_speed(0.0, 50.0), 50.0, rtol=1e-12)  # small commands pass through


def test_knee_and_no_load_speeds_of_the_cheetah3():
    np.testing.assert_allclose(CHEETAH3.no_load_speeds(), [15.93, 15.93, 13.81], atol=0.01)
    np.testing.assert_allclose(CHEETAH3.knee_speeds(), [8.41, 8.41, 7.29], atol=0.01)
    knee = CHEETAH3.knee_speeds()
    below = delivered_torques(CHEETAH3, np.full(12, 1000.0), np.tile(knee - 0.01, 4))
    above = delivered_torques(CHEETAH3, np.full(12, 1000.0), np.tile(knee + 1.0, 4))
    np.testing.assert_allclose(below[:3], [208.533, 208.533, 240.611], rtol=1e-5)
    assert np.all(above[:3] < 0.9 * below[:3])
    at_no_load = delivered_torques(CHEETAH3, np.full(12, 1000.0), np.tile(CHEETAH3.no_load_speeds(), 4))
    np.testing.assert_allclose(at_no_load, 0.0, atol=1e-9)


def test_braking_and_faster_legs():
    # Torque against the motion is not limited by the back-EMF.
    np.testing.assert_allclose(_at_speed(12.0, -1000.0)[:3], [-208.533, -208.533, -240.611], rtol=1e-5)
    fast = ActuatorConfig(voltage=130.0)
    assert fast.no_load_speeds()[0] == pytest.approx(2 * CHEETAH3.no_load_speeds()[0])
    assert delivered_torques(fast, np.full(12, 1000.0), np.full(12, 20.0))[0] > 100.0
    # Past the no-load speed the back-EMF wins and the motor brakes.
    assert _at_speed(20.0)[0] < 0.0


def test_actuators_system():
    system = Actuators(CHEETAH3)
    context = system.CreateDefaultContext()
    state = np.zeros(ROBOT_STATE_SIZE)
    state[25:37] = 12.0
    system.GetInputPort("robot_state").FixValue(context, state)
    system.GetInputPort("commanded_torques").FixValue(context, np.full(12, 200.0))
    delivered = system.GetOutputPort("joint_torques").Eval(context)
    assert np.all(delivered < 200.0) and np.all(delivered > 0.0)
    passthrough = Actuators(ActuatorConfig(enabled=False))
    context = passthrough.CreateDefaultContext()
    passthrough.GetInputPort("robot_state").FixValue(context, state)
    passthrough.GetInputPort("commanded_torques").FixValue(context, np.full(12, 200.0))
    np.testing.assert_allclose(passthrough.GetOutputPort("joint_torques").Eval(context), 200.0)


def test_torque_limits_follow_the_torque_speed_curve_and_the_effort_limits():
    config = ActuatorConfig()
    effort = np.tile([208.5, 208.5, 240.6], 4)
    lower, upper = torque_limits(config, np.zeros(12), effort)
    stall = np.minimum(config.joint_gear_ratios() * config.motor_torque_limit, effort)
    np.testing.assert_allclose(upper, stall)
    np.testing.assert_allclose(lower, -stall)
    no_load = np.tile(config.no_load_speeds(), 4)
    lower, upper = torque_limits(config, no_load, effort)
    np.testing.assert_allclose(upper, 0.0, atol=1e-9)  # nothing left to drive faster
    np.testing.assert_allclose(lower, -stall)  # braking still has full torque
    lower, upper = torque_limits(ActuatorConfig(enabled=False), no_load, effort)
    np.testing.assert_allclose(upper, effort)


def test_actuators_system_is_the_model_on_the_recorded_cases(core_fixtures):
    FIXTURE = core_fixtures  # noqa: N806
    for index, voltage in enumerate(FIXTURE["cases/actuator/voltage"][:, 0]):
        config = ActuatorConfig(voltage=float(voltage))
        system = Actuators(config)
        context = system.CreateDefaultContext()
        state = np.zeros(ROBOT_STATE_SIZE)
        state[25:37] = FIXTURE["cases/actuator/speeds"][index]
        system.GetInputPort("robot_state").FixValue(context, state)
        system.GetInputPort("commanded_torques").FixValue(context, FIXTURE["cases/actuator/commanded"][index])
        delivered = system.GetOutputPort("joint_torques").Eval(context)
        np.testing.assert_allclose(delivered, FIXTURE["cases/actuator/delivered"][index], rtol=1e-12, atol=1e-9)
