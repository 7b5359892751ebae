"""Where the MPC plans is one setting, controller.mpc.planner, honoured alike
by `simulate` and `hardware`: in the loop (ConvexMpc, with the reference and
footstep systems feeding it) or in a planner process (AsynchronousMpc, which
makes its reference and footholds itself, so the diagram has neither); a
simulated hand-over latency is for the MPC in the loop, and with a planner
process it is a one-line error."""

import pytest

from cheetah3.controller.asynchronous_mpc import AsynchronousMpc
from cheetah3.controller.convex_mpc import ConvexMpc
from cheetah3.diagrams.metrics import compute_metrics
from cheetah3.diagrams.runner import build_diagram, run_diagram
from cheetah3.diagrams.scenario import ScenarioError, parse_scenario

TROT = """
duration: {duration}
controller: {{mpc: {{planner: {planner}, latency: {latency}}}}}
commands:
  - {{time: 0.0, gait: stand}}
  - {{time: 0.5, gait: trot, vx: 0.5}}
"""


def _scenario(planner: str, latency: float = 0.0, duration: float = 2.0):
    return parse_scenario(TROT.format(planner=planner, latency=latency, duration=duration))


def _controller_systems(run) -> set[str]:
    return {system.get_name() for system in run.controller.diagram.GetSystems()}


def test_a_latency_with_a_planner_process_is_one_line_naming_it():
    with pytest.raises(ScenarioError, match=r"controller\.mpc\.latency: a simulated hand-over \(0\.03 s\)") as error:
        _scenario("process", latency=0.03)
    assert "\n" not in str(error.value)
    with pytest.raises(ScenarioError, match=r"controller\.mpc\.planner: unknown value 'thread'"):
        _scenario("thread")


def test_in_the_loop_the_mpc_reads_the_reference_and_footstep_systems():
    run = build_diagram(_scenario("in_loop", latency=0.03))
    try:
        assert isinstance(run.controller.mpc, ConvexMpc)
        assert {"reference", "footstep_planner", "plan_handover"} <= _controller_systems(run)
    finally:
        run.close()


@pytest.mark.realtime  # the process's plans come by the wall clock
def test_simulate_honours_a_planner_process_and_wires_nothing_it_does_not_read():
    run = build_diagram(_scenario("process"))
    try:
        assert isinstance(run.controller.mpc, AsynchronousMpc)
        systems = _controller_systems(run)
        assert "reference" not in systems and "footstep_planner" not in systems
        scenario = _scenario("process")
        metrics = compute_metrics(scenario, run_diagram(run))
    finally:
        run.close()
    # it trotted on the process's plans, each accounted for (one may be in flight at the end)
    assert not metrics["fell"] and metrics["final_position"][0] > 0.3
    planner = metrics["mpc_planner"]
    assert planner["requested"] - 1 <= planner["delivered"] + planner["dropped"] <= planner["requested"]
    assert planner["delivered"] >= 0.5 * planner["requested"] > 10
