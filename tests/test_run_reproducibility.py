"""A run is a function of its context: one built diagram run twice from
fresh contexts with the same seed gives bit-identical logs, and a context
cloned mid-run and both copies advanced give bit-identical states. The only
entries that differ are the MPC's wall-clock timings of its solves
(MpcSolveRecordVector's solve_time and update_time), measurements of the
machine that nothing reads back into the run."""

import numpy as np
import pytest
from pydrake.systems.analysis import InitializeParams, Simulator
from pydrake.systems.framework import Diagram

from cheetah3.signals import MpcSolveRecordVector
from diagrams import SCENARIOS_DIR
from diagrams.runner import build_diagram, new_context, run_diagram, start_simulator
from diagrams.scenario import load_scenario

WALL_CLOCK = [MpcSolveRecordVector.slice("solve_time"), MpcSolveRecordVector.slice("update_time")]


@pytest.fixture(scope="module")
def trot():
    scenario = load_scenario(SCENARIOS_DIR / "trot.yaml")
    scenario.duration = 1.6  # past the start of the walk at 1 s
    return build_diagram(scenario)


def _leaf_states(system, context, path=""):
    """(path, group, values) of every discrete group and abstract state of
    the leaf systems under `system`, the solve records' wall-clock timings
    taken out."""
    if isinstance(system, Diagram):
        for child in system.GetSystems():
            yield from _leaf_states(child, system.GetSubsystemContext(child, context), f"{path}/{child.get_name()}")
        return
    discrete = context.get_discrete_state()
    for group in range(discrete.num_groups()):
        values = discrete.get_vector(group).CopyToVector()
        if path.endswith("/mpc") and len(values) == MpcSolveRecordVector.size():
            for part in WALL_CLOCK:
                values[part] = 0.0
        yield path, f"discrete {group}", values
    for index in range(context.num_abstract_states()):
        value = context.get_abstract_state(index)
        try:
            yield path, f"abstract {index}", value.get_value()
        except RuntimeError:
            # a C++ system's own memory with no Python binding (the plant's
            # step memory, a random source's generator): what it holds shows
            # in the discrete states it feeds, compared above
            continue


def _assert_same_states(diagram, context, other):
    compared = set()
    for (path, group, a), (_, _, b) in zip(_leaf_states(diagram, context), _leaf_states(diagram, other)):
        if isinstance(a, np.ndarray):
            np.testing.assert_array_equal(a, b, err_msg=f"{path} {group}")
        else:
            assert a == b, f"{path} {group}: {a} != {b}"
        compared.add(path)
    systems = ("plant", "imu/hold", "state_estimator", "gait_clock", "mpc", "leg_controller")
    assert all(any(path.endswith(system) for path in compared) for system in systems), compared


def test_one_built_diagram_run_twice_gives_the_same_run(trot):
    first, second = run_diagram(trot), run_diagram(trot)
    assert not first.fell and first.robot_states[-1, 4] > 0.2  # it walked
    np.testing.assert_array_equal(first.times, second.times)
    np.testing.assert_array_equal(first.robot_states, second.robot_states)
    assert first.signals.keys() == second.signals.keys()
    for name in first.signals:
        np.testing.assert_array_equal(first.signals[name], second.signals[name], err_msg=name)
    np.testing.assert_array_equal(first.contact_forces, second.contact_forces)
    assert len(first.mpc_records) == len(second.mpc_records) > 40  # not the first run's records again
    for a, b in zip(first.mpc_records, second.mpc_records):
        assert (a.time, a.status, a.num_variables) == (b.time, b.status, b.num_variables)
    assert first.non_finite == second.non_finite


def test_another_seed_gives_another_run(trot):
    """The comparison above can fail: the sensors' noise of seed 2 is not
    seed 1's, and the robot's path differs."""
    first = run_diagram(trot, context=new_context(trot, seed=1))
    other = run_diagram(trot, context=new_context(trot, seed=2))
    assert np.abs(first.robot_states - other.robot_states).max() > 1e-6


def test_a_cloned_context_and_its_original_advance_alike(trot):
    simulator = start_simulator(trot)
    simulator.AdvanceTo(1.0)
    clone = simulator.get_context().Clone()
    simulator.AdvanceTo(1.6)
    twin = Simulator(trot.diagram, clone)
    twin.Initialize(InitializeParams(suppress_initialization_events=True))  # it is mid-run, not starting
    twin.AdvanceTo(1.6)
    _assert_same_states(trot.diagram, simulator.get_context(), twin.get_context())
    # and the clone's own loggers hold the whole run, the same samples (the
    # twin's simulator publishes once more at its start, 1 s: a sample again)
    log, twin_log = (trot.state_logger.FindLog(c) for c in (simulator.get_context(), twin.get_context()))
    times, first = np.unique(twin_log.sample_times(), return_index=True)
    np.testing.assert_array_equal(log.sample_times(), times)
    np.testing.assert_array_equal(log.data(), twin_log.data()[:, first])
