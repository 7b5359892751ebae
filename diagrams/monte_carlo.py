"""Drake's own Monte Carlo on one built diagram: each trial a fresh context
of the same diagram, its random state (the sensors' noise, kicks drawn per
run) from its own generator, run by pydrake's RandomSimulation or
MonteCarloSimulation. Possible because a run is a function of its context:
the diagram's default state is the scenario's start and nothing on a
system's attributes changes as it runs.

    run = build_diagram(scenario)
    outcome = random_trial(run, seed=7)             # one trial, a ScenarioRun
    trials = monte_carlo_trials(run, 8, seed=7)     # eight, with their generators

A trial is reproduced by RandomSimulation from its generator's snapshot
(MonteCarloTrial.generator), or by random_trial from its seed.
"""

from __future__ import annotations

import dataclasses
import time

from pydrake.common import RandomGenerator
from pydrake.systems.analysis import MonteCarloSimulation, RandomSimulation, Simulator

from cheetah3.diagrams.runner import RunDiagram, ScenarioRun, recorded_run


@dataclasses.dataclass
class MonteCarloTrial:
    """One trial: the generator it started from and what it recorded."""

    generator: RandomGenerator
    run: ScenarioRun


class _Trials:
    """Drake's simulator factory and output function for one built diagram,
    keeping each trial's record (Drake's output is one number: 1 if the
    robot fell, else 0)."""

    def __init__(self, run: RunDiagram):
        self.run = run
        self.records: list[ScenarioRun] = []
        self._start = 0.0

    def make_simulator(self, generator: RandomGenerator) -> Simulator:
        self._start = time.perf_counter()
        return Simulator(self.run.diagram)

    def output(self, system, context) -> float:
        record = recorded_run(self.run, context, time.perf_counter() - self._start)
        self.records.append(record)
        return float(record.fell)


def random_trial(run: RunDiagram, seed: int | RandomGenerator) -> ScenarioRun:
    """One trial of the run's diagram over the scenario's duration by
    Drake's RandomSimulation, its random state drawn from `seed` (an int,
    or a generator such as a MonteCarloTrial's, which the trial consumes)."""
    trials = _Trials(run)
    generator = RandomGenerator(seed) if isinstance(seed, int) else seed
    RandomSimulation(trials.make_simulator, trials.output, run.scenario.duration, generator)
    return trials.records[0]


def monte_carlo_trials(run: RunDiagram, num_samples: int, seed: int) -> list[MonteCarloTrial]:
    """`num_samples` trials of the run's diagram by Drake's
    MonteCarloSimulation (one after another, as pydrake runs it), the
    generator seeded with `seed`."""
    trials = _Trials(run)
    results = MonteCarloSimulation(
        make_simulator=trials.make_simulator,
        output=trials.output,
        final_time=run.scenario.duration,
        num_samples=num_samples,
        generator=RandomGenerator(seed),
    )
    return [MonteCarloTrial(result.generator_snapshot, record) for result, record in zip(results, trials.records)]
