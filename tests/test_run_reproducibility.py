"""A run is a function of its context: one built diagram run twice from
fresh contexts with the same seed gives bit-identical logs, and a context
cloned mid-run and both copies advanced give bit-identical states. The only
entries that differ are the MPC's wall-clock timings of its solves
(MpcSolveRecordVector's solve_time, update_time and max_solve_time), measurements of the
machine that nothing reads back into the run. Drake's own RandomSimulation
and MonteCarloSimulation run the built diagram the same way.

The hardware diagram on the in-process emulated robot (lock step, the MPC in
the loop) is a function of its context and of the motors' replies. The
emulated robot's simulator lives outside the host diagram's context, so one
built diagram cannot run twice from the start (its robot is where the first
run left it): the scenario built twice gives the same replies, and the same
host context, bit for bit; a cloned context advanced after the rig is put
back to its state at the clone gets the same replies again, and the same
context. Left out, as the MPC's timings are: the wall-clock entries of
CanLegHardware (reply times and ages, the exchange's timing), which only the
log reads; the reply deadline is wall-clock too, and in lock step every
reply is queued before it (no reply missed, so none lost to a slow host)."""

import numpy as np
import pytest
from pydrake.systems.framework import Diagram

from cheetah3.diagrams import SCENARIOS_DIR
from cheetah3.diagrams.monte_carlo import monte_carlo_trials, random_trial
from cheetah3.diagrams.runner import build_diagram, new_context, run_diagram, start_simulator
from cheetah3.diagrams.scenario import Disturbance, load_scenario
from cheetah3.hardware.safety_supervisor import SupervisorState
from cheetah3.signals import MpcSolveRecordVector, RobotStateVector
from tests.conftest import advance_with_clone

pytestmark = pytest.mark.closed_loop

WALL_CLOCK = [MpcSolveRecordVector.slice(name) for name in ("solve_time", "update_time", "max_solve_time")]


@pytest.fixture(scope="module")
def trot():
    scenario = load_scenario(SCENARIOS_DIR / "trot.yaml")
    scenario.duration = 1.6  # past the start of the walk at 1 s
    return build_diagram(scenario)


def _leaf_states(system, context, path="", wall_clock=None):
    """(path, group, values) of every discrete group and abstract state of
    the leaf systems under `system`, the wall-clock measurements taken out:
    the solve records' timings, and `wall_clock` (path suffix -> {discrete
    group: entries}: CanLegHardware.wall_clock_entries)."""
    wall_clock = wall_clock or {}
    if isinstance(system, Diagram):
        for child in system.GetSystems():
            subcontext = system.GetSubsystemContext(child, context)
            yield from _leaf_states(child, subcontext, f"{path}/{child.get_name()}", wall_clock)
        return
    measured = next((entries for suffix, entries in wall_clock.items() if path.endswith(suffix)), {})
    discrete = context.get_discrete_state()
    for group in range(discrete.num_groups()):
        values = discrete.get_vector(group).CopyToVector()
        if path.endswith("/mpc") and len(values) == MpcSolveRecordVector.size():
            for part in WALL_CLOCK:
                values[part] = 0.0
        if group in measured:
            values[measured[group]] = 0.0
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


SIMULATED = ("plant", "imu/hold", "state_estimator", "gait_clock", "mpc", "leg_controller")


def _assert_same_states(diagram, context, other, systems=SIMULATED, wall_clock=None, other_diagram=None):
    """Every leaf state of `context` and `other` (a context of
    `other_diagram`, default `diagram`) bit for bit, `systems` among them."""
    first = _leaf_states(diagram, context, wall_clock=wall_clock)
    second = _leaf_states(other_diagram or diagram, other, wall_clock=wall_clock)
    compared = set()
    pairs = zip(first, second, strict=True)
    for (path, group, a), (_, _, b) in pairs:
        if isinstance(a, np.ndarray):
            np.testing.assert_array_equal(a, b, err_msg=f"{path} {group}")
        else:
            assert a == b, f"{path} {group}: {a} != {b}"
        compared.add(path)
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
    simulator, twin = advance_with_clone(trot, 1.0, 3.0)
    _assert_same_states(trot.diagram, simulator.get_context(), twin.get_context())
    # and the clone's own loggers hold the whole run, the same samples (the
    # twin's simulator publishes once more at its start, 1 s: a sample again)
    log, twin_log = (trot.state_logger.FindLog(c) for c in (simulator.get_context(), twin.get_context()))
    times, first = np.unique(twin_log.sample_times(), return_index=True)
    np.testing.assert_array_equal(log.sample_times(), times)
    np.testing.assert_array_equal(log.data(), twin_log.data()[:, first])


def test_drakes_random_simulation_runs_the_built_diagram_as_run_diagram_does(trot):
    """RandomSimulation makes its own context of the diagram (default state,
    then SetRandomContext): the robot starts standing all the same, and the
    trial is the run of the same seed, bit for bit."""
    ours = run_diagram(trot, context=new_context(trot, 11))
    drakes = random_trial(trot, 11)
    np.testing.assert_array_equal(drakes.robot_states, ours.robot_states)
    assert drakes.robot_states[0][6] == pytest.approx(trot.scenario.starting_body_height, abs=1e-9)
    assert not drakes.fell and abs(drakes.robot_states[-1][4] - drakes.robot_states[0][4]) > 0.05  # it walked


def test_drakes_monte_carlo_trials_reproduce_one_by_one(trot):
    first = monte_carlo_trials(trot, 2, seed=5)
    again = monte_carlo_trials(trot, 2, seed=5)
    for a, b in zip(first, again):
        np.testing.assert_array_equal(a.run.robot_states, b.run.robot_states)
    assert not np.array_equal(first[0].run.robot_states, first[1].run.robot_states)  # each trial its own noise
    replay = random_trial(trot, first[1].generator)  # the second trial alone, from its generator
    np.testing.assert_array_equal(replay.robot_states, first[1].run.robot_states)


def test_a_kick_drawn_per_run_comes_from_the_seed():
    scenario = load_scenario(SCENARIOS_DIR / "trot.yaml")
    scenario.duration = 0.3
    scenario.disturbances = [
        Disturbance(duration=0.1, force=[0.0, 400.0, 0.0], time_window=[0.1, 0.2], random_direction=True)
    ]
    run = build_diagram(scenario)
    kicker = run.station.diagram.GetSubsystemByName("disturbances").schedule
    kicks = [kicker.wrenches(kicker.GetMyContextFromRoot(new_context(run, seed)))[0] for seed in range(8)]
    assert all(0.1 <= kick.start <= 0.2 for kick in kicks) and len({kick.start for kick in kicks}) == 8
    assert {np.sign(kick.force[1]) for kick in kicks} == {-1.0, 1.0}
    again = kicker.wrenches(kicker.GetMyContextFromRoot(new_context(run, 3)))[0]
    assert again.start == kicks[3].start and again.force[1] == kicks[3].force[1]
    pushed = random_trial(run, 3)
    lateral_speed = pushed.robot_states[-1][RobotStateVector.slice("linear_velocity")][1]
    assert np.sign(lateral_speed) == np.sign(kicks[3].force[1]) and abs(lateral_speed) > 0.05


HOST_SYSTEMS = ("can_leg_hardware", "imu", "rig_ground_truth", "state_estimator", "gait_clock", "mpc", "leg_controller")
EMULATED_UNTIL = 1.2  # s: standing, then trotting in place from 1 s


@pytest.fixture(scope="module")
def emulated_runs():
    """hardware_trot on the in-process emulated robot, the MPC in the loop
    (no planner process's timing enters), built twice: the first advanced
    beside a clone of its context taken at 1 s (advance_with_clone), the
    second on its own; (run, simulator) of each, and the clone's simulator."""
    scenario = load_scenario(SCENARIOS_DIR / "hardware_trot.yaml")
    scenario.controller.mpc.planner = "in_loop"
    first, second = (build_diagram(scenario, hardware=True, emulate=True) for _ in range(2))
    try:
        simulator, twin = advance_with_clone(first, 1.0, EMULATED_UNTIL)
        again = start_simulator(second)
        again.AdvanceTo(EMULATED_UNTIL)
        yield (first, simulator), (second, again), twin
    finally:
        for run in (first, second):
            run.station.close()
            run.controller.close()


def _wall_clock(run) -> dict:
    return {"/can_leg_hardware": run.station.legs.wall_clock_entries()}


def test_the_emulated_robot_built_twice_gives_the_same_host_context(emulated_runs):
    (first, simulator), (second, again), _ = emulated_runs
    context, other = simulator.get_context(), again.get_context()
    _assert_same_states(first.diagram, context, other, HOST_SYSTEMS, _wall_clock(first), second.diagram)
    legs = first.station.legs
    # it stood and stepped, the supervisor running, every reply taken in its own exchange
    assert first.station.rig.robot_state()[6] > 0.4
    assert legs.supervisor_status(context).state == SupervisorState.RUNNING
    ticks = round(EMULATED_UNTIL / first.scenario.controller.leg_control_period) + 1  # and the initialisation's
    counters = legs.can_counters(context)
    assert counters["sent"] == counters["received"] == 12 * ticks
    assert counters["missed_replies"] == counters["late_replies"] == counters["corrupt_frames"] == 0
    measured = legs.measurements(context)
    assert np.all(measured.missed == 0) and np.all(np.isfinite(measured.reply_time))
    # the measurements the supervisor decides on are the encoders the controller reads
    encoders = legs.GetOutputPort("joint_encoders").Eval(legs.GetMyContextFromRoot(context))
    np.testing.assert_array_equal(encoders, np.concatenate([measured.position, measured.velocity]))


def test_a_cloned_emulated_robot_context_and_its_original_advance_alike(emulated_runs):
    (first, simulator), _, twin = emulated_runs
    _assert_same_states(first.diagram, simulator.get_context(), twin.get_context(), HOST_SYSTEMS, _wall_clock(first))
    counters = first.station.legs.can_counters(twin.get_context())
    assert counters["sent"] == counters["received"] > 0


@pytest.fixture(scope="module")
def pipelined_runs():
    """hardware_trot on the in-process emulated robot with the pipelined
    exchange, the MPC in the loop, built twice: the first makes its running
    ticks in one call of the core (the default on frame sockets), the
    second step by step, as on any other bus; both advanced to the same
    time. (run, simulator, one-call rounds run) of each."""
    scenario = load_scenario(SCENARIOS_DIR / "hardware_trot.yaml")
    scenario.controller.mpc.planner = "in_loop"
    scenario.hardware.exchange = "pipelined"
    runs = [build_diagram(scenario, hardware=True, emulate=True) for _ in range(2)]
    runs[1].station.legs._pipelined_round = None  # the tick's steps one by one
    try:
        advanced = []
        for run in runs:
            transport, rounds = run.station.legs.transport, []
            one_call = transport.run_pipelined_round

            def counted(*arguments, one_call=one_call, rounds=rounds):
                report = one_call(*arguments)
                rounds.append(report.outcome)
                return report

            transport.run_pipelined_round = counted
            simulator = start_simulator(run)
            simulator.AdvanceTo(EMULATED_UNTIL)
            advanced.append((run, simulator, rounds))
        yield advanced
    finally:
        for run in runs:
            run.station.close()
            run.controller.close()


def test_the_pipelined_round_in_one_call_gives_the_host_context_of_its_steps_one_by_one(pipelined_runs):
    (one_call, simulator, rounds), (by_steps, again, no_rounds) = pipelined_runs
    context = simulator.get_context()
    _assert_same_states(
        one_call.diagram, context, again.get_context(), HOST_SYSTEMS, _wall_clock(one_call), by_steps.diagram
    )
    # every running tick was one call that sent its round; the other run made none
    ticks = round(EMULATED_UNTIL / one_call.scenario.controller.leg_control_period) + 1
    assert len(rounds) > 0.9 * ticks and set(rounds) == {0} and not no_rounds
    legs = one_call.station.legs
    assert one_call.station.rig.robot_state()[6] > 0.4  # it stood
    assert legs.supervisor_status(context).state == SupervisorState.RUNNING
    counters = legs.can_counters(context)
    # each round's replies taken the tick after it was sent: all but the last round's
    assert counters["sent"] == 12 * ticks and counters["received"] == 12 * (ticks - 1)
    assert counters["missed_replies"] == counters["late_replies"] == counters["corrupt_frames"] == 0
