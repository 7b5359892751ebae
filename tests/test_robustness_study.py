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
