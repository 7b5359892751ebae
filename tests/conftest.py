"""Shared fixtures: the robot description and its kinematics, built once."""

import numpy as np
import pytest
from hypothesis import settings

from cheetah3.controller_config import ControllerConfig
from cheetah3.mpc.lumped_body import LumpedBody
from cheetah3.robot.leg_kinematics import LegKinematics
from cheetah3.robot.robot_description import RobotDescription

# Property-based tests explore the same examples on every run (reproducible CI).
settings.register_profile("cheetah3", derandomize=True, deadline=None, max_examples=300)
settings.load_profile("cheetah3")


@pytest.fixture(scope="session")
def description() -> RobotDescription:
    return RobotDescription.from_robot("cheetah3")


@pytest.fixture(scope="session")
def kinematics(description) -> LegKinematics:
    return LegKinematics(description)


@pytest.fixture(scope="session")
def lumped_body(description) -> LumpedBody:
    return LumpedBody.from_model(description, ControllerConfig().mpc)


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(20181001)
