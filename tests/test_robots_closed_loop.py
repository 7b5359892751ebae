"""Every robot of models/robots/ on the controller scaled from the Cheetah
3's, on the estimator (diagrams/scenarios/robots/ROBOT.yaml): it stands,
trots forward at Froude number 0.2, sideways at half that and turns at
90 deg/s, each segment's mean within 10 % of its command; and so the robot
of the walkthrough "Add your robot" (docs/robots.md, examples/add_your_robot/)."""

from pathlib import Path

import numpy as np
import pytest

from cheetah3.diagrams import SCENARIOS_DIR
from cheetah3.diagrams.metrics import compute_metrics
from cheetah3.diagrams.runner import build_diagram, run_diagram
from cheetah3.diagrams.scenario import load_scenario
from cheetah3.robot.robot_file import robot_names

pytestmark = pytest.mark.closed_loop

REPOSITORY_ROOT = Path(__file__).resolve().parents[1]

AXES = ("vx", "vy", "yaw_rate")


def test_every_robot_has_its_scenario():
    assert sorted(path.stem for path in (SCENARIOS_DIR / "robots").glob("*.yaml")) == robot_names()


# the walkthrough "Add your robot" (docs/robots.md): HyQ, from its URDF and a robot file beside its scenario
WALKTHROUGH = REPOSITORY_ROOT / "examples" / "add_your_robot" / "trot.yaml"


@pytest.mark.parametrize(
    "robot, scenario_file",
    [pytest.param(robot, SCENARIOS_DIR / "robots" / f"{robot}.yaml", id=robot) for robot in robot_names()]
    + [pytest.param("hyq", WALKTHROUGH, id="walkthrough_hyq")],
)
def test_the_robot_trots_forward_sideways_and_turns(robot, scenario_file):
    scenario = load_scenario(scenario_file)
    assert scenario.robot_description().name == robot and scenario.state_source == "estimator"
    froude_speed = np.sqrt(0.2 * 9.81 * scenario.nominal_body_height)
    assert scenario.commands[2].vx == pytest.approx(froude_speed, abs=0.01)
    metrics = compute_metrics(scenario, run_diagram(build_diagram(scenario)))
    assert not metrics["fell"] and metrics["duration"] == pytest.approx(scenario.duration)
    moving = [segment for segment in metrics["segments"] if any(segment["command"][a] for a in AXES)]
    assert len(moving) == 3
    for segment in moving:
        axis = next(a for a in AXES if segment["command"][a])
        command = segment["command"][axis]
        assert segment[f"mean_{axis}"] == pytest.approx(command, rel=0.1), (axis, segment)
        # and nothing else: the other axes within 10 % of the commanded speed (or of 0.1 rad/s)
        for other in AXES:
            if other != axis:
                bound = 0.1 * (froude_speed if other != "yaw_rate" else 1.0)
                assert abs(segment[f"mean_{other}"]) < bound, (other, segment)
    assert np.degrees(max(metrics["max_abs_roll"], metrics["max_abs_pitch"])) < 10.0
    if robot == "anymal_c":
        # its MPC plans each step on the inertia of that step's stance (lumped_inertia: planted):
        # 2.7 deg forward; on one inertia for all four feet planted it rolled to 4.6
        assert np.degrees(moving[0]["max_abs_roll"]) < 3.5
    assert metrics["mpc_failures"] == 0 and not any(metrics["non_finite"].values())
