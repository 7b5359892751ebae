"""The soak's short version (analysis/soak.py, through its command line):
every gait of the paper in turn, twice, on the estimator, 2 s a gait."""

import math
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
    # checked every 50 ms: the largest upsets are the trot's after the gallop, bound and pronk (measured: roll
    # 16.2 deg, pitch 35.5 deg); the three-legged gait's return to the trot rolled 72 deg before its raised
    # foot swung down (which the old 1 s checks missed)
    assert math.degrees(result.max_roll) < 25.0 and math.degrees(result.max_pitch) < 45.0
    # the first cycle builds each gait's MPC programs; the second adds nothing that stays
    assert len(result.memory) == 2 and result.memory[1] - result.memory[0] < 2.0  # MB
    lines = capsys.readouterr().out.splitlines()
    assert [line.split(":")[0].strip() for line in lines[:2]] == ["cycle 1", "cycle 2"]
    summary = f"soak: {2 * len(GAIT_CYCLE) * 2} s simulated (2 cycles of {len(GAIT_CYCLE)} gaits) in "
    assert lines[-1].startswith(summary) and "; fell: False; largest roll " in lines[-1]
    assert "; all states finite: True; memory " in lines[-1]
    assert re.search(r"memory \d+\.\d -> \d+\.\d MB \([-+]\d+\.\d\d MB per simulated minute", lines[-1])
