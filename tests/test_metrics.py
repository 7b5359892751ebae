"""metrics.json's rates (diagrams/metrics.py): the yaw rate is the
heading's, d(yaw)/dt (body_motion's `yaw_rate`, `mean_yaw_rate` over the
final window, `rms_yaw_rate_error` against the command); the angular
velocity about the world's z axis is omega_z (body_motion's `omega_z`,
`mean_omega_z`), which differs from it while the body rolls and pitches out
of phase (a gallop)."""

import numpy as np
import pytest
from pydrake.math import RollPitchYaw

from cheetah3.controller.convex_mpc import MpcSolveRecord
from cheetah3.diagrams.metrics import body_motion, compute_metrics
from cheetah3.diagrams.runner import ScenarioRun
from cheetah3.diagrams.scenario import parse_scenario
from cheetah3.robot.robot_state import ANGULAR_VELOCITY, POSITION, QUATERNION, ROBOT_STATE_SIZE

DURATION = 6.0
STEP = 0.002  # s between samples
TILT = 0.2  # rad: the roll's and the pitch's amplitude
FREQUENCY = 2.0  # Hz: the gait's


def _run(heading_rate: float) -> ScenarioRun:
    """A body turning at `heading_rate` (rad/s) from yaw 3 rad (so that the
    yaw wraps at pi) while it rolls as TILT sin(wt) and pitches as
    TILT cos(wt): its omega_z = d(yaw)/dt - d(roll)/dt sin(pitch) averages
    about heading_rate - TILT^2 w / 2 over a cycle."""
    times = np.arange(0.0, DURATION + 1e-9, STEP)
    w = 2 * np.pi * FREQUENCY
    states = np.zeros((len(times), ROBOT_STATE_SIZE))
    for row, t in zip(states, times):
        rpy = RollPitchYaw(TILT * np.sin(w * t), TILT * np.cos(w * t), 3.0 + heading_rate * t)
        rates = np.array([TILT * w * np.cos(w * t), -TILT * w * np.sin(w * t), heading_rate])
        row[QUATERNION] = rpy.ToQuaternion().wxyz()
        row[POSITION] = [0.0, 0.0, 0.45]
        row[ANGULAR_VELOCITY] = rpy.CalcAngularVelocityInParentFromRpyDt(rates)
    command = np.zeros((len(times), 4))
    command[:, 2], command[:, 3] = heading_rate, 0.45
    return ScenarioRun(
        times=times,
        robot_states=states,
        signals={"command": command},
        contact_times=times,
        contact_forces=np.zeros((len(times), 4, 3)),
        contact_points=np.zeros((len(times), 4, 3)),
        mpc_records=[MpcSolveRecord(time=0.0, solve_time=1e-3, status=0, num_variables=12)],
        fell=False,
        time_of_fall=None,
        duration=DURATION,
        wall_time=1.0,
        mpc_totals={"updates": 1, "failures": 0, "non_finite": 0, "max_solve_time": 1e-3},
    )


@pytest.mark.parametrize("heading_rate", [0.0, 0.5])
def test_mean_yaw_rate_is_the_headings_rate_not_omega_z(heading_rate):
    scenario = parse_scenario(
        f"duration: {DURATION}\ncommands: [{{time: 0.0, gait: trot}}, {{time: 1.0, gait: trot, "
        f"yaw_rate: {heading_rate}}}]\n"
    )
    metrics = compute_metrics(scenario, _run(heading_rate))
    expected_omega_z = heading_rate - 0.5 * TILT**2 * 2 * np.pi * FREQUENCY  # -0.25 rad/s below it
    assert metrics["mean_yaw_rate"] == pytest.approx(heading_rate, abs=1e-3)
    assert metrics["mean_omega_z"] == pytest.approx(expected_omega_z, abs=0.01)
    assert metrics["mean_yaw_rate"] - metrics["mean_omega_z"] > 0.2
    # the heading's rate, not omega_z, against the commanded yaw rate from 1 s on
    assert metrics["rms_yaw_rate_error"] < 1e-3
    turning = metrics["segments"][1]
    assert turning["mean_yaw_rate"] == pytest.approx(heading_rate, abs=1e-3)
    assert turning["mean_omega_z"] == pytest.approx(expected_omega_z, abs=0.01)


def test_the_per_sample_yaw_rate_is_the_headings_and_omega_z_the_angular_velocity():
    """body_motion, which the plots, the recording and the gait envelope
    read: `yaw_rate` d(yaw)/dt at every sample (0.5 rad/s), while omega_z =
    d(yaw)/dt - d(roll)/dt sin(pitch) dips below it twice a cycle, by up to
    TILT w sin(TILT) = 0.50 rad/s, to 0 rad/s."""
    run = _run(0.5)
    motion = body_motion(run)
    assert set(motion) == {"time", "roll", "pitch", "yaw", "vx", "vy", "yaw_rate", "omega_z", "height"}
    np.testing.assert_allclose(motion["yaw_rate"], 0.5, atol=1e-4)
    w = 2 * np.pi * FREQUENCY
    t = motion["time"]
    tilt_term = TILT * w * np.cos(w * t) * np.sin(TILT * np.cos(w * t))  # d(roll)/dt sin(pitch)
    np.testing.assert_allclose(motion["omega_z"], 0.5 - tilt_term, atol=1e-9)
    assert np.max(motion["omega_z"]) == pytest.approx(0.5, abs=1e-4)
    assert np.min(motion["omega_z"]) == pytest.approx(0.5 - TILT * w * np.sin(TILT), abs=1e-3)  # 0.0008 rad/s


def test_a_segment_as_long_as_its_settling_time_has_every_rate():
    """A segment of exactly SETTLE_TIME (the gallop's 2.5 to 3.5 s) keeps one
    sample of steady state: its means, the yaw rates included, are numbers
    (the command line prints them)."""
    scenario = parse_scenario(
        f"duration: {DURATION}\ncommands: [{{time: 0.0, gait: trot}}, {{time: 2.5, gait: gallop}}, "
        f"{{time: 3.5, gait: gallop, yaw_rate: 0.5}}]\n"
    )
    short = compute_metrics(scenario, _run(0.5))["segments"][1]
    assert short["end"] - short["start"] == pytest.approx(1.0)
    for name in ("mean_vx", "mean_vy", "mean_yaw_rate", "mean_omega_z", "mean_height"):
        assert isinstance(short[name], float), name
    assert short["mean_yaw_rate"] == pytest.approx(0.5, abs=1e-6)
