"""The gaits' stride maps on the full closed loop (analysis.gait_orbit,
analysis.gait_stride_maps): the section's coordinates, its phase, the
neutrality of x, y and yaw, and the Cheetah 3's trot's multipliers held to
a perturbation left to run in simulation (the trot's through the script's
command line, on that one case)."""

import numpy as np
import pandas as pd
import pytest

from analysis import gait_stride_maps, results_file
from analysis.gait_orbit import (
    PLANT_COORDINATES,
    GaitCase,
    GaitReturnMap,
    coordinates_from_robot_state,
    robot_state_from_coordinates,
    section_phase,
)
from analysis.gait_stride_maps import AGREEMENT
from cheetah3.gait.gait_table import GAITS
from cheetah3.robot.robot_state import LINEAR_VELOCITY

pytestmark = pytest.mark.closed_loop


def test_the_sections_coordinates_and_the_robot_state_convert_both_ways():
    rng = np.random.default_rng(3)
    coordinates = rng.normal(size=len(PLANT_COORDINATES)) * 0.3
    coordinates[PLANT_COORDINATES.index("yaw")] = 2.5  # far from zero, where the heading frame matters
    state = robot_state_from_coordinates(coordinates)
    np.testing.assert_allclose(coordinates_from_robot_state(state), coordinates, atol=1e-12)
    # the heading frame: a forward speed along the body's heading is world (cos, sin) yaw
    forward = np.zeros(len(PLANT_COORDINATES))
    forward[PLANT_COORDINATES.index("yaw")] = np.pi / 2
    forward[PLANT_COORDINATES.index("forward_speed")] = 1.0
    np.testing.assert_allclose(robot_state_from_coordinates(forward)[LINEAR_VELOCITY], [0.0, 1.0, 0.0], atol=1e-12)


@pytest.mark.parametrize(("gait", "phase"), [("trot", 0.2), ("pace", 0.2), ("pronk", 0.65), ("bound", 0.4)])
def test_the_section_lies_between_the_feet_events(gait, phase):
    """Trot and pace: 0.2 of a cycle from each pair's touchdown at 0 and
    0.5; the pronk: in its flight (stance 0 to 0.3, 20 steps); the bound:
    in its flight between the hind lift-off at 0.3 and the front touchdown
    at 0.5 (six boundaries lie 0.1 from the events, none farther; of them
    the first with no foot down)."""
    assert section_phase(GAITS[gait]) == pytest.approx(phase)


@pytest.fixture(scope="module")
def trot(tmp_path_factory):
    """The trot's row of analysis/gait_stride_maps.py run through its command
    line on that one case (one Dask worker), with its table and its saved
    Jacobian and modes."""
    out = tmp_path_factory.mktemp("stride_maps")
    with pytest.MonkeyPatch.context() as patch:
        patch.setenv("DASK_DISTRIBUTED__LOGGING__DISTRIBUTED", "error")
        gait_stride_maps.main(["--out", str(out), "--cases", "cheetah3_trot_0.5", "--workers", "1"])
    [row] = pd.read_csv(out / "stride_maps.csv").to_dict("records")
    table, _ = results_file.read_text(out / "stride_maps.md")
    with np.load(out / "stride_maps" / "cheetah3_trot_0.5.npz") as saved:
        return {**row, "table": table, "saved": dict(saved)}


def test_the_trots_dominant_multiplier_is_what_a_perturbation_along_its_mode_does(trot):
    """The trot at 0.5 m/s on ground truth: a perturbation along the
    dominant mode shrinks a cycle by the dominant multiplier's modulus
    (within 20 %), and that multiplier is the recorded analysis's within
    0.01: 0.598 at +-16 deg, a complex pair, the reference turning the body
    back to its held heading at its error low-passed over a cycle
    (MpcConfig.heading_filter_cycles, heading_correction_time: a time
    constant of 0.64 s; 0.905 and 3.3 s when the reference's yaw started
    from the held heading), then 0.104, the body's height; the fixed point
    returns within 1e-4 of each coordinate's scale."""
    assert trot["residual"] < 1e-4
    assert trot["dominant"] == pytest.approx(0.598, abs=0.01)
    assert abs(trot["dominant_angle_deg"]) == pytest.approx(15.8, abs=2.0)
    assert trot["mode"].startswith("controller memory (controller/mpc.plan.heading_error[0])")
    multipliers = np.abs(trot["saved"]["multipliers"])
    assert multipliers[1] == pytest.approx(trot["dominant"], rel=1e-9)  # the pair's conjugate
    # the second mode is the next one past the pair: the height's
    assert trot["second"] == pytest.approx(multipliers[2], rel=1e-9)
    assert trot["second"] == pytest.approx(0.104, abs=0.01)
    assert trot["second_mode"] == "height"
    assert abs(trot["validation_factor"] - trot["dominant"]) <= AGREEMENT * trot["dominant"]
    assert trot["agrees"]
    assert multipliers[2] < trot["dominant"] < 1.0  # stable, every mode
    # its table row and its saved map: the multipliers the eigenvalues of the Jacobian
    [row] = [line for line in trot["table"].splitlines() if line.startswith("| cheetah3 | trot | 0.5 |")]
    assert f"| {trot['dominant']:.3f} at " in row and "deg | controller memory" in row and row.endswith("| yes |")
    saved = trot["saved"]
    assert saved["jacobian"].shape == (len(saved["kept"]), len(saved["kept"]))
    assert np.abs(np.linalg.eigvals(saved["jacobian"])).max() == pytest.approx(trot["dominant"], rel=1e-6)
    np.testing.assert_allclose(np.abs(saved["multipliers"][[0, 2]]), [trot["dominant"], trot["second"]], rtol=1e-6)


def test_x_and_y_are_neutral_and_yaw_nearly():
    """The robot moved across the ground at the section returns, on the
    other coordinates, exactly where it does unmoved (its memory's world
    points and the plan in use move with it); turned by 0.4 rad it returns
    within a fifth of a coordinate's scale (the heading frame carries its
    velocities and world points with the turn; what is left, linear in the
    turn, is something of the contact detector's ground-plane refit that is
    not turn-invariant: the maps hold yaw fixed, so it does not enter them)."""
    return_map = GaitReturnMap(GaitCase("cheetah3", "trot", 0.5), settle=1.0)
    neutral = return_map.coordinates.neutral
    kept = [i for i in range(len(return_map.settled)) if i not in neutral]
    unmoved_return = return_map(return_map.settled)[kept]
    moved = return_map.settled.copy()
    moved[list(neutral[:2])] += [0.3, -0.2]
    assert np.abs(return_map(moved)[kept] - unmoved_return).max() < 1e-9
    turned = return_map.settled.copy()
    turned[neutral[2]] += 0.4
    change = np.abs(return_map(turned)[kept] - unmoved_return) / return_map.coordinates.scales[kept]
    assert change.max() < 0.25
