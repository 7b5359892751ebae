"""The robot on MuJoCo (physics: mujoco): the compiled model agrees with
Drake's plant (mass, kinematics, the velocity conventions of the state),
the terrain and pushes are the scenario's, the station has the Drake
station's ports, the robot stands and trots on it, and a run is a function
of its context."""

import dataclasses

import mujoco
import numpy as np
import pytest
from pydrake.common.value import Value
from pydrake.math import RollPitchYaw
from pydrake.multibody.math import SpatialForce
from pydrake.multibody.plant import ExternallyAppliedSpatialForce
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder

from cheetah3.diagrams import SCENARIOS_DIR, mujoco_engine
from cheetah3.diagrams.cli import main
from cheetah3.diagrams.metrics import body_motion, compute_metrics
from cheetah3.diagrams.mujoco_engine import make_mujoco_plant
from cheetah3.diagrams.mujoco_world import build_mujoco_world
from cheetah3.diagrams.runner import build_diagram, new_context, run_diagram
from cheetah3.diagrams.scenario import Payload, ScenarioError, load_scenario, parse_scenario
from cheetah3.diagrams.simulated_robot import add_robot_on_terrain, place_standing, state_permutation
from cheetah3.diagrams.simulated_station import SimulatedStation
from cheetah3.diagrams.terrain import Debris, Slope, Stairs, Step, Terrain, debris_poses, ground_height
from cheetah3.robot.robot_description import FOOT_FRAME_NAMES, GRAVITY
from cheetah3.robot.robot_state import ROBOT_STATE_SIZE, RobotState
from tests.conftest import advance_with_clone


def _scenario(name: str, duration: float, **fields):
    scenario = load_scenario(SCENARIOS_DIR / f"{name}.yaml")
    scenario.duration = duration
    scenario.physics = "mujoco"
    for key, value in fields.items():
        setattr(scenario, key, value)
    return scenario


def _drake_plant(description):
    builder = DiagramBuilder()
    robot = add_robot_on_terrain(builder, description, 0.001)
    diagram = builder.Build()
    return robot, diagram.CreateDefaultContext()


def test_the_model_has_drakes_mass_kinematics_and_state_conventions(description, rng):
    robot, root = _drake_plant(description)
    plant, model = robot.plant, robot.model
    context = plant.GetMyMutableContextFromRoot(root)
    mujoco_plant = make_mujoco_plant(description, 0.001, Terrain(), 0.45)
    world = mujoco_plant.world
    assert world.model.body_subtreemass[0] == pytest.approx(plant.CalcTotalMass(context), rel=1e-9)
    np.testing.assert_allclose(world.model.dof_armature[world.joint_dof], description.reflected_inertias, rtol=1e-12)
    rows, _, _ = state_permutation(plant, model)
    data = mujoco.MjData(world.model)
    for _ in range(3):
        # a random pose and motion of the body and the joints, canonical
        rotation = RollPitchYaw(rng.uniform(-0.5, 0.5, 3)).ToRotationMatrix()
        state = np.concatenate(
            [
                rotation.ToQuaternion().wxyz(),
                rng.uniform(-1, 1, 3),
                description.standing_joint_positions(0.45) + rng.uniform(-0.3, 0.3, 12),
                rng.uniform(-2, 2, 3),
                rng.uniform(-1, 1, 3),
                rng.uniform(-5, 5, 12),
            ]
        )
        drake_state = np.zeros(ROBOT_STATE_SIZE)
        drake_state[rows] = state
        plant.SetPositionsAndVelocities(context, model, drake_state)
        data.qpos[:], data.qvel[:] = mujoco_plant.mujoco_state(state, world.initial_qpos)
        np.testing.assert_allclose(mujoco_plant.robot_state(data.qpos, data.qvel), state, atol=1e-12)
        mujoco.mj_forward(world.model, data)
        translational, rotational = np.zeros((3, world.model.nv)), np.zeros((3, world.model.nv))
        for foot, name in zip(world.foot_bodies, FOOT_FRAME_NAMES):
            body = plant.GetBodyByName(name, model)
            np.testing.assert_allclose(
                data.xpos[foot], plant.EvalBodyPoseInWorld(context, body).translation(), atol=1e-9
            )
            # the velocity of the foot frame's origin, world axes
            mujoco.mj_jac(world.model, data, translational, rotational, data.xpos[foot], foot)
            drake_velocity = plant.EvalBodySpatialVelocityInWorld(context, body)
            np.testing.assert_allclose(translational @ data.qvel, drake_velocity.translational(), atol=1e-9)
            np.testing.assert_allclose(rotational @ data.qvel, drake_velocity.rotational(), atol=1e-9)


@pytest.mark.parametrize(
    "terrain",
    [
        Terrain(kind="slope", slope=Slope(start=1.0, angle=12.0, length=2.0)),
        Terrain(kind="stairs", stairs=Stairs(steps=3, rise=0.12)),
        Terrain(kind="step", step=Step(position=1.0, height=-0.08)),
        Terrain(kind="step", step=Step(position=1.0, height=0.06)),
    ],
    ids=["slope", "stairs", "step down", "step up"],
)
def test_the_terrain_surface_is_the_scenarios(description, terrain):
    world = build_mujoco_world(description, 0.001, terrain)
    data = mujoco.MjData(world.model)
    mujoco.mj_forward(world.model, data)
    geom = np.zeros(1, dtype=np.int32)
    for x in np.arange(-0.5, 5.0, 0.05) + 0.013:  # off the edges, where a ray may hit either side
        # a ray straight down from 2 m up, off to the side of the robot
        distance = mujoco.mj_ray(
            world.model, data, np.array([x, 1.0, 2.0]), np.array([0.0, 0.0, -1.0]), None, 1, -1, geom
        )
        assert 2.0 - distance == pytest.approx(ground_height(terrain, x, 1.0), abs=1e-6), x


def test_a_payload_moves_the_centre_of_mass_as_on_drake(description):
    payload = Payload(15.0, [0.1, 0.05, 0.1])
    builder = DiagramBuilder()
    robot = add_robot_on_terrain(builder, description, 0.001, Terrain(), payload)
    root = builder.Build().CreateDefaultContext()
    place_standing(robot.plant, robot.body, robot.drake_positions, description, root, 0.45)
    context = robot.plant.GetMyContextFromRoot(root)
    plant = make_mujoco_plant(description, 0.001, Terrain(), 0.45, payload=payload)
    model = plant.world.model
    data = mujoco.MjData(model)
    data.qpos[:] = plant.CreateDefaultContext().get_discrete_state(0).get_value()[: model.nq]
    mujoco.mj_forward(model, data)
    np.testing.assert_allclose(data.subtree_com[0], robot.plant.CalcCenterOfMassPositionInWorld(context), atol=1e-9)
    assert model.body_subtreemass[0] == pytest.approx(robot.plant.CalcTotalMass(context), rel=1e-12)


def test_the_debris_lies_at_its_seeded_places_and_weighs_what_it_should(description):
    terrain = Terrain(kind="stairs", debris=Debris(count=5, mass=0.3, seed=2))
    world = build_mujoco_world(description, 0.001, terrain)
    for address, pose, index in zip(world.debris_qpos, debris_poses(terrain), range(5)):
        np.testing.assert_allclose(world.initial_qpos[address : address + 3], pose.translation())
        body = mujoco.mj_name2id(world.model, mujoco.mjtObj.mjOBJ_BODY, f"debris_{index}")
        assert world.model.body_mass[body] == pytest.approx(0.3)
    assert world.model.body_subtreemass[0] == pytest.approx(description.total_mass + 5 * 0.3)


def test_a_push_changes_the_bodys_momentum_by_its_impulse(description):
    """Up in the air (no contact), no torques: a 0.1 s push of 200 N across
    the body's centre of mass gives the whole robot 20 N s."""
    builder = DiagramBuilder()
    plant = builder.AddSystem(
        make_mujoco_plant(
            description,
            0.001,
            Terrain(),
            2.0,
            description.standing_joint_positions(0.45),
            payload=Payload(5.0, [0.1, 0.0, 0.1]),
            pushes=True,
        )
    )
    diagram = builder.Build()
    simulator = Simulator(diagram)
    context = plant.GetMyMutableContextFromRoot(simulator.get_mutable_context())
    plant.GetInputPort("joint_torques").FixValue(context, np.zeros(12))
    push = ExternallyAppliedSpatialForce()
    push.p_BoBq_B = plant.world.model.body_ipos[plant.world.body]  # at the body's own centre of mass
    push.F_Bq_W = SpatialForce(tau=np.zeros(3), f=np.array([0.0, 200.0, 0.0]))
    plant.GetInputPort("applied_spatial_force").FixValue(context, Value([push]))
    simulator.AdvanceTo(0.1)
    plant.GetInputPort("applied_spatial_force").FixValue(context, Value[list[ExternallyAppliedSpatialForce]]([]))
    simulator.AdvanceTo(0.2)
    model = plant.world.model
    mass = model.body_subtreemass[0]
    assert mass == pytest.approx(description.total_mass + 5.0, rel=1e-9)  # the payload's 5 kg welded on
    data = mujoco.MjData(model)
    stored = context.get_discrete_state(0).get_value()
    data.qpos[:], data.qvel[:] = stored[: model.nq], stored[model.nq : model.nq + model.nv]
    mujoco.mj_forward(model, data)
    mujoco.mj_subtreeVel(model, data)
    momentum = mass * data.subtree_linvel[0]
    assert momentum[1] == pytest.approx(20.0, rel=0.01)
    assert momentum[0] == pytest.approx(0.0, abs=0.05)
    assert momentum[2] == pytest.approx(-mass * GRAVITY * 0.2, rel=0.01)  # falling, untouched


def test_the_station_has_the_drake_stations_ports(description):
    scenario = _scenario("trot", 1.0)
    mujoco_station = SimulatedStation(scenario, description).diagram
    scenario.physics = "drake"
    drake_station = SimulatedStation(scenario, description).diagram
    for name in ("joint_torques",):
        assert mujoco_station.GetInputPort(name).size() == drake_station.GetInputPort(name).size()
    assert mujoco_station.num_input_ports() == drake_station.num_input_ports() == 1
    for name in ("imu", "joint_encoders", "measured_torques", "ground_truth", "foot_contacts"):
        assert mujoco_station.GetOutputPort(name).size() == drake_station.GetOutputPort(name).size(), name
    # both start from the same default state: the robot standing at rest
    mujoco_context = mujoco_station.CreateDefaultContext()
    drake_context = drake_station.CreateDefaultContext()
    for name in ("ground_truth", "imu"):
        np.testing.assert_allclose(
            mujoco_station.GetOutputPort(name).Eval(mujoco_context),
            drake_station.GetOutputPort(name).Eval(drake_context),
            atol=1e-9,
            err_msg=name,
        )


def test_a_physics_engine_not_known_is_a_one_line_error():
    with pytest.raises(
        ScenarioError, match=r"physics: unknown physics engine 'bullet'; choose one of .*mujoco"
    ) as error:
        parse_scenario("physics: bullet\n")
    assert "\n" not in str(error.value)


def test_the_robot_stands_on_mujoco():
    scenario = _scenario("stand", 2.0)
    run = run_diagram(build_diagram(scenario))
    metrics = compute_metrics(scenario, run)
    assert not metrics["fell"]
    heights = run.robot_states[run.times > 1.0, 6]
    assert np.max(np.abs(heights - 0.45)) < 0.01
    assert np.degrees(max(metrics["max_abs_roll"], metrics["max_abs_pitch"])) < 1.0
    assert np.linalg.norm(metrics["final_position"][:2]) < 0.02
    # the feet carry the robot's weight
    weight = 47.53 * GRAVITY
    support = run.contact_forces[run.contact_times > 1.0, :, 2].sum(axis=1)
    assert np.mean(support) == pytest.approx(weight, rel=0.01)


def test_the_robot_trots_on_mujoco():
    """1 s standing, then 3 s at 1 m/s: the last 2 s within 10 % of the
    command, the distance walked within 10 % of what was asked."""
    scenario = _scenario("trot", 4.0)
    run = run_diagram(build_diagram(scenario))
    metrics = compute_metrics(scenario, run)
    assert not metrics["fell"]
    assert metrics["mean_vx"] == pytest.approx(1.0, rel=0.1)
    assert abs(metrics["mean_vy"]) < 0.1
    start = run.robot_states[np.searchsorted(run.times, 1.5), 4]
    assert run.robot_states[-1, 4] - start == pytest.approx(2.5, rel=0.1)
    assert np.degrees(metrics["max_abs_roll"]) < 5.0
    assert np.degrees(metrics["max_abs_pitch"]) < 10.0
    assert metrics["mpc_failures"] == 0


@pytest.fixture(scope="module")
def trot_diagram():
    return build_diagram(_scenario("trot", 1.6))  # past the start of the walk at 1 s


def test_a_kick_pushes_the_trotting_robot_and_it_recovers():
    """The kick scenario's 60 N s sideways push (here at 2 s), through the
    station's wrench schedule: pushed past 1 m/s, roll and pitch within
    10 deg, not fallen."""
    scenario = _scenario("kick", 3.5)
    scenario.disturbances[0].time = 2.0
    run = run_diagram(build_diagram(scenario))
    metrics = compute_metrics(scenario, run)
    motion = body_motion(run)
    after = motion["time"] > 1.9
    assert not metrics["fell"]
    assert np.max(np.abs(motion["vy"][motion["time"] < 1.9])) < 0.2  # still before the kick
    assert np.max(motion["vy"][after]) > 1.0
    assert np.degrees(np.max(np.abs(motion["roll"][after]))) < 10.0
    assert np.degrees(np.max(np.abs(motion["pitch"][after]))) < 10.0


def test_one_built_diagram_run_twice_gives_the_same_run(trot_diagram):
    run = trot_diagram
    first = run_diagram(run)
    second = run_diagram(run, context=new_context(run))
    assert first.robot_states[-1, 4] > 0.1  # it walked
    np.testing.assert_array_equal(first.robot_states, second.robot_states)
    np.testing.assert_array_equal(first.contact_forces, second.contact_forces)
    for name in first.signals:
        np.testing.assert_array_equal(first.signals[name], second.signals[name], err_msg=name)
    # another seed is another run: the sensor noise comes from the context
    third = run_diagram(run, context=new_context(run, seed=7))
    assert np.max(np.abs(third.robot_states - first.robot_states)) > 1e-6
    assert RobotState.from_vector(third.robot_states[-1]).position[2] == pytest.approx(0.45, abs=0.02)


def test_a_cloned_context_and_its_original_advance_alike(trot_diagram):
    simulator, twin = advance_with_clone(trot_diagram, 1.1, 1.4)
    station = trot_diagram.station
    plant = station.world.plant.system
    states = [
        plant.GetMyContextFromRoot(station_context).get_discrete_state().get_vector(group).CopyToVector()
        for station_context in (simulator.get_context(), twin.get_context())
        for group in range(4)
    ]
    for group in range(4):
        np.testing.assert_array_equal(states[group], states[4 + group])
    assert states[1][4] > 0.02  # it moved on after the clone


def test_the_command_line_names_the_engines_for_an_unknown_one(tmp_path, capsys):
    with pytest.raises(SystemExit) as exit_status:
        main(["emulate", str(SCENARIOS_DIR / "hardware_trot.yaml"), "--physics", "bullet"])
    assert exit_status.value.code == 2
    message = capsys.readouterr().err
    assert message.count("\n") == 1 and "bullet" in message and "drake" in message and "mujoco" in message


def test_the_logged_foot_forces_are_those_of_the_logged_steps(monkeypatch):
    """The plant works the feet's forces out only on the steps the log
    samples (its contact_period, the log period): the log is the one of a
    plant that works them out every step."""
    scenario = _scenario("trot", 1.3)
    sampled = run_diagram(build_diagram(scenario))
    every_step = mujoco_engine.make_mujoco_plant
    monkeypatch.setattr(
        mujoco_engine, "make_mujoco_plant", lambda *a, **k: every_step(*a, **{**k, "contact_period": None})
    )
    full = run_diagram(build_diagram(scenario))
    np.testing.assert_array_equal(sampled.robot_states, full.robot_states)
    np.testing.assert_array_equal(sampled.contact_forces, full.contact_forces)
    assert np.count_nonzero(np.isnan(sampled.contact_points[:, :, 0])) > 20  # feet in the air, sampled
    assert np.min(sampled.contact_forces[:, :, 2]) >= 0.0


# The scenario's parameters on each engine: the friction, the slope, the
# step, the payload and the actuator model act on MuJoCo as on Drake.

PHYSICS = ["drake", "mujoco"]
PLANTED_FORCE = 30.0  # N: a foot pressed at least this hard in two log samples in a row is planted
SLIDING = 0.2  # m/s: a planted foot's contact point faster than this slides


def planted_foot_speeds(run, after: float) -> np.ndarray:
    """The horizontal speeds (m/s) of the planted feet's contact points
    between log samples after `after` (s): a foot that holds moves its
    contact point only as it rolls, one that slips at its sliding speed."""
    planted = (run.contact_forces[1:, :, 2] > PLANTED_FORCE) & (run.contact_forces[:-1, :, 2] > PLANTED_FORCE)
    speeds = np.linalg.norm(np.diff(run.contact_points[:, :, :2], axis=0), axis=2)
    speeds /= np.diff(run.contact_times)[:, None]
    return speeds[planted & (run.contact_times[1:, None] > after)]


def _on(physics: str, name: str, duration: float):
    scenario = load_scenario(SCENARIOS_DIR / f"{name}.yaml")
    scenario.duration = duration
    scenario.physics = physics
    return scenario


@pytest.mark.closed_loop
@pytest.mark.parametrize("physics", PHYSICS)
def test_planted_feet_slip_at_friction_0_1_and_hold_at_0_25(physics):
    """The sim-to-sim table's friction row: the trot at 1 m/s on ground of
    friction 0.25 walks on planted feet that hold (their contact points
    move at the speed of the feet's rolling, a few cm/s: 3 to 8 % of the
    planted samples faster than SLIDING, at touchdown and lift-off); on 0.1
    most of them slide (62 to 75 %, at up to metres a second) from the
    walk's start at 1 s, and the robot falls."""
    slippery = _on(physics, "trot", 3.0)
    slippery.terrain.friction = 0.1
    run = run_diagram(build_diagram(slippery))
    assert run.fell
    assert np.mean(planted_foot_speeds(run, 1.0) > SLIDING) > 0.4
    holding = _on(physics, "trot", 4.0)
    holding.terrain.friction = 0.25
    run = run_diagram(build_diagram(holding))
    metrics = compute_metrics(holding, run)
    assert not metrics["fell"]
    assert metrics["mean_vx"] == pytest.approx(1.0, rel=0.1)
    speeds = planted_foot_speeds(run, 1.5)
    assert len(speeds) > 400 and np.mean(speeds > SLIDING) < 0.15


@pytest.mark.closed_loop
@pytest.mark.parametrize("physics", PHYSICS)
def test_the_trot_climbs_a_slope_to_its_top(physics):
    """A 10 deg ramp 1.5 m long from x = 1 m: the trot at 1 m/s climbs it
    and walks on at its top, 0.26 m up, roll and pitch under 10 deg."""
    scenario = _on(physics, "trot", 5.0)
    scenario.terrain = Terrain(kind="slope", slope=Slope(start=1.0, angle=10.0, length=1.5))
    run = run_diagram(build_diagram(scenario))
    metrics = compute_metrics(scenario, run)
    top = ground_height(scenario.terrain, 10.0, 0.0)
    assert top == pytest.approx(1.5 * np.sin(np.radians(10.0)))  # 1.5 m along the ramp
    assert not metrics["fell"]
    x, z = metrics["final_position"][0], metrics["final_position"][2]
    assert x > 3.2
    assert z == pytest.approx(top + 0.45, abs=0.03)
    assert np.degrees(max(metrics["max_abs_roll"], metrics["max_abs_pitch"])) < 10.0


@pytest.mark.closed_loop
def test_the_blind_step_down_on_mujoco():
    """step_down.yaml's 5 cm step at x = 1.5 m, 4 s: the robot walks off it
    and on at its height above the lower ground, as on Drake."""
    scenario = _scenario("step_down", 4.0)
    run = run_diagram(build_diagram(scenario))
    assert not run.fell
    assert run.robot_states[-1, 4] > 2.3
    assert run.robot_states[-1, 6] == pytest.approx(0.45 - 0.05, abs=0.02)


@pytest.mark.closed_loop
def test_the_feet_carry_an_unmodelled_payload_alike_on_both_engines():
    """15 kg the controller is not told of, 10 cm ahead of the body origin:
    the standing robot's feet carry it with the robot's own weight, and the
    body sags to the same height on both engines (about 2 cm below 0.45 m:
    the controller does not know of the load)."""
    heights = {}
    for physics in PHYSICS:
        scenario = _on(physics, "stand", 2.0)
        scenario.payload = Payload(15.0, [0.1, 0.0, 0.1])
        run = run_diagram(build_diagram(scenario))
        assert not run.fell
        support = run.contact_forces[run.contact_times > 1.0, :, 2].sum(axis=1)
        assert np.mean(support) == pytest.approx((47.53 + 15.0) * GRAVITY, rel=0.01), physics
        heights[physics] = run.robot_states[-1, 6]
    assert 0.40 < heights["drake"] < 0.44
    assert heights["mujoco"] == pytest.approx(heights["drake"], abs=0.005)


@pytest.mark.closed_loop
def test_weak_actuators_let_the_robot_down_alike_on_both_engines():
    """The actuator model between the controller and either plant: motors of
    2 N m (15 to 18 N m at the joints, less than standing takes) let the
    robot sink and fall, to the same height on both engines; the scenario's
    own motors hold it at 0.45 m."""
    heights = {}
    for physics in PHYSICS:
        for limit in (None, 2.0):
            scenario = _on(physics, "stand", 1.5)
            if limit is not None:
                scenario.actuators = dataclasses.replace(scenario.actuators, motor_torque_limit=limit)
            run = run_diagram(build_diagram(scenario))
            heights[physics, limit] = (run.fell, run.robot_states[-1, 6])
    for physics in PHYSICS:
        assert heights[physics, None][0] is False and heights[physics, None][1] == pytest.approx(0.45, abs=0.01)
        assert heights[physics, 2.0][0] is True and heights[physics, 2.0][1] < 0.2
    assert heights["mujoco", 2.0][1] == pytest.approx(heights["drake", 2.0][1], abs=0.02)
