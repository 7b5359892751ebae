"""Shared fixtures (the robot description and its kinematics, built once)
and the helpers several test modules use: contexts of the controller's
systems with fixed inputs, and a run advanced beside a clone of its context."""

import numpy as np
import pytest
from hypothesis import settings

from cheetah3.controller.leg_controller import LegController
from cheetah3.controller_config import ControllerConfig
from cheetah3.mpc.lumped_body import LumpedBody
from cheetah3.robot.leg_kinematics import LegKinematics
from cheetah3.robot.robot_description import RobotDescription
from cheetah3.robot.robot_state import ROBOT_STATE_SIZE
from cheetah3.signals import GaitTimingVector, MpcPlanVector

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


@pytest.fixture(scope="session")
def core_fixtures():
    """The golden data of the per-tick laws (tests/data/core_fixtures.npz;
    analysis/record_core_fixtures.py replays and re-records it), every array
    decompressed once (an open .npz decompresses an array on each access,
    and the replays index theirs tick by tick)."""
    from analysis.record_core_fixtures import FIXTURE

    with np.load(FIXTURE) as data:
        return dict(data)


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(20181001)


# helpers shared by test modules


def apply_discrete_update(system, context):
    """Runs the system's periodic discrete update once and stores the result."""
    context.SetDiscreteState(system.EvalUniquePeriodicDiscreteUpdate(context).Clone())


def standing_state(description, height=0.45, velocity=(0.0, 0.0, 0.0)):
    x = np.zeros(ROBOT_STATE_SIZE)
    x[0] = 1.0
    x[4:7] = [0.0, 0.0, height]
    x[7:19] = description.standing_joint_positions(height)
    x[22:25] = velocity
    return x


def trot_gait_timing(duty_factors=(0.5, 0.5, 0.5, 0.5)) -> np.ndarray:
    """A trot's timing (0.33 s, diagonal pairs) as GaitClock publishes it."""
    timing = GaitTimingVector.of(
        period=0.33,
        offsets=[0.0, 0.5, 0.5, 0.0],
        duty_factors=duty_factors,
        swing_height=0.1,
        horizontal_fraction=0.75,
        mpc_step=0.033,
    )
    return timing.value()


def uniform_plan(description, forces_per_foot, horizon=10) -> np.ndarray:
    """A plan made at t = 0 with the same forces at every step, footholds
    under the hips."""
    feet = np.array([[x, y, description.foot_radius] for x, y, _ in description.hip_positions])
    plan = MpcPlanVector.of(
        horizon,
        forces=np.tile(np.asarray(forces_per_foot, dtype=float).ravel(), horizon),
        footholds=feet.ravel(),
        step=0.033,
    )
    return plan.value()


def loaded_torques(kinematics, description, loads, state=None):
    """Joint torques with which each foot pushes down with its load (N)."""
    state = standing_state(description) if state is None else state
    legs = kinematics.evaluate(state[7:19], state[25:37])
    forces = np.zeros((4, 3))
    forces[:, 2] = loads
    return (legs.coriolis_gravity - np.einsum("lji,lj->li", legs.jacobians, forces)).ravel()


def leg_controller_on(description, kinematics, timing, plan, loads):
    controller = LegController(description, ControllerConfig())
    context = controller.CreateDefaultContext()
    controller.GetInputPort("robot_state").FixValue(context, standing_state(description))
    controller.GetInputPort("gait_timing").FixValue(context, timing)
    controller.GetInputPort("plan").FixValue(context, plan)
    controller.GetInputPort("measured_torques").FixValue(context, loaded_torques(kinematics, description, loads))
    return controller, context


def advance_with_clone(run, clone_at: float, until: float):
    """A run's simulator advanced to `until` and a clone of its context taken
    at `clone_at` advanced to `until` on its own simulator: (the original's
    simulator, the clone's). On an emulated robot (the station's `rig`, whose
    simulator is outside the diagram's context) the rig is put back to its
    state at `clone_at` before the clone runs: the clone gets the same
    replies."""
    from pydrake.systems.analysis import InitializeParams, Simulator

    from cheetah3.diagrams.runner import start_simulator

    rig = getattr(run.station, "rig", None)
    simulator = start_simulator(run)
    simulator.AdvanceTo(clone_at)
    clone = simulator.get_context().Clone()
    rig_at_clone = None if rig is None else rig.snapshot()
    simulator.AdvanceTo(until)
    if rig is not None:
        rig.restore(rig_at_clone)
    twin = Simulator(run.diagram, clone)
    twin.Initialize(InitializeParams(suppress_initialization_events=True))  # it is mid-run, not starting
    twin.AdvanceTo(until)
    return simulator, twin
