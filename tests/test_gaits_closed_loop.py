"""Closed-loop runs of the paper's gaits, shortened: with the one set of
gains and weights of ControllerConfig, each gait holds its speed without a
fall. (The full-length runs and the speed envelope are in
analysis/gait_envelope.py.)"""

import numpy as np
import pytest

from cheetah3.diagrams import SCENARIOS_DIR
from cheetah3.diagrams.api import CommandSegment, Scenario
from cheetah3.diagrams.metrics import body_motion, compute_metrics
from cheetah3.diagrams.runner import build_diagram, run_diagram
from cheetah3.diagrams.scenario import load_scenario, parse_scenario

pytestmark = pytest.mark.closed_loop


def _simulate(scenario):
    run = run_diagram(build_diagram(scenario))
    return compute_metrics(scenario, run), run


def _shipped(name, duration, seed=None):
    scenario = load_scenario(SCENARIOS_DIR / f"{name}.yaml")
    scenario.duration = duration
    if seed is not None:
        scenario.sensors.seed = seed
    return _simulate(scenario)


def _window_mean(run, key, start, end):
    motion = body_motion(run)
    mask = (motion["time"] >= start) & (motion["time"] <= end)
    return float(np.mean(motion[key][mask]))


def _interval_means(run, key, start, end, length):
    """The means of body_motion's `key` over each `length` (s) from `start`
    to `end` (s): a whole time at speed, piece by piece (a drift shows where
    one mean over it would hide it)."""
    motion = body_motion(run)
    time = motion["time"]
    starts = np.arange(start, end - length + 1e-9, length)
    assert len(starts) > 0, f"no whole {length} s between {start} s and {end} s"
    return np.array([np.mean(motion[key][(time >= a) & (time <= a + length)]) for a in starts])


def _each_second(run, key, start):
    """The means of body_motion's `key` over each second from `start` (s)
    to the end of the run."""
    return _interval_means(run, key, start, run.duration, 1.0)


def test_flying_trot_at_1_7_m_per_s():
    metrics, run = _shipped("flying_trot", 5.0)  # 1.7 m/s commanded from 1.5 s, reached by 2.35 s
    assert not metrics["fell"]
    np.testing.assert_allclose(_each_second(run, "vx", 3.0), 1.7, rtol=0.1)
    assert np.degrees(max(metrics["max_abs_roll"], metrics["max_abs_pitch"])) < 15.0


@pytest.mark.parametrize("gait", ["flying_trot", "bound"])
def test_spins_in_place_at_180_deg_per_s(gait):
    scenario = parse_scenario(
        f"""
duration: 4.0
commands:
  - {{time: 0.0, gait: stand}}
  - {{time: 0.5, gait: {gait}}}
  - {{time: 1.0, gait: {gait}, yaw_rate: 3.1416}}
"""
    )
    metrics, run = _simulate(scenario)
    assert not metrics["fell"]
    # reached by 1.8 s (4 rad/s^2)
    np.testing.assert_allclose(_each_second(run, "yaw_rate", 2.0), np.pi, rtol=0.1)


@pytest.mark.parametrize(
    ("name", "speed", "at_speed", "duration"),
    [("pace", 1.0, 3.0, 5.0), ("bound", 2.5, 3.0, 5.0)],  # commanded from 1.5 s, reached by 2.0 and 2.75 s
)
def test_gait_holds_its_target_speed_straight_ahead(name, speed, at_speed, duration):
    metrics, run = _shipped(name, duration)
    assert not metrics["fell"]
    np.testing.assert_allclose(_each_second(run, "vx", at_speed), speed, rtol=0.1)
    assert np.all(np.abs(_each_second(run, "vy", at_speed)) < 0.1)


def test_trot_targets_of_the_paper():
    scenario = parse_scenario(
        """
duration: 12.0
command_limits: {acceleration: 1.0, yaw_acceleration: 6.0}
commands:
  - {time: 0.0, gait: trot}
  - {time: 0.5, gait: trot, vx: -1.0}
  - {time: 2.5, gait: trot, vx: 1.0}
  - {time: 5.0, gait: trot, vx: 1.2}
  - {time: 6.5, gait: trot, vy: 1.0}
  - {time: 9.0, gait: trot, yaw_rate: 2.8}
"""
    )
    metrics, run = _simulate(scenario)
    assert not metrics["fell"]
    motion = body_motion(run)
    t, vx = motion["time"], motion["vx"]
    # each command's whole time at speed, a quarter second at a time: from
    # when the 1 m/s^2 (6 rad/s^2) limit lets it be reached, plus a quarter
    # second, to the next command (measured: -1.02 to -0.99, 1.22 to 1.23,
    # 1.01 to 1.05 m/s, 2.79 to 2.92 rad/s)
    np.testing.assert_allclose(_interval_means(run, "vx", 1.75, 2.5, 0.25), -1.0, atol=0.1)
    # -1 -> 1 m/s: commanded from 2.5 s, reached within 2 s (the paper's Fig. 5)
    reached = t[(t > 2.5) & (vx > 0.9)]
    assert len(reached) > 0 and reached[0] - 2.5 < 2.0
    np.testing.assert_allclose(_interval_means(run, "vx", 5.25, 6.5, 0.25), 1.2, rtol=0.1)
    np.testing.assert_allclose(_interval_means(run, "vy", 7.75, 9.0, 0.25), 1.0, rtol=0.1)
    np.testing.assert_allclose(_interval_means(run, "yaw_rate", 10.0, 12.0, 0.25), 2.8, rtol=0.1)


def test_pronk_in_place():
    metrics, run = _shipped("pronk", 6.0)
    assert not metrics["fell"]
    late = run.times > 2.0
    heights = run.robot_states[late, 6]
    assert heights.max() - heights.min() > 0.12  # the body rises and falls by over 12 cm
    airborne = np.abs(run.contact_forces[run.contact_times > 2.0, :, 2]).sum(axis=1) < 1.0
    assert airborne.mean() > 0.5  # in flight most of each 0.5 s cycle
    assert np.linalg.norm(metrics["final_position"][:2]) < 0.3


def test_pronk_moving_holds_its_roll_and_pitch_on_the_estimator():
    """The moving pronk on the estimator: the sensors' noise excites roll, which
    grew from hop to hop (57 deg by 11 s, a fall at 20.6 s) until omega_x
    weighed 0.05 in Q; its pitch was 6 to 15 deg at 0.5 m/s until its MPC
    planned in 25 ms steps over 0.4 s (6 deg: analysis/gait_stride_maps.py,
    docs/studies/stride_maps.md); 12 s here, both within the paper's
    10 deg."""
    scenario = parse_scenario(
        """
duration: 12.0
commands:
  - {time: 0.0, gait: stand}
  - {time: 0.5, gait: pronk}
  - {time: 1.5, gait: pronk, vx: 0.5}
"""
    )
    metrics, run = _simulate(scenario)
    assert not metrics["fell"]
    assert np.degrees(metrics["max_abs_roll"]) < 10.0
    assert np.degrees(metrics["max_abs_pitch"]) < 10.0
    np.testing.assert_allclose(_each_second(run, "vx", 3.0), 0.5, rtol=0.15)  # reached by 1.75 s


def test_gait_transitions_while_moving():
    metrics, _ = _shipped("gait_transitions", 16.0)
    assert not metrics["fell"]
    moving = [segment for segment in metrics["segments"] if segment["command"]["vx"] == 1.0]
    assert [segment["gait"] for segment in moving] == ["trot", "flying_trot", "bound", "gallop", "trot"]
    for segment in moving:
        assert segment["mean_vx"] == pytest.approx(1.0, rel=0.1), segment["gait"]
    assert metrics["segments"][-1]["gait"] == "stand"
    assert np.degrees(max(metrics["max_abs_roll"], metrics["max_abs_pitch"])) < 25.0


def test_kick_recovery():
    metrics, run = _shipped("kick", 6.0)
    assert not metrics["fell"]
    motion = body_motion(run)
    after = motion["time"] > 2.9
    assert np.max(motion["vy"][after]) > 1.0  # pushed past 1 m/s sideways
    assert abs(_window_mean(run, "vy", 5.0, 6.0)) < 0.1  # and back to the commanded standstill
    # roll and pitch within the paper's 10 deg (8.7 and 7.8 deg measured)
    assert np.degrees(np.max(np.abs(motion["roll"][after]))) < 10.0
    assert np.degrees(np.max(np.abs(motion["pitch"][after]))) < 10.0


def test_gallop_at_3_m_per_s_holds_its_heading():
    # trot, gallop at 1 m/s, then the command ramps to 3 m/s by 5.5 s
    metrics, run = _shipped("gallop", 8.0)
    assert not metrics["fell"]
    np.testing.assert_allclose(_each_second(run, "vx", 6.0), 3.0, rtol=0.1)
    assert np.degrees(max(metrics["max_abs_roll"], metrics["max_abs_pitch"])) < 25.0
    # no yaw rate commanded: the heading stays within 6 deg of where it
    # started and has stopped turning at 3 m/s (the rotary gallop's roll
    # and pitch turn its Z-Y-X yaw by 0.05 rad/s at a zero omega_z; with the
    # reference's heading restarted at the measured yaw every plan it had
    # turned 0.13 rad by 8 s, at 0.03 rad/s and growing)
    heading_change = _window_mean(run, "yaw", 7.46, 8.0) - _window_mean(run, "yaw", 6.38, 6.92)  # 2 cycles each
    assert abs(_window_mean(run, "yaw", 7.46, 8.0)) < np.radians(6.0)
    assert abs(heading_change) / 1.08 < 0.01  # rad/s


@pytest.fixture(scope="module", params=[1, 2, 3, 4], ids=lambda seed: f"seed{seed}")
def gallop_at_6_m_per_s(request):
    """The shipped 6 m/s gallop on 30 rad/s legs (130 V), whole (14 s), on
    one sensor seed: (metrics, run)."""
    return _shipped("gallop_fast_legs", 14.0, seed=request.param)


def test_gallop_at_6_m_per_s_with_30_rad_per_s_legs(gallop_at_6_m_per_s):
    """The paper's simulation result: trot, gallop at 1 m/s, then the
    command ramps to 6 m/s by 8.5 s on legs twice as fast; the whole time at
    speed, 9 s to the end, on sensor seeds 1 to 4. Measured (the MPC's
    binding plans solved exactly by the core's active set): no fall; each
    second 6.017-6.119 m/s; |mean vy| 0.038-0.056 m/s; each second's heading
    within 2.1 deg; roll 12.4-13.6 deg, pitch 13.9-16.1 deg: the target of
    issue 35 (every second within 3 %, roll and pitch as on 9335f2c, at most
    13.7 and 20.4 deg). The roll's tail over sensor seeds 1 to 24 is as it
    was (the largest roll from 9 s: median 12.7 deg, 90th percentile 14.5,
    above 13.7 on 5 seeds, one collapse: seed 11, 20.8 deg and a second at
    4.86 m/s; with OSQP's plans where a bound binds, 12.9, 14.1, 4 and seed
    13; on 9335f2c 12.55, 16.4, 6 and none): any change to the plans draws
    these seeds anew. The excursions are a front stance foot alone with its
    knee at its torque limit (240 N m; the MPC asks f_max, 666 N, and the
    foot gives 500-550 N, then bounces) after a front double stance with
    unequal planned forces; the same knee saturates for about 11 ms in most
    cycles. Scaling a saturated stance leg's torques to keep the planned
    force's direction (two ways) and a lower f_max moved seeds 1 to 4 but
    not the tail over 48 seeds. Before the swing law's reference took the
    Coriolis and centripetal accelerations of the turning body's axes
    (cheetah3/swing_trajectory.hpp: InBodyFrame), the hind swing feet
    trailed their height by 2.8-3.1 cm from mid-swing and struck the ground
    at 85 % of the swing, still moving forward."""
    metrics, run = gallop_at_6_m_per_s
    assert not metrics["fell"]
    each_second = _each_second(run, "vx", 9.0)
    np.testing.assert_allclose(each_second, 6.0, rtol=0.03)
    assert np.mean(each_second) == pytest.approx(6.0, rel=0.03)
    motion = body_motion(run)
    at_speed = motion["time"] >= 9.0
    assert abs(np.mean(motion["vy"][at_speed])) <= 0.1
    # the heading each second (the rotary gallop's yaw swings about 5 deg
    # peak to peak within each 0.27 s cycle)
    assert np.degrees(np.max(np.abs(_each_second(run, "yaw", 9.0)))) < 5.0
    assert np.degrees(np.max(np.abs(motion["roll"][at_speed]))) <= 13.7
    assert np.degrees(np.max(np.abs(motion["pitch"][at_speed]))) <= 20.4


@pytest.mark.parametrize("seed", [1, 2])
def test_the_raised_foot_swings_down_from_the_three_legged_gait_into_the_trot(seed):
    """The soak's three-legged gait (front right held up) then the trot at
    0.4 m/s. Measured from 5 s (the three-legged cycle's end follows) to the
    end, sensor seeds 1 to 3: roll 1.3-1.5 deg, pitch 3.1-4.6 deg, each
    second from 6 s 0.406-0.409 m/s. Before the trot began half-way through
    its table (GaitClock: entry_phase), it began with the raised foot due on
    the ground at once: it came down too slowly to carry its share, the
    hind-left foot stood alone for a whole stance, and the body rolled 12.6-
    12.9 deg and pitched 24 deg here, and in the soak's run (after 26 s of
    other gaits) rolled to 72 deg and pitched to 47 deg (its 1 s checks
    missed it in the first cycle and saw a fall in the second)."""
    commands = [
        CommandSegment(0.0, "stand"),
        CommandSegment(0.5, "trot", vx=0.4),
        CommandSegment(2.5, "three_legged", vx=0.3),
        CommandSegment(5.0, "trot", vx=0.4),
    ]
    scenario = Scenario.for_robot(duration=9.0, commands=commands)
    scenario.sensors.seed = seed
    metrics, run = _simulate(scenario)
    assert not metrics["fell"]
    motion = body_motion(run)
    after = motion["time"] >= 5.0
    assert np.degrees(np.max(np.abs(motion["roll"][after]))) < 4.0
    assert np.degrees(np.max(np.abs(motion["pitch"][after]))) < 6.0
    np.testing.assert_allclose(_each_second(run, "vx", 6.0), 0.4, rtol=0.1)


def test_bound_with_feet_10_cm_apart():
    metrics, run = _shipped("bound_narrow", 12.0)
    assert not metrics["fell"]
    footholds = run.signals["footholds"].reshape(-1, 4, 3)
    spacing = footholds[:, 1, 1] - footholds[:, 0, 1]  # FL minus FR
    assert np.median(spacing[run.times[: len(spacing)] > 1.0]) == pytest.approx(0.10, abs=0.03)
    assert abs(_window_mean(run, "vy", 8.0, 12.0)) < 0.15
    assert np.degrees(metrics["max_abs_roll"]) < 20.0


def test_three_legged_gait_at_half_a_metre_per_second():
    metrics, run = _shipped("three_legged", 8.0)
    assert not metrics["fell"]
    np.testing.assert_allclose(_each_second(run, "vx", 3.0), 0.5, rtol=0.1)  # reached by 1.75 s
    # the raised front-right foot stays off the ground the whole time
    assert np.all(np.abs(run.contact_forces[run.contact_times > 1.0, 0, 2]) < 1.0)
