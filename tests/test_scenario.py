"""Scenario files and the command line: good files load, bad ones give one
line that names the field, and exit code 2."""

import logging

import pytest

from cheetah3.diagrams import SCENARIOS_DIR
from cheetah3.diagrams.scenario import ScenarioError, load_scenario, parse_scenario
from cheetah3.package_data import scenario_path

SHIPPED = sorted(path.stem for path in SCENARIOS_DIR.glob("*.yaml"))


def test_every_scenario_of_the_paper_is_shipped():
    expected = {"stand", "trot", "demo", "flying_trot", "pace", "bound", "pronk", "gallop", "three_legged"}
    assert expected | {"gallop_fast_legs", "gait_transitions", "kick", "hardware_trot"} <= set(SHIPPED)


@pytest.mark.parametrize("name", SHIPPED)
def test_shipped_scenarios_load(name):
    scenario = load_scenario(SCENARIOS_DIR / f"{name}.yaml")
    assert scenario.duration > 0 and scenario.commands


@pytest.mark.parametrize(
    "text, message",
    [
        ("durration: 3", "durration: unknown field"),
        ("commands: [{time: 0, gait: trot, vx: .nan}]", "commands[0].vx: must be a finite number, got nan"),
        ("commands: [{time: 0, gait: trot, yaw_rate: .inf}]", "commands[0].yaw_rate: must be a finite number, got inf"),
        ("disturbances: [{time: 1, force: [.nan, 0, 0]}]", "disturbances[0].force[0]: must be a finite number"),
        ("controller: {mpc: {mu: -.inf}}", "controller.mpc.mu: must be a finite number, got -inf"),
        ("sensors: {imu: {gyro_bias: [0, .inf, 0]}}", "sensors.imu.gyro_bias[1]: must be a finite number, got inf"),
        ("commands: [{time: 0, gait: trot, vx: 40}]", "commands[0].vx: must lie in [-8, 8] m/s, got 40.0"),
        (
            "commands: [{time: 0, mode: fly}]",
            "commands[0].mode: unknown operator mode 'fly'; choose one of passive, stand_up, locomotion, lie_down, "
            "damped_stop",
        ),
        ("hardware: {modes: {kp: [1, 2]}}", "hardware.modes.kp: needs 3 values, got [1.0, 2.0]"),
        ("hardware: {modes: {kd: [1, -2, 3]}}", "hardware.modes.kd: each value must not be negative, got -2.0"),
        ("duration: fast", "duration: expected a number, got str 'fast'"),
        ("duration: -1", "duration: must be positive"),
        ("controller: {mpc: {horizon: 0}}", "controller.mpc.horizon: must be at least 1"),
        ("controller: {mpc: {horizon: 2.5}}", "controller.mpc.horizon: expected an integer"),
        (
            "controller: {mpc: {step: 0.0333}}",
            "controller.mpc.step: 0.0333 s is not a multiple of leg_control_period 0.001 s",
        ),
        ("controller: {mpc: {mu: 0}}", "controller.mpc.mu: must be positive"),
        (
            "{robot: mini_cheetah, controller: {leg_control_period: 0.002}}",
            "controller.leg_control_period: 0.002 s does not divide the stand gait's MPC step (0.013 s)",
        ),
        ("controller: {mpc: {solver: qpoases}}", "controller.mpc.solver: unknown value 'qpoases'; choose one of"),
        ("controller: {mpc: {f_min: 700}}", "controller.mpc.f_min: must be below f_max (666.0 N), got 700.0"),
        ("controller: {estimator: {trust_window: 0.7}}", "controller.estimator.trust_window: must lie in [0, 0.5]"),
        (
            "controller: {contact_detection: {force_sigma: 0}}",
            "controller.contact_detection.force_sigma: must be positive, got 0.0",
        ),
        ("commands: [{time: 0, gait: gallopp}]", "commands[0].gait: unknown gait 'gallopp'"),
        ("commands: [{time: 2, gait: trot}, {time: 1, gait: stand}]", "commands[1].time: 1.0 s comes before"),
        ("commands: [{time: 0, gait: trot, speed: 2}]", "commands[0].speed: unknown field"),
        ("terrain: {friction: -0.5}", "terrain.friction: must be positive"),
        ("terrain: {kind: lava}", "terrain.kind: unknown terrain 'lava'"),
        ("terrain: {kind: stairs, stairs: {rise: 0.5}}", "terrain.stairs.rise: must lie in (0, 0.3] m"),
        ("terrain: {stairs: {steps: 0}}", "terrain.stairs.steps: must be at least 1"),
        ("terrain: {rough: {amplitude: -0.01}}", "terrain.rough.amplitude: must lie in [0, 0.2] m"),
        ("terrain: {debris: {region: [1, 0, 0, 1]}}", "terrain.debris.region: needs [x_min, x_max, y_min, y_max]"),
        ("terrain: {debris: {mass: 0}}", "terrain.debris.mass: must be positive"),
        ("payload: {mass: -3}", "payload.mass: must not be negative"),
        ("state_source: oracle", "state_source: unknown source 'oracle'"),
        ("contact_approximation: hydro", "contact_approximation: unknown approximation 'hydro'"),
        ("controller: {swing: {horizontal_fraction: 0}}", "controller.swing.horizontal_fraction: must lie in (0, 1]"),
        (
            "controller: {swing: {horizontal_ramp_fraction: 0.6}}",
            "controller.swing.horizontal_ramp_fraction: must lie in (0, 0.5]",
        ),
        ("sensors: {imu: {gyro_noise: -1}}", "sensors.imu.gyro_noise: must not be negative"),
        ("duration: [", "not valid YAML"),
        ("actuators: {voltage: 0}", "actuators.voltage: must be positive"),
    ],
)
def test_bad_scenarios_name_the_field(text, message):
    with pytest.raises(ScenarioError) as error:
        parse_scenario(text, "bad.yaml")
    assert str(error.value).startswith("bad.yaml: ")
    assert message in str(error.value)
    assert "\n" not in str(error.value)


def test_the_mpc_steps_old_name_names_the_new_one():
    """controller.mpc.dt became controller.mpc.step: a file, or a --set,
    with the old key is told the new one, in one line."""
    with pytest.raises(ScenarioError) as error:
        parse_scenario("controller: {mpc: {dt: 0.02}}", "old.yaml")
    assert str(error.value) == "old.yaml: controller.mpc.dt: renamed to controller.mpc.step"
    with pytest.raises(ScenarioError) as error:
        parse_scenario("", "old.yaml", settings=["controller.mpc.dt=0.02"])
    assert str(error.value) == "old.yaml: controller.mpc.dt: renamed to controller.mpc.step"
    assert parse_scenario("controller: {mpc: {step: 0.02}}").controller.mpc.step == 0.02


def test_a_command_beyond_its_gaits_envelope_is_allowed_and_warned_once(caplog):
    text = """
commands:
  - {time: 0.0, gait: trot, vx: 1.5}
  - {time: 2.0, gait: trot, vx: 2.0}
  - {time: 4.0, gait: trot, vx: 2.2}
  - {time: 6.0, gait: bound, vx: 2.5}
"""
    with caplog.at_level(logging.WARNING, logger="cheetah3.scenario"):
        scenario = parse_scenario(text, "fast.yaml")
    assert scenario.commands[2].vx == 2.2  # allowed
    assert [record.getMessage() for record in caplog.records] == [
        "commands[1].vx: 2 m/s is beyond the trot's measured envelope (1.5 m/s with the default motors); "
        "running it anyway"
    ]


def test_the_envelope_warning_reads_the_scenarios_motors(caplog):
    """The gallop's measured envelope is 3 m/s on the default motors (15
    rad/s legs at 65 V); at 130 V (30 rad/s legs) it scales to 6 m/s, so the
    shipped 6 m/s gallop is within it and 7 m/s is beyond it, said with both."""
    fast = "actuators: {voltage: 130.0}\n"
    text = """
commands:
  - {time: 0.0, gait: gallop, vx: 1.0}
  - {time: 2.0, gait: gallop, vx: %g}
"""
    with caplog.at_level(logging.WARNING, logger="cheetah3.scenario"):
        parse_scenario(fast + text % 6.0, "fast_legs.yaml")
        assert caplog.records == []
        load_scenario(scenario_path("gallop_fast_legs"))
        assert caplog.records == []
        parse_scenario(fast + text % 7.0, "faster.yaml")
        parse_scenario(text % 6.0, "default_legs.yaml")
    assert [record.getMessage() for record in caplog.records] == [
        "commands[1].vx: 7 m/s is beyond the gallop's measured envelope (3 m/s with the default motors, 6 m/s "
        "scaled to these motors' no-load speeds); running it anyway",
        "commands[1].vx: 6 m/s is beyond the gallop's measured envelope (3 m/s with the default motors); "
        "running it anyway",
    ]
