"""The latency study's verdicts (the study itself runs as
analysis/latency_study.py): a latency holds when every seed stands and
keeps within 10 % of the speed, and the largest latency held is the last of
an unbroken run from zero."""

import pandas as pd
import pytest
import yaml

from analysis.latency_study import CASES, SEEDS, holds, largest_holding
from analysis.sweep import apply_point
from cheetah3.diagrams.scenario import parse_scenario

pytestmark = pytest.mark.closed_loop


def _table(outcomes: dict[float, list[tuple[bool, float]]]) -> pd.DataFrame:
    rows = [
        {"controller.mpc.latency": latency, "sensors.seed": seed, "fell": fell, "last_segment_vx": vx}
        for latency, seeds in outcomes.items()
        for seed, (fell, vx) in zip(SEEDS, seeds)
    ]
    return pd.DataFrame(rows)


def test_a_latency_holds_only_with_every_seed_up_and_on_speed():
    good = [(False, 1.0), (False, 0.95), (False, 1.08), (False, 0.91)]
    assert holds(_table({0.0: good}), 1.0)
    assert not holds(_table({0.0: good[:3] + [(True, 1.0)]}), 1.0)
    assert not holds(_table({0.0: good[:3] + [(False, 0.85)]}), 1.0)
    assert not holds(_table({0.0: good[:3]}), 1.0)  # a seed missing


def test_the_largest_latency_held_ends_at_the_first_that_fails():
    good, slow = [(False, 1.0)] * 4, [(False, 0.5)] * 4
    assert largest_holding(_table({0.0: good, 0.02: good, 0.04: slow, 0.06: good}), 1.0) == 0.02
    assert largest_holding(_table({0.0: slow, 0.02: good}), 1.0) is None


def test_every_case_is_a_valid_scenario_with_a_latency():
    for case in CASES:
        scenario = parse_scenario(
            yaml.safe_dump(apply_point(yaml.safe_load(case.scenario), {"controller.mpc.latency": 0.04})), case.name
        )
        assert scenario.controller.mpc.latency == 0.04
        assert scenario.commands[-1].vx == case.speed and scenario.commands[-1].time + 2.0 <= scenario.duration
