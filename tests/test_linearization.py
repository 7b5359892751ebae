"""The analysis build: Drake's Linearize of the full MultibodyPlant standing
under the stance controller agrees with finite differences, and the
linearisation has the neutral modes it must have."""

import numpy as np
import pytest

from analysis.stability import flip_boundary, flip_mode, standing_feet, standing_roll_growth
from cheetah3.controller_config import TABLE_ONE_STATE_WEIGHTS, MpcConfig
from cheetah3.diagrams.linearization import (
    finite_difference_column,
    linearize_standing,
    linearize_with_force_input,
    make_standing_analysis,
    sampled_data_closed_loop,
    settle,
)
from cheetah3.mpc.lumped_body import LumpedBody


@pytest.fixture(scope="module")
def standing(description):
    analysis = make_standing_analysis(description)
    context = settle(analysis, 1.5)
    return analysis, context, linearize_standing(analysis, context)


def test_the_settled_robot_stands(standing):
    analysis, context, _ = standing
    q = analysis.plant.GetPositions(analysis.plant.GetMyContextFromRoot(context))
    assert q[5] == pytest.approx(0.45, abs=0.01)
    assert np.max(np.abs(q[0:3])) < np.radians(1.0)


def test_linearisation_matches_finite_differences(standing):
    analysis, context, linear = standing
    A = linear.A()
    assert A.shape == (36, 36)
    for column in (0, 1, 3, 5, 7, 14, 18, 19, 23, 30):
        fd = finite_difference_column(analysis, context, column)
        scale = max(np.max(np.abs(fd)), 1e-12)
        np.testing.assert_allclose(A[:, column], fd, atol=1e-6 * scale, err_msg=f"column {column}")


def test_horizontal_position_is_neutral(standing):
    _, _, linear = standing
    A = linear.A()
    # x and y do not enter the dynamics: their columns are unit vectors.
    for index in (3, 4):
        expected = np.zeros(36)
        expected[index] = 1.0
        np.testing.assert_allclose(A[:, index], expected, atol=1e-9)


@pytest.fixture(scope="module")
def force_linearization(description):
    analysis = make_standing_analysis(description, force_input=True)
    context = settle(analysis, 1.5)
    return analysis, linearize_with_force_input(analysis, context), linearize_standing(analysis, context).A()


def test_sampled_data_loop_at_the_plant_step_is_the_linearised_closed_loop(force_linearization):
    analysis, linear, closed = force_linearization
    assert linear.B.shape == (36, 12) and linear.C.shape == (13, 36)
    np.testing.assert_allclose(sampled_data_closed_loop(linear, analysis.gain, 0.001), closed, atol=1e-9)
    with pytest.raises(ValueError, match="not a multiple of the plant step"):
        sampled_data_closed_loop(linear, analysis.gain, 0.0335)


def test_table_one_weights_lose_standing_stability_past_67_ms_and_simulation_agrees(description, force_linearization):
    _, linear, _ = force_linearization
    body = LumpedBody.from_model(description, MpcConfig())
    feet = standing_feet(description, body)
    weights = TABLE_ONE_STATE_WEIGHTS
    assert flip_mode(linear, body, feet, 50, 10, weights) > -0.8
    assert flip_mode(linear, body, feet, 100, 10, weights) < -1.3
    assert flip_boundary(linear, body, feet, 10, 50, 100, weights) == pytest.approx(67, abs=2)
    # the simulated robot: the roll sway after a push dies out at 50 ms and grows at 90 ms
    growth, fell, _ = standing_roll_growth(50, 10, state_weights=weights)
    assert growth < 1.0 and not fell
    growth, fell, _ = standing_roll_growth(90, 10, state_weights=weights)
    assert growth > 2.0 or fell


def test_default_weights_lose_standing_stability_past_92_ms_and_simulation_agrees(description, force_linearization):
    _, linear, _ = force_linearization
    body = LumpedBody.from_model(description, MpcConfig())
    feet = standing_feet(description, body)
    assert flip_mode(linear, body, feet, 50, 10) > -0.95  # the pronk's step, inside the circle
    # roll 5 alone (omega_x 0) loses it past 43 ms; the roll-rate weight (0.05) moves that out
    no_roll_rate = list(MpcConfig().state_weights)
    no_roll_rate[6] = 0.0
    assert flip_boundary(linear, body, feet, 10, 20, 100, no_roll_rate) == pytest.approx(43, abs=2)
    assert flip_boundary(linear, body, feet, 10, 20, 120) == pytest.approx(92, abs=2)
    # the simulated robot: the roll sway after a push dies out at 50 ms and grows at 120 ms
    growth, fell, _ = standing_roll_growth(50, 10)
    assert growth < 1.0 and not fell
    growth, fell, _ = standing_roll_growth(120, 10)
    assert growth > 2.0 or fell
