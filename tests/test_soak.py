"""The soak's short version (analysis/soak.py): every gait of the paper in
turn, twice, on the estimator, 2 s a gait."""

import pytest

from analysis.soak import GAIT_CYCLE, run_soak

pytestmark = pytest.mark.closed_loop


def test_every_gait_in_turn_twice_stays_up_finite_and_flat_in_memory():
    result = run_soak(cycles=2, segment=2.0, estimator=True)
    paper = {"stand", "trot", "flying_trot", "pace", "bound", "gallop", "pronk", "three_legged"}
    assert {gait for gait, _ in GAIT_CYCLE} >= paper
    assert result.fell_at is None and result.simulated == pytest.approx(2 * len(GAIT_CYCLE) * 2.0)
    assert result.finite
    # the first cycle builds each gait's MPC programs; the second adds nothing that stays
    assert result.memory[1] - result.memory[0] < 2.0  # MB
