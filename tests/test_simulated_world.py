"""The one simulated world (diagrams.simulated_world): the engines come from
one registry, and the emulated robot behind the motor boards is the world
`simulate` runs: its payload, kicks and torque-speed limits act there too,
and the same scenario gives the same plant-side motion on both."""

import can
import numpy as np
import pytest

from cheetah3.diagrams import SCENARIOS_DIR
from cheetah3.diagrams.emulated_robot import EmulatedRobot
from cheetah3.diagrams.emulator import MAX_PERIODS_A_ROUND, EmulatorCounters, advance_round
from cheetah3.diagrams.hardware_buses import motor_layout
from cheetah3.diagrams.physics_engines import ENGINES, PHYSICS_ENGINES, EnginePlant, RobotStart, engine_plant
from cheetah3.diagrams.runner import build_diagram, recorded_run, run_diagram, start_simulator
from cheetah3.diagrams.scenario import Disturbance, Payload, load_scenario
from cheetah3.diagrams.simulated_world import SimulatedWorld
from cheetah3.hardware.motor_protocol import MotorCommand, pack_command
from cheetah3.robot.actuator_model import delivered_torques
from cheetah3.robot.robot_description import GRAVITY
from cheetah3.robot.robot_state import LINEAR_VELOCITY, POSITION, RobotState


def test_the_engines_are_the_registrys_and_each_builds_the_same_world(description):
    """The scenario's engines are the registry's; every engine's world has
    the same ports and starts the same robot at rest at its start."""
    assert PHYSICS_ENGINES == tuple(ENGINES)
    scenario = load_scenario(SCENARIOS_DIR / "kick.yaml")
    start = RobotStart(0.5, description.standing_joint_positions(0.45))
    states = []
    for physics in PHYSICS_ENGINES:
        assert issubclass(engine_plant(physics), EnginePlant)
        scenario.physics = physics
        world = SimulatedWorld(scenario, description, start=start)
        ports = {world.get_output_port(i).get_name() for i in range(world.num_output_ports())}
        assert {"ground_truth", "measured_torques", "foot_contacts", "imu", "joint_encoders"} <= ports
        assert world.num_input_ports() == 1 and world.get_input_port(0).get_name() == "joint_torques"
        assert world.HasSubsystemNamed("disturbances") and world.HasSubsystemNamed("actuators")
        context = world.CreateDefaultContext()
        states.append(world.robot_state(context))
        np.testing.assert_allclose(world.plant.robot_state(context), states[-1], atol=1e-12)
    np.testing.assert_allclose(states[0], states[1], atol=1e-12)
    assert states[0][POSITION][2] == 0.5


def _emulated_robot(scenario, start: RobotStart) -> tuple[EmulatedRobot, list]:
    """The emulated robot of `scenario` on virtual buses nothing else uses
    (its motors get no frames: limp, unless a test commands them)."""
    layout = motor_layout(scenario)
    buses = {channel: can.Bus(interface="virtual", channel=f"world-{channel}") for channel in layout.channels}
    rig = EmulatedRobot(scenario, scenario.robot_description(), layout, buses, start)
    return rig, list(buses.values())


@pytest.mark.parametrize("physics", PHYSICS_ENGINES)
def test_the_limp_emulated_robot_is_the_simulated_world_unpowered(physics, description):
    """The emulated robot's motors limp (no frames) and the simulated world
    with no torques, one seed: the same motion and the same IMU readings,
    noise and all, bit for bit (the rig's world is the one simulate builds,
    and its random sources draw their seeds in the same order)."""
    from pydrake.common import RandomGenerator
    from pydrake.systems.analysis import Simulator

    scenario = load_scenario(SCENARIOS_DIR / "hardware_trot.yaml")
    scenario.physics = physics
    scenario.sensors.seed = 4
    rig, buses = _emulated_robot(scenario, None)
    try:
        world = SimulatedWorld(scenario, description)
        simulator = Simulator(world)
        context = simulator.get_mutable_context()
        world.SetRandomContext(context, RandomGenerator(4))
        world.GetInputPort("joint_torques").FixValue(context, np.zeros(12))
        simulator.Initialize()
        for _ in range(25):  # 50 ms, the robot sagging
            rig.advance()
            simulator.AdvanceTo(rig.time)
            np.testing.assert_array_equal(rig.robot_state(), world.robot_state(context))
            np.testing.assert_array_equal(rig.imu_sample(), world.GetOutputPort("imu").Eval(context))
        assert rig.robot_state()[POSITION][2] < scenario.starting_body_height - 0.005
        # the orientation's noise, drawn on each quaternion component, leaves it off unit length
        assert abs(np.linalg.norm(rig.imu_sample()[0:4]) - 1.0) > 1e-5
    finally:
        for bus in buses:
            bus.shutdown()


def test_a_kick_pushes_the_emulated_robot_with_its_payload_on(description):
    """In the air, the motors limp: a hardware scenario's 0.1 s, 200 N kick
    gives the emulated robot and its 20 kg payload 20 N s sideways, and
    gravity takes its own (the payload's mass counted in both)."""
    scenario = load_scenario(SCENARIOS_DIR / "hardware_trot.yaml")
    scenario.payload = Payload(20.0, [0.0, 0.0, 0.0])
    scenario.disturbances = [Disturbance(time=0.0, duration=0.1, force=[0.0, 200.0, 0.0])]
    rig, buses = _emulated_robot(scenario, RobotStart(2.0, description.standing_joint_positions(0.45)))
    try:
        for _ in range(100):  # 0.2 s of 2 ms rounds
            rig.advance()
        plant = rig.world.plant.system
        plant_context = plant.GetMyContextFromRoot(rig.context)
        mass = plant.CalcTotalMass(plant_context)
        assert mass == pytest.approx(description.total_mass + 20.0, rel=1e-9)
        momentum = mass * plant.CalcCenterOfMassTranslationalVelocityInWorld(plant_context)
        assert momentum[1] == pytest.approx(20.0, rel=0.01)
        assert momentum[0] == pytest.approx(0.0, abs=0.05)
        assert momentum[2] == pytest.approx(-mass * GRAVITY * rig.time, rel=0.01)  # falling, untouched
        assert rig.robot_state()[LINEAR_VELOCITY][1] > 0.2
    finally:
        for bus in buses:
            bus.shutdown()


def test_the_emulated_motors_torque_goes_through_the_torque_speed_limits(description):
    """One knee driven by its motor's feed-forward torque, the robot in the
    air, its drives at 20 V (the knee's no-load speed 4.2 rad/s): the knee
    speeds up until the torque-speed curve leaves it little torque; what
    the world delivers is the actuator model's of the motor's torque, below
    it, and the knee never passes its no-load speed."""
    scenario = load_scenario(SCENARIOS_DIR / "hardware_trot.yaml")
    scenario.actuators.voltage = 20.0
    no_load = scenario.actuators.no_load_speeds()[2]
    rig, buses = _emulated_robot(scenario, RobotStart(2.0, description.standing_joint_positions(0.45)))
    try:
        assignment = next(m for m in rig.layout.motors if m.joint == 2)  # the front right knee's motor
        knee = rig.boards[rig.layout.channels.index(assignment.channel)].motors[assignment.can_id]
        knee.motor_mode = True
        knee.command = MotorCommand(torque=40.0)
        speeds = []
        for _ in range(30):  # 60 ms
            knee.last_command_time = rig.time  # a fresh frame every round, as the host sends
            rig.advance()
            speeds.append(rig.robot_state()[25 + 2])
        law = np.zeros(12)
        law[2] = knee.torque(rig.time)
        assert law[2] == pytest.approx(40.0, abs=0.2)  # the codec's quantisation of the command
        delivered = rig.delivered_torques()
        expected = delivered_torques(scenario.actuators, law, rig.robot_state()[25:37])
        np.testing.assert_allclose(delivered, expected, atol=1e-9)
        assert delivered[2] < 0.5 * law[2]
        assert 0.8 * no_load < max(speeds) < no_load
    finally:
        for bus in buses:
            bus.shutdown()


# The comparison of simulate and hardware --emulate: what legitimately
# differs, and so the tolerances.
STAND_HEIGHT_TOLERANCE = 0.002  # m: the codec's position step (3.8e-4 rad) on a 0.7 m leg is 0.3 mm
START_RISE = 0.015  # m: the hardware start (see the test) lifts the emulated body ~1 cm for 0.3 s
HEIGHT_TOLERANCE = 0.01  # m, after the start: the trot's stances, timed a tick apart
ORIENTATION_TOLERANCE = 0.05  # rad
JOINT_TOLERANCE = 0.15  # rad: a swing leg, its lift-off a tick apart
KICK_TOLERANCE = 0.15  # of the kick's change of sideways speed


@pytest.fixture(scope="module")
def simulated_and_emulated():
    """hardware_trot (stand, trot in place from 1 s, at 0.5 m/s from 2 s;
    the MPC in the loop, so that no planner process's timing enters), with
    a 10 kg payload off the body's centre and a 30 N s sideways kick at 3 s,
    for 5 s: by `simulate` and by `hardware --emulate` (in-process, in lock
    step, unpaced)."""

    def scenario():
        scenario = load_scenario(SCENARIOS_DIR / "hardware_trot.yaml")
        scenario.controller.mpc.planner = "in_loop"
        scenario.duration = 5.0
        scenario.payload = Payload(10.0, [0.05, 0.0, 0.05])
        scenario.disturbances = [Disturbance(time=3.0, duration=0.1, force=[0.0, 300.0, 0.0])]
        return scenario

    simulated = run_diagram(build_diagram(scenario()))
    run = build_diagram(scenario(), hardware=True, emulate=True)
    try:
        simulator = start_simulator(run)
        simulator.AdvanceTo(run.scenario.duration)
        emulated = recorded_run(run, simulator.get_context())
    finally:
        run.station.close()
        run.controller.close()
    return scenario(), simulated, emulated


@pytest.mark.closed_loop
def test_simulate_and_emulate_give_the_same_plant_side_motion(simulated_and_emulated, description):
    """The same scenario on `simulate` and on `hardware --emulate`: the same
    world (payload, kick, actuators, IMU noise from the same seed) under the
    same controller, so the same motion within what legitimately differs:

    * the codec: a joint velocity goes as 12 bits over +-65 rad/s, truncated,
      so a joint at rest reads half a step (0.016 rad/s) slow; on the leg
      (thigh and shank, 0.69 m) that is a 1.1 cm/s error of the leg odometry
      the estimator walks on: the body's horizontal place may part from the
      simulated one at that rate, 5.5 cm over the 5 s (after a centimetre
      at the start). Positions (16 bits over +-12.5 rad: 0.3 mm at the foot)
      and torques (12 bits over +-250 N m: 0.12 N m) matter far less; the
      stand's height agrees within STAND_HEIGHT_TOLERANCE.
    * the loop: on the robot the motors close their PD every plant step and
      the controller sees each reply a tick later; a hardware run starts
      with the supervisor's enable sequence (the legs limp for its first
      ticks), after which the emulated body rises about a centimetre and
      settles by 0.5 s (START_RISE). Lift-offs and touchdowns may then fall
      a tick apart (JOINT_TOLERANCE, HEIGHT_TOLERANCE, ORIENTATION_TOLERANCE).

    Each of the payload's sag (1.5 cm), the kick (11 cm sideways) and its
    roll set the emulated robot apart by more than these when the emulated
    world lacks it, as it once did."""
    scenario, simulated, emulated = simulated_and_emulated
    np.testing.assert_array_equal(simulated.times, emulated.times)
    t, a, b = simulated.times, simulated.robot_states, emulated.robot_states
    assert not simulated.fell and not emulated.fell
    assert a[-1, 4] > 1.2  # it walked
    # the codec's velocity step, at rest half of it; its drift of the leg odometry
    bias = 0.5 * 130.0 / (2**12 - 1)
    drift = (description.thigh_length + description.shank_length) * bias
    horizontal = np.abs(a[:, 4:6] - b[:, 4:6])
    assert np.all(horizontal <= 0.01 + drift * t[:, None]), np.max(horizontal - drift * t[:, None], axis=0)
    height = np.abs(a[:, 6] - b[:, 6])
    assert np.max(height) < START_RISE and np.max(height[t >= 0.5]) < HEIGHT_TOLERANCE
    angles = [
        np.arccos(
            np.clip(
                (np.trace(RobotState.from_vector(x).rotation.T @ RobotState.from_vector(y).rotation) - 1) / 2, -1, 1
            )
        )
        for x, y in zip(a, b)
    ]
    assert np.max(angles) < ORIENTATION_TOLERANCE
    assert np.max(np.abs(a[:, 7:19] - b[:, 7:19])) < JOINT_TOLERANCE
    # the payload: the stand's height (sagged by it) agrees
    stand = (t >= 0.5) & (t <= 1.0)
    assert scenario.starting_body_height - np.mean(a[stand, 6]) > 0.01  # it sagged
    assert np.mean(a[stand, 6]) == pytest.approx(np.mean(b[stand, 6]), abs=STAND_HEIGHT_TOLERANCE)
    # the kick: the same change of sideways speed
    before, after = (t >= 2.7) & (t < 3.0), (t >= 3.1) & (t < 3.4)
    kicked = [np.mean(x[after, 23]) - np.mean(x[before, 23]) for x in (a, b)]
    assert kicked[0] > 0.2
    assert kicked[1] == pytest.approx(kicked[0], rel=KICK_TOLERANCE)


def test_a_round_with_a_late_hosts_tick_advances_the_world_a_period_for_it(description):
    """A host that ran late sends its next tick's frames before the emulator
    has read the last tick's: the round answers both and the world advances
    a control period for each (its clock stays the host's tick count, so
    that the emulator's status lines keep the host's time). A longer backlog
    (an emulator behind the host) advances MAX_PERIODS_A_ROUND and merges
    the rest, so that the next round is answered at once; a round of one
    tick advances one."""
    scenario = load_scenario(SCENARIOS_DIR / "hardware_trot.yaml")
    rig, buses = _emulated_robot(scenario, RobotStart(2.0, description.standing_joint_positions(0.45)))
    hosts = {channel: can.Bus(interface="virtual", channel=f"world-{channel}") for channel in rig.layout.channels}
    period = scenario.controller.leg_control_period
    counters = EmulatorCounters()
    try:
        for ticks in (2, 1, 3):
            for _ in range(ticks):
                for motor in rig.layout.motors:
                    frame = pack_command(MotorCommand(torque=1.0), motor.ranges)
                    message = can.Message(arbitration_id=motor.can_id, data=frame, is_extended_id=False)
                    hosts[motor.channel].send(message)
            assert rig.answer_frames() == 12 * ticks
            assert rig.every_motor_commanded() and rig.rounds_commanded() == ticks
            advance_round(rig, counters, rig.every_motor_commanded())
        assert MAX_PERIODS_A_ROUND == 2  # the three ticks' round: two periods, one tick merged
        assert rig.time == pytest.approx(5 * period, abs=1e-12)
        assert (counters.rounds, counters.caught_up, counters.merged, counters.incomplete_rounds) == (5, 2, 1, 0)
        # a round that ends with frames missing (none came: the host stopped) still advances one period
        advance_round(rig, counters, rig.every_motor_commanded())
        assert rig.time == pytest.approx(6 * period, abs=1e-12) and counters.incomplete_rounds == 1
    finally:
        for bus in [*buses, *hosts.values()]:
            bus.shutdown()
