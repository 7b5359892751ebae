"""The MPC planning beside the loop (AsynchronousMpc and its PlannerProcess):
it plans what the in-loop MPC plans from the same instant, its plans arrive
and are put in use without the loop waiting, and a planner that dies or
hangs is a fault in one line, which on hardware ends in the supervisor's
damped stop."""

import dataclasses
import os
import signal

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator

from cheetah3.controller.asynchronous_mpc import AsynchronousMpc, PlannerFault
from cheetah3.controller.convex_mpc import ConvexMpc
from cheetah3.diagrams import SCENARIOS_DIR
from cheetah3.diagrams.runner import build_diagram, run_diagram, start_simulator
from cheetah3.diagrams.scenario import load_scenario
from cheetah3.hardware.safety_supervisor import SupervisorState
from cheetah3.mpc.plan_update import ForcePlanUpdate
from cheetah3.mpc.planner_process import PlannerProcess, PlannerStopped
from cheetah3.mpc.snapshot_planner import SnapshotPlanner
from cheetah3.signals import GaitTimingVector, MpcPlanVector, PlannerLinkVector

pytestmark = pytest.mark.closed_loop

PERIOD = 0.001
INPUTS = (
    "robot_state",
    "reference",
    "heading",
    "heading_error",
    "contact_schedule",
    "footholds",
    "gait_timing",
    "leg_state",
)


@pytest.fixture(scope="module")
def trot_inputs() -> dict:
    """The MPC's inputs 1.2 s into a trot on ground truth, by port name."""
    scenario = load_scenario(SCENARIOS_DIR / "trot.yaml")
    scenario.state_source = "ground_truth"
    run = build_diagram(scenario)
    simulator = start_simulator(run)
    simulator.AdvanceTo(1.2)
    mpc = run.controller.mpc
    context = mpc.GetMyContextFromRoot(simulator.get_context())
    operator = run.controller.operator
    command = operator.GetOutputPort("command").Eval(operator.GetMyContextFromRoot(simulator.get_context()))
    return {
        "scenario": scenario,
        "description": run.description,
        "body": run.controller.body,
        "command": command.copy(),
        # the plan in use, whose warm start and heading the next plan continues
        "plan": mpc.GetOutputPort("plan").Eval(context).copy(),
        **{name: mpc.GetInputPort(name).Eval(context).copy() for name in INPUTS},
    }


def _planner_process(trot_inputs) -> PlannerProcess:
    scenario = trot_inputs["scenario"]
    arguments = (trot_inputs["description"], trot_inputs["body"], scenario.controller, scenario.actuators)
    return PlannerProcess(SnapshotPlanner, arguments, scenario.controller.mpc.horizon)


@pytest.fixture(scope="module")
def planner(trot_inputs):
    process = _planner_process(trot_inputs)
    yield process
    process.close()


def _fixed_context(system, inputs: dict, time: float):
    """A context of the MPC `system` with the recorded inputs and its plan in use."""
    context = system.CreateDefaultContext()
    for name in INPUTS + ("command",):
        if system.HasInputPort(name):  # the reference and footholds are ConvexMpc's only
            system.GetInputPort(name).FixValue(context, inputs[name])
    context.get_mutable_discrete_state(system.state_groups()["plan"].index).SetFromVector(inputs["plan"])
    context.SetTime(time)
    return context


def _link(system, context) -> PlannerLinkVector:
    return PlannerLinkVector(system.GetOutputPort("planner_link").Eval(context))


def test_the_planner_process_plans_what_the_loop_would(trot_inputs, planner):
    config = trot_inputs["scenario"].controller.mpc
    in_loop = ConvexMpc(trot_inputs["description"], trot_inputs["body"], config, PERIOD)
    beside = AsynchronousMpc(planner, config, PERIOD)
    plans = []
    for system in (in_loop, beside):
        simulator = Simulator(system, _fixed_context(system, trot_inputs, 1.2))
        simulator.Initialize()  # the first plan; the asynchronous one waits for it
        plans.append(MpcPlanVector(system.GetOutputPort("plan").Eval(simulator.get_context()).copy()))
    # the same instant and plan in use, the same reference (its heading
    # continued from that plan's) and footholds made from them, the same
    # update, in another process: the same plan
    assert plans[1].time() == plans[0].time() == 1.2
    assert np.abs(plans[0].forces()).max() > 50.0  # a trot's stance forces (N)
    np.testing.assert_array_equal(plans[1].value(), plans[0].value())


@pytest.mark.realtime
def test_a_planner_without_real_time_priority_runs_on_sched_batch(planner):
    """A planner that is not real-time (priority 0, as here) is on
    SCHED_BATCH, where the loop's request, which wakes it, never lets it
    take the loop's core for its solve."""
    assert os.sched_getscheduler(planner.pid) == os.SCHED_BATCH
    assert os.sched_getscheduler(0) == os.SCHED_OTHER  # the loop's own policy is not changed


def test_plans_arrive_while_the_loop_runs_on(trot_inputs, planner):
    config = trot_inputs["scenario"].controller.mpc
    system = AsynchronousMpc(planner, config, PERIOD)
    simulator = Simulator(system, _fixed_context(system, trot_inputs, 1.2))
    simulator.set_target_realtime_rate(1.0)  # paced as on a robot: the context's time is the wall clock's
    simulator.Initialize()
    simulator.AdvanceTo(1.5)
    context = simulator.get_context()
    link = _link(system, context)
    step = GaitTimingVector(trot_inputs["gait_timing"]).mpc_step()
    # one plan an MPC step (the first at initialisation, waited for)
    assert link.requested() >= np.floor(0.3 / step)
    assert link.delivered() >= link.requested() - 1 and link.dropped() == 0
    assert link.fault() == PlannerFault.NONE
    assert system.GetOutputPort("planner_fault").Eval(context) == ""
    plan = MpcPlanVector(system.GetOutputPort("plan").Eval(context))
    assert 1.5 - 2 * step <= plan.time() < 1.5
    assert 0.0 < link.max_latency() < 0.3  # s: a horizon


@pytest.mark.realtime
@pytest.mark.parametrize("fault", ["killed", "hung"])
def test_a_planner_that_dies_or_hangs_is_a_fault_in_one_line(trot_inputs, fault):
    config = trot_inputs["scenario"].controller.mpc
    process = _planner_process(trot_inputs)
    try:
        system = AsynchronousMpc(process, config, PERIOD)
        simulator = Simulator(system, _fixed_context(system, trot_inputs, 1.2))
        simulator.set_target_realtime_rate(1.0)
        simulator.Initialize()
        simulator.AdvanceTo(1.3)
        assert _link(system, simulator.get_context()).fault() == PlannerFault.NONE
        os.kill(process.pid, signal.SIGKILL if fault == "killed" else signal.SIGSTOP)
        horizon = config.horizon * GaitTimingVector(trot_inputs["gait_timing"]).mpc_step()
        simulator.AdvanceTo(1.3 + horizon + 0.1)
        context = simulator.get_context()
        message = system.GetOutputPort("planner_fault").Eval(context)
        if fault == "killed":
            assert _link(system, context).fault() == PlannerFault.STOPPED
            assert message == f"the MPC planner process has stopped (exit code {-signal.SIGKILL})"
        else:
            assert _link(system, context).fault() == PlannerFault.NO_PLAN
            assert message.startswith(f"no MPC plan within a horizon ({horizon:.3f} s) of the one asked for at t = ")
        # no plan asked for after the fault
        requested = _link(system, context).requested()
        simulator.AdvanceTo(context.get_time() + 0.1)
        assert _link(system, simulator.get_context()).requested() == requested
    finally:
        if fault == "hung":
            os.kill(process.pid, signal.SIGCONT)
        process.close()


def test_a_planner_that_cannot_start_says_why_in_one_line(trot_inputs):
    config = dataclasses.replace(trot_inputs["scenario"].controller.mpc, horizon=0)
    arguments = (trot_inputs["description"], trot_inputs["body"], config, None)
    with pytest.raises(PlannerStopped, match=r"^MPC planner process: ValueError: mpc\.horizon[^\n]*$"):
        PlannerProcess(ForcePlanUpdate, arguments, 10)


@pytest.mark.realtime
def test_a_robot_whose_planner_dies_is_damped_then_leaves_motor_mode(caplog):
    scenario = load_scenario(SCENARIOS_DIR / "hardware_trot.yaml")
    scenario.duration = 6.0
    rig = build_diagram(scenario, hardware=True, emulate=True)
    rig.station.legs.supervisor.limits.damping_duration = 0.3
    planner = rig.controller.mpc.planner

    def kill_the_planner(t, duration, timing, status):
        if t >= 2.5 and planner.exit_code is None:
            os.kill(planner.pid, signal.SIGKILL)

    with caplog.at_level("ERROR", logger="cheetah3.safety"):
        run = run_diagram(rig, progress=kill_the_planner)
    # trotting until the kill (a damped robot sinks to the ground after it)
    assert run.duration < 4.0 and (run.time_of_fall is None or run.time_of_fall >= 2.5)
    assert run.hardware["supervisor_state"] == SupervisorState.STOPPED.value
    assert run.hardware["supervisor_fault"] == f"the MPC planner process has stopped (exit code {-signal.SIGKILL})"
    faults = [record.getMessage() for record in caplog.records if "safety fault" in record.getMessage()]
    assert len(faults) == 1 and "MPC planner" in faults[0]
    motors = [motor for board in rig.station.rig.boards for motor in board.motors.values()]
    assert len(motors) == 12 and not any(motor.motor_mode for motor in motors)
    # it trotted on the planner's plans until then
    step = MpcPlanVector(run.signals["plan"][-1]).step()
    assert run.mpc_totals["planner"]["delivered"] >= 0.9 * 2.5 / step
