"""The long runs' short version (analysis/gait_envelope.py --long): every
gait at the top speed of its envelope for 10 s on the estimator, one sensor
seed: no fall, the speed held, roll and pitch within the paper's 10 degrees
except where the gait's own motion needs more (measured with seed 1: the
bound pitches 13 deg, all of it planned by its MPC (analysis/planned_pitch.py:
its plans pitch up to 16.5 deg), the 5 m/s gallop of the 30 rad/s legs rolls
and pitches 10 deg; the moving pronk, 15 deg before its MPC planned in 25 ms
steps, now pitches 6)."""

import pytest

from analysis.gait_envelope import STUDIES, TILT_LIMIT_DEG, long_run

pytestmark = pytest.mark.closed_loop

# gait -> (roll, pitch) limits (deg) where its motion needs more than the paper's 10
OWN_MOTION = {"bound": (10.0, 16.0), "gallop_30rad_s": (12.0, 12.0)}


@pytest.mark.parametrize("study", STUDIES, ids=[study.name for study in STUDIES])
def test_every_gait_holds_its_top_speed_for_10_s(study):
    speed = study.long_speeds[-1]
    result = long_run(study, speed, seed=1, seconds=10.0)
    assert not result["fell"]
    assert result["mean_vx"] == pytest.approx(speed, abs=max(0.15 * speed, 0.05))
    roll_limit, pitch_limit = OWN_MOTION.get(study.name, (TILT_LIMIT_DEG, TILT_LIMIT_DEG))
    assert result["max_roll_deg"] < roll_limit and result["max_pitch_deg"] < pitch_limit
