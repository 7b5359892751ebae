"""Standing on every robot: the analysis (the full plant under the MPC's law,
handed on as the diagram does) predicts the MPC step at which standing
loses stability, and the simulation (a push, then the named mode's growth a
step) finds it there; the planted-feet lumped body is what the plant turns."""

import numpy as np
import pandas as pd
import pytest

from analysis import results_file, standing_boundaries
from analysis.stability import simulated_mode_growth, slow_mode_root, standing_model
from analysis.standing_boundaries import _next_step, grid_around, simulated_boundary
from analysis.sweep import point_key
from cheetah3.robot.robot_description import RobotDescription, composite_rigid_body, planted_rigid_body
from cheetah3.robot.robot_state import skew

pytestmark = pytest.mark.closed_loop


@pytest.fixture(scope="module")
def go1_composite():
    return standing_model("go1", "composite")


@pytest.fixture(scope="module")
def go1_planted():
    return standing_model("go1")  # planted, its robot file's choice


def test_the_planted_body_is_the_inertia_the_standing_go1_turns(go1_composite):
    description = RobotDescription.from_robot("go1")
    standing = description.standing_joint_positions(description.nominal_body_height)
    composite = composite_rigid_body(description, standing)
    planted = planted_rigid_body(description, standing)
    assert planted.mass == pytest.approx(composite.mass)
    assert planted.inertia[0, 0] == pytest.approx(0.054, abs=0.002)
    assert composite.inertia[0, 0] / planted.inertia[0, 0] == pytest.approx(2.4, abs=0.1)
    # pitch: the legs move up and down with the hips
    assert planted.inertia[1, 1] == pytest.approx(composite.inertia[1, 1], rel=0.1)
    # the linearised plant under a pure roll moment held 40 ms: roll = M t^2 / (2 I)
    model = go1_composite
    wrench = np.vstack([np.hstack([np.eye(3)] * 4), np.hstack([skew(r) for r in model.feet])])
    forces = np.linalg.pinv(wrench) @ np.array([0.0, 0.0, 0.0, 1.0, 0.0, 0.0])
    x = np.zeros(len(model.linear.A))
    for _ in range(40):
        x = model.linear.A @ x + model.linear.B @ forces
    roll = (model.linear.C @ x)[0]
    assert 0.04**2 / (2 * roll) == pytest.approx(planted.inertia[0, 0], rel=0.05)


def test_the_go1s_standing_boundary_predicted_and_simulated_agree(go1_composite, tmp_path, capsys, monkeypatch):
    model = go1_composite
    assert model.boundary(high=40) == 10
    mode = model.mode(10)
    assert mode.coordinate == "roll" and np.real(mode.eigenvalue) < -1.0
    assert abs(mode.eigenvalue) == pytest.approx(1.068, abs=0.01)
    assert model.boundary(high=40, handover=False) == 7  # the ideal hold, as the analysis had it
    # analysis/standing_boundaries.py's command line on this prediction (its
    # predictions file resumed: the search up to 400 ms is the study's dear
    # part): it simulates the grid around the boundary and tabulates both
    case = {"robot": "go1", "lumped_inertia": "composite"}
    prediction = {"predicted_ms": 10, "eigenvalue": abs(mode.eigenvalue), "angle_deg": mode.angle}
    prediction |= {"kind": mode.kind, "coordinate": mode.coordinate, "ideal_hold_ms": 7}
    pd.DataFrame([{**case, "key": point_key(case), **prediction}]).to_csv(
        tmp_path / "standing_predictions.csv", index=False
    )
    monkeypatch.setenv("DASK_DISTRIBUTED__LOGGING__DISTRIBUTED", "error")
    standing_boundaries.main(["--out", str(tmp_path), "--robots", "go1", "--inertias", "composite", "--workers", "1"])
    simulations = pd.read_csv(tmp_path / "standing_simulations.csv").set_index("step_ms")
    assert sorted(simulations.index) == grid_around(10) == [6, 8, 10, 12]  # bracketed at once: no step added
    below, at = simulations.loc[8], simulations.loc[10]
    assert below["growth_per_step"] < 0.95 and not below["fell"]
    assert at["growth_per_step"] > 1.03
    assert at["growth_per_step"] == pytest.approx(abs(mode.eigenvalue), abs=0.02)
    table, measured = results_file.read_text(tmp_path / "standing_boundaries.md")
    [row] = [line for line in table.splitlines() if line.startswith("| go1 |")]
    assert row.startswith(f"| go1 | composite | 10 | 10 | roll flip {abs(mode.eigenvalue):.3f} at 10 ms; simulated ")
    assert row.endswith("| yes |") and f"{at['growth_per_step']:.3f} at 10 ms" in row
    assert measured == results_file.STARTED_ON
    assert capsys.readouterr().out.rstrip().endswith(f"wrote {tmp_path}/standing_boundaries.md")


def test_the_go1_on_its_planted_body_stands_at_its_own_step(go1_composite, go1_planted):
    assert abs(go1_composite.mode(13).eigenvalue) > 1.2  # the composite body's flip at 13 ms
    planted = go1_planted  # its robot file's choice
    assert planted.config.lumped_inertia == "planted"
    assert abs(planted.mode(13).eigenvalue) < 0.95
    growth = simulated_mode_growth("go1", 13, "roll")
    assert growth["growth_per_step"] < 0.95 and not growth["fell"]


def test_the_mpc_law_leaves_where_the_robot_stands_alone(go1_composite):
    law = go1_composite.law
    gains = law.gains(13)
    # the whole robot moved in x or y: nothing changes (the reference follows)
    assert np.abs(gains[:, 3:5]).max() < 1e-6 * np.abs(gains).max()
    # at rest it plans the robot's weight (and 0.5 % for the settled body's
    # height error), shared so that the CoM stays over the feet
    forces = law.forces(law.settled_state, 13).reshape(4, 3)
    assert forces[:, 2].sum() == pytest.approx(go1_composite.body.mass * 9.81, rel=0.01)
    assert np.abs(np.cross(go1_composite.feet, forces).sum(axis=0)).max() < 0.05  # N m, of 129 N on 0.15 m


def test_slow_mode_root_recovers_a_slow_oscillation_over_an_offset():
    k = np.arange(60)
    values = 0.3 + 0.1 * 1.004**k * np.cos(np.radians(4.0) * k + 0.5)
    root = slow_mode_root(values)
    assert abs(root) == pytest.approx(1.004, abs=1e-9)
    assert abs(np.degrees(np.angle(root))) == pytest.approx(4.0, abs=1e-6)
    assert abs(slow_mode_root(0.3 + 0.97**k)) == pytest.approx(0.97, abs=1e-9)


def test_the_go1s_planted_body_loses_standing_in_a_slow_roll_oscillation_where_simulated(go1_planted):
    model = go1_planted
    assert model.boundary(low=100, high=200) == 149
    mode = model.mode(149)
    assert mode.kind == "slow" and mode.coordinate == "roll"
    assert mode.angle == pytest.approx(4.1, abs=0.2)
    below = simulated_mode_growth("go1", 148, "roll", kind="slow")
    beyond = simulated_mode_growth("go1", 150, "roll", kind="slow")
    assert below["growth_per_step"] < 1.0 < beyond["growth_per_step"] and not beyond["fell"]
    for row, step in ((below, 148), (beyond, 150)):
        assert row["growth_per_step"] == pytest.approx(abs(model.mode(step).eigenvalue), abs=0.005)
        assert row["angle_deg"] == pytest.approx(model.mode(step).angle, abs=0.3)


def test_the_anymal_c_sways_on_the_composite_body_at_its_own_step_and_not_on_the_planted():
    planted = standing_model("anymal_c")  # its robot file's choice
    assert planted.config.lumped_inertia == "planted"
    assert abs(planted.mode(16).eigenvalue) < 0.95
    composite = standing_model("anymal_c", "composite")
    assert composite.mode(16).kind == "flip" and abs(composite.mode(16).eigenvalue) > 1.2


def test_the_cheetah3s_standing_boundary_predicted_and_simulated_agree():
    model = standing_model("cheetah3")
    assert model.config.lumped_inertia == "composite"
    assert model.boundary(low=60, high=140) == pytest.approx(98, abs=1)
    assert model.mode(98).coordinate == "roll"
    below = simulated_mode_growth("cheetah3", 94, "roll")
    beyond = simulated_mode_growth("cheetah3", 104, "roll")
    assert below["growth_per_step"] < 0.99 and not below["fell"]
    assert beyond["growth_per_step"] > 1.0
    assert beyond["growth_per_step"] == pytest.approx(abs(model.mode(104).eigenvalue), abs=0.03)


def test_the_simulated_boundary_is_the_first_grid_step_that_grows_above_one_that_does_not():
    rows = pd.DataFrame({"step_ms": [6, 8, 10, 12], "growth_per_step": [0.92, 0.83, 1.07, 1.24]})
    assert simulated_boundary(rows) == 10
    assert _next_step(rows) is None
    assert grid_around(10) == [6, 8, 10, 12] and grid_around(98) == [94, 96, 98, 100]
    gap = pd.DataFrame({"step_ms": [106, 150, 212], "growth_per_step": [0.87, 0.94, np.inf]})
    assert simulated_boundary(gap) is None and _next_step(gap) == 180  # bisection on the grid
    stable = pd.DataFrame({"step_ms": [94, 96], "growth_per_step": [0.97, 0.98]})
    assert _next_step(stable) == 104
    fallen = pd.DataFrame({"step_ms": [212, 214], "growth_per_step": [np.inf, np.inf]})
    assert _next_step(fallen) == 106
