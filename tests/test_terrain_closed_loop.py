"""Blind walking on terrain the controller is not told about: a 5 cm step
down (late touchdowns) on the estimator, and the stairs with debris (early
touchdowns and the ground plane)."""

import numpy as np
import pytest

from cheetah3.diagrams import SCENARIOS_DIR
from cheetah3.diagrams.runner import build_diagram, run_diagram
from cheetah3.diagrams.scenario import load_scenario

pytestmark = pytest.mark.closed_loop


def test_blind_step_down_lands_late_feet_without_a_fall():
    scenario = load_scenario(SCENARIOS_DIR / "step_down.yaml")
    scenario.state_source = "estimator"
    scenario.log_period = 0.001
    run = run_diagram(build_diagram(scenario))
    assert not run.fell
    count = min(len(run.signals["contact"]), len(run.signals["scheduled_contact"]))
    scheduled = run.signals["scheduled_contact"][:count] > 0.5
    detected = run.signals["contact"][:count] > 0.5
    late = scheduled & ~detected
    past_the_edge = run.robot_states[:count, 4] > 1.2
    assert late[past_the_edge].sum() >= 3  # leg-milliseconds of feet still going down past the edge
    assert late[run.times[:count] < 1.0].sum() <= 5  # on the level start, at most a millisecond or two
    # it walks on, at its height above the lower ground
    assert run.robot_states[-1, 4] > 3.5
    assert run.robot_states[-1, 6] == pytest.approx(0.45 - 0.05, abs=0.02)


def test_blind_stairs_with_debris_up_to_the_landing():
    scenario = load_scenario(SCENARIOS_DIR / "stairs.yaml")
    scenario.duration = 7.0
    run = run_diagram(build_diagram(scenario))
    assert not run.fell
    x, z = run.robot_states[-1, 4], run.robot_states[-1, 6]
    stairs = scenario.terrain.stairs
    top = stairs.steps * stairs.rise
    assert x > stairs.start + stairs.steps * stairs.tread - 0.3  # body over the top step
    assert z > top + 0.3  # standing on the top
    # the ground plane followed the stairs: its slope along x near the stairs' rise over tread
    slopes = run.signals["ground_plane"][:, 1]
    assert np.max(slopes) == pytest.approx(stairs.rise / stairs.tread, rel=0.35)
