"""The `cheetah3` command line: its exit statuses and one-line errors,
--version, list, --set, -v/-q and logging, progress on stderr and results on
stdout, Ctrl-C, mutually exclusive options, the default output folder."""

from __future__ import annotations

import json
import logging
import os
import re
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest
import yaml

from cheetah3 import __version__
from cheetah3.diagrams import SCENARIOS_DIR
from cheetah3.diagrams.cli import main
from cheetah3.diagrams.scenario import ScenarioError, load_scenario
from cheetah3.gait.gait_table import GAITS
from cheetah3.package_data import shipped_scenarios
from cheetah3.robot.robot_file import robot_names

TROT = str(SCENARIOS_DIR / "trot.yaml")


def one_line_error(capsys) -> str:
    error = capsys.readouterr().err.strip()
    assert error.count("\n") == 0, error
    return error


def test_version_names_the_installed_distribution(capsys):
    with pytest.raises(SystemExit) as exit_info:
        main(["--version"])
    assert exit_info.value.code == 0
    assert capsys.readouterr().out.strip() == f"cheetah3 {__version__}"
    assert __version__ != "0+unknown"


def test_list_names_the_shipped_scenarios_robots_and_gaits(capsys):
    assert main(["list"]) == 0
    out = capsys.readouterr().out
    sections = {}
    for block in out.strip().split("\n\n"):
        heading, *names = block.splitlines()
        sections[heading] = [name.strip() for name in names]
    assert sections == {"scenarios:": shipped_scenarios(), "robots:": robot_names(), "gaits:": sorted(GAITS)}
    assert {"trot", "stand", "robots/go1"} <= set(sections["scenarios:"])
    assert {"cheetah3", "go1", "mini_cheetah"} <= set(sections["robots:"])
    assert main(["list", "robots"]) == 0
    assert capsys.readouterr().out.split() == robot_names()


def test_a_setting_is_the_same_as_the_value_written_in_the_file(tmp_path):
    data = yaml.safe_load(Path(TROT).read_text())
    data["controller"] = {"mpc": {"horizon": 12}}
    data["commands"][1]["vx"] = 0.8
    data["sensors"] = {"seed": 7}
    data["terrain"] = {"friction": 0.6}
    edited = tmp_path / "trot.yaml"
    edited.write_text(yaml.safe_dump(data))
    settings = ["controller.mpc.horizon=12", "commands[1].vx=0.8", "sensors.seed=7", "terrain.friction=0.6"]
    overridden = load_scenario(TROT, settings)
    assert overridden == load_scenario(edited)
    plain = load_scenario(TROT)
    assert (overridden.controller.mpc.horizon, overridden.commands[1].vx) == (12, 0.8)
    assert (plain.controller.mpc.horizon, plain.commands[1].vx) == (10, 1.0)
    # the other form of a list index, and a whole list as YAML
    assert load_scenario(TROT, ["commands.1.vx=0.8"]).commands[1].vx == 0.8
    one = load_scenario(TROT, ["commands=[{gait: pace, vx: 0.3}]"]).commands
    assert [(c.gait, c.vx) for c in one] == [("pace", 0.3)]
    # the robot too, with its defaults, as `robot: go1` in the file
    go1 = load_scenario(TROT, ["robot=go1"])
    assert go1.controller.stance.foot_damping == pytest.approx(14.04, abs=0.01)
    assert go1.controller == load_scenario(SCENARIOS_DIR / "robots" / "go1.yaml").controller


@pytest.mark.parametrize(
    "setting, message",
    [
        ("controller.mpc.horizon=twelve", "controller.mpc.horizon: expected an integer, got str 'twelve'"),
        ("controller.mpc.horizn=12", "controller.mpc.horizn: unknown field"),
        ("duration=-1", "duration: must be positive, got -1.0"),
        ("commands[0].gait=moonwalk", "commands[0].gait: unknown gait 'moonwalk'"),
        ("commands[9].vx=1", "--set commands[9]: the scenario file's commands has 4 items"),
        ("duration.seconds=1", "--set duration.seconds: duration is not a mapping"),
        ("duration", "--set duration: needs the form FIELD=VALUE"),
        ("sensors.seed=[1", "--set sensors.seed: the value is not YAML"),
    ],
)
def test_a_bad_setting_is_named_in_one_line(capsys, tmp_path, setting, message):
    assert main(["simulate", TROT, "--out", str(tmp_path), "--set", setting]) == 2
    error = one_line_error(capsys)
    assert error.startswith("cheetah3: error: ") and message in error
    assert not (tmp_path / "metrics.json").exists()
    with pytest.raises(ScenarioError, match="^[^\n]*$"):
        load_scenario(TROT, [setting])


@pytest.mark.parametrize(
    "arguments, message",
    [
        (["hardware", "hardware_trot", "--check", "--zero"], "argument --zero: not allowed with argument --check"),
        (["hardware", "hardware_trot", "--check", "--out", "x"], "hardware --check: --out applies to a run"),
        (["hardware", "hardware_trot", "--zero", "--duration", "2"], "hardware --zero: --duration applies to a run"),
        (["hardware", "hardware_trot", "--check", "--gamepad", "/dev/input/event0"], "--gamepad applies to a run"),
        (["simulate", "trot", "-v", "-q"], "argument -q/--quiet: not allowed with argument -v/--verbose"),
        (["simulate", "trot", "--meshcat-host", "*"], "--meshcat-host: applies only with --meshcat"),
        (["simulate", "no_such_scenario"], "scenario: no shipped scenario 'no_such_scenario' (known: "),
        (["simulate", "trot", "--duration", "-2"], "--duration: must be a positive finite number, got -2.0"),
        (["simulate", "trot", "--duration", "inf"], "--duration: must be a positive finite number, got inf"),
        (["simulate", "trot", "--duration", "nan"], "--duration: must be a positive finite number, got nan"),
        (["list", "motors"], "argument kind: invalid choice: 'motors'"),
    ],
)
def test_bad_arguments_exit_2_with_one_line(capsys, tmp_path, monkeypatch, arguments, message):
    monkeypatch.chdir(tmp_path)
    try:
        status = main(arguments)
    except SystemExit as exit_info:
        status = exit_info.code
    assert status == 2
    error = one_line_error(capsys)
    assert error.startswith("cheetah3: error: ") and message in error, error
    assert not (tmp_path / "out").exists()


def test_a_bad_scenario_file_exits_2_with_one_line(tmp_path, capsys):
    bad = tmp_path / "bad.yaml"
    bad.write_text("commands: [{time: 0, gait: moonwalk}]\n")
    assert main(["simulate", str(bad), "--out", str(tmp_path / "out")]) == 2
    assert "commands[0].gait: unknown gait 'moonwalk'" in one_line_error(capsys)
    assert main(["simulate", str(tmp_path / "missing.yaml"), "--out", str(tmp_path / "out")]) == 2
    assert "cannot read the scenario" in one_line_error(capsys)
    assert not (tmp_path / "out" / "metrics.json").exists()


def test_logging_goes_to_stderr_at_info_by_default_and_follows_v_and_q(capsys, monkeypatch):
    import cheetah3.diagrams.cli as cli

    def logging_command(args) -> int:
        modes = logging.getLogger("cheetah3.modes")
        modes.debug("a debug line")
        modes.info("operator mode: passive -> stand_up")
        modes.warning("a warning line")
        modes.error("an error line")
        return 0

    monkeypatch.setattr(cli, "list_names", logging_command)
    root_level = logging.getLogger().level
    expected = {
        (): {"INFO", "WARNING", "ERROR"},
        ("-v",): {"DEBUG", "INFO", "WARNING", "ERROR"},
        ("-q",): {"WARNING", "ERROR"},
        ("-qq",): {"ERROR"},
    }
    for options, shown in expected.items():
        assert main(["list", *options]) == 0
        captured = capsys.readouterr()
        assert captured.out == ""
        levels = ("DEBUG", "INFO", "WARNING", "ERROR")
        assert {level for level in levels if f"cheetah3.modes: {level}: " in captured.err} == shown, captured.err
    # nothing left behind for a caller in Python
    assert logging.getLogger().level == root_level
    assert not any(type(handler).__name__ == "_StderrHandler" for handler in logging.getLogger().handlers)


@pytest.mark.closed_loop
def test_a_run_writes_its_outputs_results_on_stdout_progress_on_stderr(tmp_path, capsys):
    out = tmp_path / "run"
    assert main(["simulate", str(SCENARIOS_DIR / "demo.yaml"), "--out", str(out), "--duration", "1.5"]) == 0
    captured = capsys.readouterr()
    metrics = json.loads((out / "metrics.json").read_text())
    for key in ("fell", "time_of_fall", "duration", "mean_vx", "rms_vx_error", "max_abs_roll", "final_position"):
        assert key in metrics
    assert metrics["duration"] == pytest.approx(1.5)
    assert metrics["fell"] is False and metrics["time_of_fall"] is None and not metrics["interrupted"]
    # the demo starts crouched at 0.35 m and stands up towards 0.45 m
    assert metrics["final_position"][2] > 0.40
    assert set(metrics["mpc_solve_ms"]) == {"median", "p99", "max"} and metrics["mpc_failures"] == 0
    assert (out / "run.rrd").stat().st_size > 10_000
    for plot in ("velocity_tracking", "orientation", "ground_reaction_forces", "mpc_solve_times"):
        assert (out / f"{plot}.png").stat().st_size > 10_000
    assert "did not fall" in captured.out and f"wrote metrics.json, plots, run.rrd in {out}" in captured.out
    assert "simulating" not in captured.out and "%" not in captured.out
    assert "simulating: 100%" in captured.err and "1.50/1.50 s" in captured.err
    # Drake's misleading deformable-contact warning about the half-space ground is gone
    assert "half spaces" not in captured.err


@pytest.mark.closed_loop
def test_the_default_output_folder_settings_and_quiet(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    arguments = ["simulate", "stand", "--duration", "0.5", "--no-recording", "-q"]
    assert main([*arguments, "--set", "controller.mpc.horizon=12", "--set", "sensors.seed=3"]) == 0
    captured = capsys.readouterr()
    assert "horizon 12" in captured.out
    assert captured.err == ""  # -q: no progress, no INFO lines
    metrics = json.loads((tmp_path / "out" / "stand" / "metrics.json").read_text())
    assert metrics["duration"] == pytest.approx(0.5) and not metrics["fell"]
    assert not (tmp_path / "out" / "stand" / "run.rrd").exists()


@pytest.mark.closed_loop
def test_the_hardware_path_logs_its_mode_changes(tmp_path, capsys):
    arguments = ["hardware", "hardware_stand_up", "--emulate", "--out", str(tmp_path), "--duration", "0.6"]
    assert main([*arguments, "--no-recording", "--set", "hardware.realtime_priority=0"]) == 0
    captured = capsys.readouterr()
    assert "cheetah3.modes: INFO: operator mode: passive -> stand_up" in captured.err
    assert "loop: period p50" in captured.out
    assert json.loads((tmp_path / "metrics.json").read_text())["duration"] == pytest.approx(0.6)


@pytest.mark.closed_loop
def test_ctrl_c_writes_what_the_run_has_and_exits_130(tmp_path):
    out = tmp_path / "run"
    command = [sys.executable, "-m", "cheetah3.diagrams.cli", "simulate", "trot", "--duration", "60"]
    environment = dict(os.environ, PYTHONUNBUFFERED="1")
    process = subprocess.Popen(
        [*command, "--out", str(out), "--no-recording"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        env=environment,
        text=True,
    )
    errors: list[str] = []
    reader = threading.Thread(target=lambda: errors.extend(iter(lambda: process.stderr.read(1), "")), daemon=True)
    reader.start()
    deadline = time.monotonic() + 120

    def simulated() -> float:  # the progress bar's latest simulated time (it skips updates it has no time for)
        shown = re.findall(r"([\d.]+)/60\.00 s", "".join(errors))
        return float(shown[-1]) if shown else 0.0

    # interrupt once the run is half a simulated second in
    while simulated() < 0.5 and process.poll() is None and time.monotonic() < deadline:
        time.sleep(0.1)
    assert process.poll() is None, "".join(errors)[-2000:]
    process.send_signal(signal.SIGINT)
    try:
        stdout, rest = process.communicate(timeout=120)  # what the reader thread had not read yet
    finally:
        process.kill()
    reader.join(timeout=5)
    errors.append(rest or "")
    assert process.returncode == 130, "".join(errors)[-2000:]
    metrics = json.loads((out / "metrics.json").read_text())
    assert metrics["interrupted"] is True
    assert 0.5 <= metrics["duration"] < 60.0
    assert not metrics["fell"]
    assert "interrupted at" in stdout
    assert "Ctrl-C" in "".join(errors)
