"""run.rrd (diagrams.recording), read back with rerun's RRD reader: the
robot from its URDF posed at every sample, the terrain's boxes, the time
series of each panel with the values the run recorded, the MPC's predicted
path, and the blueprint's panels."""

import numpy as np
import pytest
from rerun.chunk import RrdReader

from cheetah3.diagrams import SCENARIOS_DIR
from cheetah3.diagrams.recording import FRAME_RATE, predicted_path, write_recording
from cheetah3.diagrams.rerun_frames import PANELS, ROOT_LINK, WORLD_FRAME
from cheetah3.diagrams.runner import build_diagram, run_diagram
from cheetah3.diagrams.scenario import load_scenario
from cheetah3.diagrams.terrain import terrain_blocks
from cheetah3.robot.robot_description import GRAVITY, JOINT_NAMES, LEG_NAMES
from cheetah3.robot.robot_state import LINEAR_VELOCITY
from cheetah3.signals import MpcPlanVector

LINKS = ["body"] + [f"{leg}_{part}" for leg in LEG_NAMES for part in ("thigh", "shank", "foot")]


def entity_columns(path) -> dict:
    """Per entity path, its columns (name -> values, rows in time order
    where it has a time column) over all its chunks."""
    entities: dict[str, dict[str, list]] = {}
    for chunk in RrdReader(path).stream():
        batch = chunk.to_record_batch().to_pydict()
        columns = entities.setdefault(chunk.entity_path, {})
        for name, values in batch.items():
            columns.setdefault(name, []).extend(values)
    return entities


def blueprint_views(path) -> dict:
    """The blueprint's views: origin -> (class, display name)."""
    reader = RrdReader(path)
    (store,) = reader.blueprints()
    views: dict[str, dict] = {}
    for chunk in reader.stream(store=store):
        batch = chunk.to_record_batch().to_pydict()
        for name, values in batch.items():
            if name.startswith("ViewBlueprint:"):
                views.setdefault(chunk.entity_path, {})[name.split(":")[1]] = values[0][0]
    return {v["space_origin"]: (v.get("class_identifier"), v.get("display_name")) for v in views.values()}


@pytest.fixture(scope="module")
def stairs_recording(tmp_path_factory):
    """0.6 s towards the stairs (their blocks, the estimator beside the
    ground truth), its recording and how long writing it took."""
    scenario = load_scenario(SCENARIOS_DIR / "stairs.yaml")
    scenario.duration = 0.6
    scenario.terrain.debris.count = 0
    simulation = build_diagram(scenario)
    run = run_diagram(simulation)
    assert not run.fell
    path = tmp_path_factory.mktemp("recording") / "run.rrd"
    write_recording(run, simulation.description, path, scenario.terrain)
    return scenario, simulation.description, run, entity_columns(path), blueprint_views(path)


def scalars(columns: dict) -> np.ndarray:
    return np.array([row[0] for row in columns["Scalars:scalars"]])


def test_the_robot_is_drawn_from_its_urdf_and_posed_at_every_sample(stairs_recording):
    scenario, description, run, entities, _ = stairs_recording
    for link in LINKS:
        assert f"/world/cheetah3/visual_geometries/{link}/visual_0" in entities, link
    pose = entities["/world/body_pose"]
    assert {row[0] for row in pose["Transform3D:parent_frame"]} == {WORLD_FRAME}
    assert {row[0] for row in pose["Transform3D:child_frame"]} == {ROOT_LINK}
    translations = np.array([row[0] for row in pose["Transform3D:translation"]])
    np.testing.assert_allclose(translations, run.robot_states[:, 4:7], atol=1e-6)
    for name in JOINT_NAMES:
        joint = entities[f"/world/joints/{name}"]
        assert len(joint["Transform3D:quaternion"]) == len(run.times), name
    # the static transforms of the URDF's fixed and jointed links
    assert len(entities["/tf_static"]["Transform3D:child_frame"]) >= len(JOINT_NAMES)


def test_the_terrain_is_the_stairs_blocks(stairs_recording):
    scenario, _, _, entities, _ = stairs_recording
    blocks = terrain_blocks(scenario.terrain)
    drawn = entities["/world/terrain/blocks"]
    centers = np.array(drawn["Boxes3D:centers"][0])
    np.testing.assert_allclose(centers, [b.center for b in blocks], atol=1e-6)
    np.testing.assert_allclose(np.array(drawn["Boxes3D:half_sizes"][0]), [b.size / 2 for b in blocks], atol=1e-6)
    assert "/world/terrain/ground" in entities


def test_each_panel_holds_what_the_run_recorded(stairs_recording):
    _, _, run, entities, _ = stairs_recording
    np.testing.assert_allclose(scalars(entities["/velocity/command/vx"]), run.signals["command"][:, 0])
    measured = scalars(entities["/velocity/measured/vx"])
    assert len(measured) == len(run.times) and np.all(np.isfinite(measured))
    np.testing.assert_allclose(scalars(entities["/attitude/height/command"]), run.signals["command"][:, 3])
    height = scalars(entities["/attitude/height/measured"])
    np.testing.assert_allclose(height, run.robot_states[:, 6], atol=1e-9)  # flat up to the first step at 1 m
    for leg, name in enumerate(LEG_NAMES):
        np.testing.assert_allclose(scalars(entities[f"/feet/{name}/ground_force_z"]), run.contact_forces[:, leg, 2])
        np.testing.assert_allclose(scalars(entities[f"/feet/{name}/contact"]), run.signals["contact"][:, leg])
        assert f"/feet/{name}/planned_force_z" in entities and f"/feet/{name}/scheduled" in entities
    for j, name in enumerate(JOINT_NAMES):
        np.testing.assert_allclose(scalars(entities[f"/joint_torques/{name}"]), run.signals["joint_torques"][:, j])
    estimate = run.signals["estimated_state"]
    np.testing.assert_allclose(scalars(entities["/estimate/x/estimate"]), estimate[:, 4])
    np.testing.assert_allclose(scalars(entities["/estimate/x/truth"]), run.robot_states[:, 4])
    assert {f"/estimate/{q}/truth" for q in ("vz", "roll", "pitch", "yaw")} <= set(entities)
    solve = scalars(entities["/mpc/solve_time_ms"])
    np.testing.assert_allclose(solve, [r.solve_time * 1e3 for r in run.mpc_records])


def test_the_mpc_horizon_is_drawn_from_the_body(stairs_recording):
    _, _, run, entities, _ = stairs_recording
    path = entities["/world/mpc/predicted_path"]
    strips = path["LineStrips3D:strips"]
    assert len(strips) >= 0.6 * FRAME_RATE - 2  # every frame once a plan is in force
    forces = entities["/world/mpc/planned_forces"]["Arrows3D:vectors"]
    assert len(forces) == len(strips)
    # each frame's path starts at the body then, a point more than its planned forces
    frame_times = np.array(path["sim_time"], dtype="timedelta64[ns]").astype(float) * 1e-9
    for strip, force, t in zip(strips, forces, frame_times):
        sample = int(np.argmin(np.abs(run.times - t)))
        np.testing.assert_allclose(strip[0][0], run.robot_states[sample, 4:7], atol=1e-6)
        assert len(strip[0]) == len(force) + 1 and len(force) >= 1


def test_the_blueprint_lays_out_every_panel(stairs_recording):
    views = stairs_recording[4]
    assert views["/world"][0] == "3D"
    for path, title in PANELS.items():
        assert views[f"/{path}"] == ("TimeSeries", title), path


def test_a_plan_holding_the_weight_predicts_a_straight_path():
    """The predicted path is the single rigid body's: forces that carry the
    weight leave it coasting at its velocity; an extra 10 % of the weight
    lifts it by 0.1 g t^2 / 2."""
    mass, step, horizon = 40.0, 0.03, 10
    state = np.zeros(37)
    state[0] = 1.0
    state[4:7] = [1.0, 0.0, 0.45]
    state[LINEAR_VELOCITY] = [0.5, 0.0, 0.0]
    for extra in (0.0, 0.1):
        forces = np.tile([0.0, 0.0, (1 + extra) * mass * GRAVITY / 4], horizon * 4)
        plan = MpcPlanVector.of(horizon, forces=forces, footholds=np.zeros(12), time=0.0, step=step)
        path, net = predicted_path(state, 0.0, plan, mass)
        t = step * np.arange(horizon + 1)
        np.testing.assert_allclose(path[:, 0], 1.0 + 0.5 * t, atol=1e-12)
        np.testing.assert_allclose(path[:, 2], 0.45 + 0.5 * extra * GRAVITY * t**2, atol=1e-12)
        np.testing.assert_allclose(net, [[0.0, 0.0, (1 + extra) * mass * GRAVITY]] * horizon)
    # from within the plan: only the steps still ahead
    path, net = predicted_path(state, 4.5 * step, plan, mass)
    assert len(net) == horizon - 4 and len(path) == horizon - 3
