"""The MPC's plans handed to the leg controller `latency` after their
sample instant: which plan is in use when, and the trot on the estimator
still walking with the plans a few MPC steps late."""

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder, LeafSystem
from pydrake.systems.primitives import LogVectorOutput

from cheetah3.controller.plan_handover import PlanHandover
from cheetah3.diagrams import SCENARIOS_DIR
from cheetah3.diagrams.runner import build_diagram, run_diagram
from cheetah3.diagrams.scenario import load_scenario
from cheetah3.signals import MpcPlanVector

pytestmark = pytest.mark.closed_loop

HORIZON = 4
PERIOD = 0.001


class TimedPlans(LeafSystem):
    """A plan every `every` seconds, stamped with its sample instant, its
    forces all equal to that stamp (a state, as the MPC's plan is)."""

    def __init__(self, every: float):
        super().__init__()
        self._plan = self.DeclareDiscreteState(MpcPlanVector.size(HORIZON))
        self.DeclarePeriodicDiscreteUpdateEvent(every, 0.0, self._plan_now)
        self.DeclareInitializationDiscreteUpdateEvent(self._plan_now)
        self.DeclareStateOutputPort("plan", self._plan)

    def _plan_now(self, context, discrete_state):
        plan = MpcPlanVector(discrete_state.get_mutable_value(self._plan))
        plan.set_time(context.get_time())
        plan.set_step(0.01)
        plan.set_forces(context.get_time())


def _in_use(latency: float, every: float, until: float) -> tuple[np.ndarray, np.ndarray]:
    builder = DiagramBuilder()
    plans = builder.AddSystem(TimedPlans(every))
    handover = builder.AddSystem(PlanHandover(HORIZON, latency, PERIOD))
    builder.Connect(plans.get_output_port(), handover.get_input_port())
    logger = LogVectorOutput(handover.get_output_port(), builder, PERIOD)
    simulator = Simulator(builder.Build())
    simulator.AdvanceTo(until)
    log = logger.FindLog(simulator.get_context())
    return log.sample_times(), log.data()[MpcPlanVector.slice("time", HORIZON)].ravel()


@pytest.mark.parametrize("latency", [0.005, 0.025, 0.06])
def test_a_plan_is_in_use_from_its_sample_time_plus_the_latency(latency):
    times, stamps = _in_use(latency, every=0.01, until=0.2)
    for t, stamp in zip(times, stamps):
        # what the leg controller reads at its tick t (the handover's state
        # of the tick before): the newest plan sampled by t - latency
        newest = np.floor((t - max(latency, 2 * PERIOD)) / 0.01 + 1e-9) * 0.01
        assert stamp == pytest.approx(max(newest, 0.0), abs=1e-12), t


def test_plans_faster_than_the_latency_are_all_in_flight_at_once():
    """A plan every tick, 25 ms late: 25 in flight, none lost."""
    times, stamps = _in_use(0.025, every=PERIOD, until=0.1)
    late = times > 0.03
    np.testing.assert_allclose(stamps[late], times[late] - 0.025, atol=1e-9)


def test_a_handover_needs_a_latency():
    with pytest.raises(ValueError, match="mpc.latency"):
        PlanHandover(HORIZON, 0.0, PERIOD)


def test_the_trot_walks_with_plans_20_ms_late():
    scenario = load_scenario(SCENARIOS_DIR / "trot.yaml")
    scenario.duration = 3.0
    scenario.controller.mpc.latency = 0.02
    run = build_diagram(scenario)
    assert run.diagram.GetSubsystemByName("controller").GetSubsystemByName("plan_handover").latency == 0.02
    result = run_diagram(run)
    assert not result.fell
    command = scenario.commands[-1].vx
    walked = result.robot_states[-1][4] - result.robot_states[0][4]
    assert walked > 0.5 * command * (scenario.duration - scenario.commands[1].time)
