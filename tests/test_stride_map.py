"""The stride-map machinery held to cases with known answers: a linear
periodic system whose monodromy matrix is known in closed form, with an
affine forcing (its fixed point known too) and a neutral coordinate."""

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.linalg import expm

from analysis.stride_map import return_map_jacobian, stride_map

pytestmark = pytest.mark.closed_loop

PERIOD = 0.4
# x' = A(t) x + b(t), A piecewise constant over the two halves of the cycle
# (a stance and a flight, say): the monodromy matrix is
# expm(A2 T/2) expm(A1 T/2)
# (multipliers 1.137 and 0.534: an unstable orbit, real modes)
A1 = np.array([[0.0, 1.0, 0.0], [-2.0, -3.0, 0.0], [1.0, 0.0, 0.0]])
A2 = np.array([[0.0, 1.0, 0.0], [3.0, 0.5, 0.0], [0.5, 0.0, 0.0]])
B1 = np.array([0.0, 3.0, 0.0])
B2 = np.array([0.0, -1.0, 0.2])
NEUTRAL = (2,)  # the third coordinate (a position along the ground) enters nothing


def _one_cycle(x: np.ndarray) -> np.ndarray:
    """The return map by numerical integration of the ODE over one period."""

    def rates(t, y):
        return A1 @ y + B1 if t < PERIOD / 2 else A2 @ y + B2

    first = solve_ivp(rates, (0.0, PERIOD / 2), x, rtol=1e-12, atol=1e-12, method="DOP853").y[:, -1]
    return solve_ivp(rates, (PERIOD / 2, PERIOD), first, rtol=1e-12, atol=1e-12, method="DOP853").y[:, -1]


def _monodromy() -> np.ndarray:
    return expm(A2 * PERIOD / 2) @ expm(A1 * PERIOD / 2)


def test_the_multipliers_are_the_monodromy_matrixs_eigenvalues():
    result = stride_map(_one_cycle, np.zeros(3), neutral=NEUTRAL, step=1e-5)
    kept = [0, 1]
    expected = np.linalg.eigvals(_monodromy()[np.ix_(kept, kept)])
    np.testing.assert_allclose(np.sort_complex(result.multipliers), np.sort_complex(expected), atol=1e-7)
    np.testing.assert_allclose(result.jacobian, _monodromy()[np.ix_(kept, kept)], atol=1e-7)
    assert list(result.kept) == kept
    assert abs(result.dominant) == pytest.approx(np.max(np.abs(expected)), abs=1e-7)


def test_the_fixed_point_returns_and_is_the_closed_form_one():
    result = stride_map(_one_cycle, np.array([1.0, -1.0, 5.0]), neutral=NEUTRAL, step=1e-5)
    # x* = M x* + c on the kept coordinates, c the forced response from rest
    forced = _one_cycle(np.zeros(3))
    kept = [0, 1]
    monodromy = _monodromy()[np.ix_(kept, kept)]
    expected = np.linalg.solve(np.eye(2) - monodromy, forced[kept])
    np.testing.assert_allclose(result.fixed_point[kept], expected, atol=1e-8)
    np.testing.assert_allclose(_one_cycle(result.fixed_point)[kept], result.fixed_point[kept], atol=1e-8)
    assert result.fixed_point[2] == 5.0  # the neutral coordinate is left where it was


def test_a_neutral_coordinate_left_in_gives_the_multiplier_one_it_must():
    jacobian = return_map_jacobian(_one_cycle, np.zeros(3), [0, 1, 2], step=1e-5)
    multipliers = np.linalg.eigvals(jacobian)
    assert np.min(np.abs(multipliers - 1.0)) < 1e-7
    np.testing.assert_allclose(jacobian, _monodromy(), atol=1e-7)


def test_a_perturbation_along_the_dominant_mode_grows_by_the_dominant_multiplier():
    result = stride_map(_one_cycle, np.zeros(3), neutral=NEUTRAL, step=1e-5)
    assert result.dominant.real == pytest.approx(1.13657, abs=1e-5) and result.dominant.imag == 0.0
    mode = np.real(result.modes[:, 0])
    start = result.fixed_point.copy()
    start[result.kept] += 1e-3 * mode
    state = start
    for cycles in (1, 2, 3):
        state = _one_cycle(state)
        np.testing.assert_allclose(
            state[result.kept] - result.fixed_point[result.kept], 1.13657101**cycles * 1e-3 * mode, atol=1e-8
        )


def test_a_map_without_a_fixed_point_is_an_error():
    with pytest.raises(ValueError, match="did not converge"):
        stride_map(lambda x: x + 1.0, np.zeros(2), iterations=3)


def test_a_chord_step_beyond_its_bound_is_an_error_before_the_map_runs_there():
    """A map with no fixed point near the guess: the chord step would go
    1e6 away; with max_step the map is never run beyond it."""
    visited = []

    def shifted(x):
        visited.append(np.abs(x).max())
        return 1.000001 * x + 1.0  # its fixed point at -1e6

    with pytest.raises(ValueError, match="left the guess's region"):
        stride_map(shifted, np.zeros(2), step=1e-3, max_step=10.0)
    assert max(visited) <= 1e-3 + 1e-12


def test_the_second_mode_is_past_the_dominant_ones_conjugate():
    """A linear map with a turning mode (a complex pair of modulus 0.8)
    and a real one (0.5): the second mode is the real one, not the pair's
    other half; with real multipliers, the next one."""
    turning = 0.8 * np.array([[np.cos(0.3), -np.sin(0.3)], [np.sin(0.3), np.cos(0.3)]])
    jacobian = np.zeros((3, 3))
    jacobian[:2, :2], jacobian[2, 2] = turning, 0.5
    result = stride_map(lambda x: jacobian @ x, np.zeros(3), step=1e-5)
    assert abs(result.dominant) == pytest.approx(0.8, abs=1e-8)
    assert result.second_index == 2
    assert result.multipliers[result.second_index] == pytest.approx(0.5, abs=1e-8)
    real = stride_map(lambda x: np.diag([0.9, 0.6, 0.3]) @ x, np.zeros(3), step=1e-5)
    assert real.second_index == 1 and real.multipliers[1] == pytest.approx(0.6, abs=1e-8)
