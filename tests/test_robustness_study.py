"""The Monte Carlo study's bookkeeping: its trial points and intervals (the
study itself runs as analysis/robustness.py)."""

import pytest

from analysis import robustness
from analysis.robustness import trial_points, wilson_interval
from analysis.sweep import apply_point


def test_wilson_interval():
    assert wilson_interval(6, 6) == pytest.approx((0.61, 1.0), abs=0.01)
    low, high = wilson_interval(0, 10)
    assert low == 0.0 and high == pytest.approx(0.28, abs=0.01)
    low, high = wilson_interval(19, 20)
    assert low < 0.95 < high


def test_trial_points_are_scenarios_with_stable_draws(monkeypatch):
    points = trial_points(3)
    conditions = [p["_condition"] for p in points]
    assert conditions.count("kick") == 3 * len(robustness.KICK_IMPULSES)
    kick = next(p for p in points if p["_condition"] == "kick" and p["_level"] == 100.0)
    force = kick["disturbances.0.force"]
    assert (force[0] ** 2 + force[1] ** 2) ** 0.5 == pytest.approx(1000.0, rel=1e-3)  # 100 N s over 0.1 s
    scenario = apply_point({"disturbances": [{"force": [0, 0, 0]}]}, kick)
    assert scenario["disturbances"][0]["force"] == force and "_trial" not in scenario
    # adding levels to one condition leaves every other draw unchanged
    monkeypatch.setattr(robustness, "FRICTIONS", [0.05] + robustness.FRICTIONS)
    again = trial_points(3)
    assert kick in again
    same_friction = [p for p in points if p["_condition"] == "friction" and p["_level"] == 0.3]
    assert all(p in again for p in same_friction)


def test_rough_ground_trials_draw_a_fresh_layout_each():
    rough = [p for p in trial_points(4) if p["_condition"] == "rough" and p["_level"] == 0.04]
    assert len(rough) == 4 and all(p["terrain.kind"] == "rough" for p in rough)
    assert len({p["terrain.rough.seed"] for p in rough}) == 4
    scenario = apply_point({"terrain": {"friction": 0.8}}, rough[0])
    assert scenario["terrain"] == {
        "friction": 0.8,
        "kind": "rough",
        "rough": {"amplitude": 0.04, "seed": rough[0]["terrain.rough.seed"]},
    }


def test_first_level_below_reads_the_direction_of_difficulty():
    rows = [
        ("kick", 60.0, 20, 20, 1.0, 0.8, 1.0),
        ("kick", 100.0, 18, 20, 0.9, 0.7, 1.0),
        ("kick", 150.0, 5, 20, 0.25, 0.1, 0.5),
        ("friction", 0.3, 10, 20, 0.5, 0.3, 0.7),
        ("friction", 0.4, 19, 20, 0.95, 0.76, 1.0),
        ("friction", 0.5, 20, 20, 1.0, 0.84, 1.0),
    ]
    assert robustness.first_level_below(rows, "kick") == 100.0
    assert robustness.first_level_below(rows, "friction") == 0.3
    assert robustness.first_level_below(rows, "payload") is None
