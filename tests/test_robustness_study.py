"""The robustness study's bookkeeping: its trials, intervals, verdicts and
the search for each kind's largest passing level (the study itself runs as
analysis/robustness.py)."""

import numpy as np
import pandas as pd
import pytest
import yaml

from analysis import robustness
from analysis.robustness import KIND_BY_NAME, LevelSearch, level_verdict, trial_point, wilson_interval
from analysis.sweep import apply_point, diagram_key
from cheetah3.diagrams.scenario import parse_scenario

pytestmark = pytest.mark.closed_loop


def test_wilson_interval():
    assert wilson_interval(6, 6) == pytest.approx((0.61, 1.0), abs=0.01)
    low, high = wilson_interval(0, 10)
    assert low == 0.0 and high == pytest.approx(0.28, abs=0.01)
    low, high = wilson_interval(19, 20)
    assert low < 0.95 < high


def test_a_level_passes_at_35_clean_trials_or_55_with_one_failure():
    assert level_verdict(34, 34) == "open" and level_verdict(35, 35) == "pass"
    assert level_verdict(41, 42) == "open" and level_verdict(54, 55) == "pass"
    assert level_verdict(5, 7) == "fail"  # two failures: even 56 trials cannot lift it to 0.9
    assert level_verdict(0, 0) == "open"


@pytest.mark.parametrize("name", list(KIND_BY_NAME))
def test_every_trial_is_a_valid_scenario_with_its_own_draws(name):
    kind = KIND_BY_NAME[name]
    base = yaml.safe_load(robustness.BASE)
    level = kind.levels[-1]
    first, again, other = trial_point(kind, level, 0), trial_point(kind, level, 0), trial_point(kind, level, 1)
    assert first == again and first != other
    assert first["sensors.seed"] != other["sensors.seed"]
    scenario = parse_scenario(yaml.safe_dump(apply_point(base, first)), "trial")
    assert scenario.sensors.seed == first["sensors.seed"]


def test_the_draws_set_the_level():
    kick = trial_point(KIND_BY_NAME["kick_lateral"], 100.0, 3)
    force = kick["disturbances.0.force"]
    assert force[0] == 0.0 and abs(force[1]) == pytest.approx(1000.0)  # 100 N s over 0.1 s
    # its time and direction drawn per trial from its seed, in the context
    assert kick["disturbances.0.time_window"] == [2.0, 4.0] and kick["disturbances.0.random_direction"]
    assert diagram_key(kick) == diagram_key(trial_point(KIND_BY_NAME["kick_lateral"], 100.0, 4))
    rough = KIND_BY_NAME["rough"]
    assert diagram_key(trial_point(rough, 0.04, 0)) != diagram_key(trial_point(rough, 0.04, 1))
    offset = trial_point(KIND_BY_NAME["payload_offset"], 0.2, 0)
    assert np.hypot(*offset["payload.position"][:2]) == pytest.approx(0.2, abs=1e-3)
    friction = trial_point(KIND_BY_NAME["friction"], 0.3, 0)
    assert friction["commands.1.vy"] == friction["commands.2.vy"] and friction["commands.2.vx"] == 1.0


def _search_against(threshold: int, kind_name: str = "rough") -> LevelSearch:
    """Runs the search on a robot that succeeds at every level up to
    `threshold` (an index) and fails two trials of every batch above it."""
    kind = KIND_BY_NAME[kind_name]
    search = LevelSearch(kind, {})
    for _ in range(200):
        index = search.level_to_try()
        if index is None:
            return search
        successes, trials = search.outcomes.get(index, (0, 0))
        ok = robustness.BATCH if index <= threshold else robustness.BATCH - 2
        search.outcomes[index] = (successes + ok, trials + robustness.BATCH)
    raise AssertionError("the search did not settle")


@pytest.mark.parametrize("threshold", [-1, 0, 1, 2, 3, 5])
def test_the_search_finds_the_largest_passing_level(threshold):
    search = _search_against(threshold)
    levels = search.kind.levels
    assert search.largest_passing() == (levels[threshold] if threshold >= 0 else None)
    assert search.first_failing() == (levels[threshold + 1] if threshold + 1 < len(levels) else None)
    # the levels that pass were shown with at least 35 trials each
    assert all(trials >= 35 for successes, trials in search.outcomes.values() if successes == trials)


def test_a_trial_succeeds_when_it_walks_on_at_its_command():
    row = {"fell": False, "last_segment_vx": 0.4, "last_segment_vy": 0.1}
    assert robustness.trial_succeeded(pd.Series(row))
    assert not robustness.trial_succeeded(pd.Series({**row, "fell": True}))
    assert not robustness.trial_succeeded(pd.Series({**row, "last_segment_vy": 0.3}))
    friction = pd.Series({**row, "commands.2.vx": 1.0, "commands.2.vy": 0.1})
    assert not robustness.trial_succeeded(friction)  # 0.4 m/s against a 1 m/s command
