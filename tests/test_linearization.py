"""The analysis build: Drake's Linearize of the full MultibodyPlant standing
under the stance controller agrees with finite differences, and the
linearisation has the neutral modes it must have."""

import numpy as np
import pytest

from diagrams.linearization import finite_difference_column, linearize_standing, make_standing_analysis, settle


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
