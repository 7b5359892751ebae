"""The soak's short version (analysis/soak.py, through its command line):
every gait of the paper in turn, twice, on the estimator, 2 s a gait."""

import re

import pytest

from analysis import soak
from analysis.soak import GAIT_CYCLE

pytestmark = pytest.mark.closed_loop


def test_every_gait_in_turn_twice_stays_up_finite_and_flat_in_memory(capsys):
    result = soak.main(["--cycles", "2", "--segment", "2"])
    paper = {"stand", "trot", "flying_trot", "pace", "bound", "gallop", "pronk", "three_legged"}
    assert {gait for gait, _ in GAIT_CYCLE} >= paper
    assert result.fell_at is None and result.simulated == pytest.approx(2 * len(GAIT_CYCLE) * 2.0)
    assert result.finite
    # the first cycle builds each gait's MPC programs; the second adds nothing that stays
    assert len(result.memory) == 2 and result.memory[1] - result.memory[0] < 2.0  # MB
    lines = capsys.readouterr().out.splitlines()
    assert [line.split(":")[0].strip() for line in lines[:2]] == ["cycle 1", "cycle 2"]
    summary = f"soak: {2 * len(GAIT_CYCLE) * 2} s simulated (2 cycles of {len(GAIT_CYCLE)} gaits) in "
    assert lines[-1].startswith(summary) and "; fell: False; all states finite: True; memory " in lines[-1]
    assert re.search(r"memory \d+\.\d -> \d+\.\d MB \([-+]\d+\.\d\d MB per simulated minute", lines[-1])
