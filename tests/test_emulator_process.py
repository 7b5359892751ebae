"""The real hardware path across processes: `cheetah3 emulate` serves the
emulated robot on unix_datagram CAN buses and a pseudo-terminal VectorNav,
`cheetah3 hardware --check` reads its wiring, and `cheetah3 hardware` runs
the controller on it as on a robot; then the emulator is killed mid-run, and
the host must damp, leave motor mode, say so in one line and still write its
metrics."""

import json
import re
import signal
import subprocess
import sys
import threading
import time

import pytest
import yaml

TROT_SPEED = 0.5  # m/s, from 2 s
KILL_AT = 11.0  # s of emulated time: 10 s of trotting (from 1 s) before the emulator dies
# of the frames sent before the kill, the replies that missed their
# deadline: 0.1-0.6 % on an idle 2-core machine, 3 % with another test
# running beside it, 15-22 % with two simulations beside it (the robot
# trotted on); a reply that comes after its deadline is read before the next
# round's frames go out, a round late
LATE_REPLY_BOUND = 0.3
# and of those, the ones not read that way (still on their way when the next
# round went out, then taken for that round's: 3.3 % with two simulations
# beside it); a motor that stops answering trips the supervisor instead
LOST_REPLY_BOUND = 0.05


def _command(*arguments):
    return [sys.executable, "-m", "cheetah3.diagrams.cli", *arguments]


def _status(line: str) -> dict | None:
    match = re.match(r"emulator: t ([\d.]+) s, body x ([-+\d.]+) y ([-+\d.]+) z ([\d.]+) m, .* fallen (\w+)", line)
    if match is None:
        return None
    t, x, y, z, fallen = match.groups()
    return {"t": float(t), "x": float(x), "y": float(y), "z": float(z), "fallen": fallen == "yes"}


@pytest.fixture
def scenario_file(tmp_path):
    scenario = {
        "duration": 20.0,
        "controller": {"leg_control_period": 0.002, "mpc": {"step": 0.032}},
        "commands": [
            {"time": 0.0, "gait": "stand"},
            {"time": 1.0, "gait": "trot"},
            {"time": 2.0, "gait": "trot", "vx": TROT_SPEED},
        ],
        "hardware": {
            "interface": "unix_datagram",
            "channel_prefix": str(tmp_path / "can"),
            "imu_port": str(tmp_path / "imu"),
            # the emulator's Python boards answer a round in about 0.5 ms
            # (a robot's motors in about 0.1 ms): the budget leaves room
            "reply_budget": 0.0012,
        },
    }
    path = tmp_path / "robot.yaml"
    path.write_text(yaml.safe_dump(scenario))
    return path


@pytest.mark.realtime
def test_the_host_trots_on_the_emulator_process_and_damps_when_it_dies(scenario_file, tmp_path):
    emulator = subprocess.Popen(
        _command("emulate", str(scenario_file)), stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True
    )
    host = None
    timer = threading.Timer(150.0, emulator.kill)  # a hung emulator must not hang the suite
    timer.start()
    try:
        ready = next((line for line in emulator.stdout if line.startswith("emulator: ready")), None)
        assert ready is not None, "the emulator never became ready"
        # the wiring check first, as on a robot: every motor and the IMU read, nothing enabled
        check = subprocess.run(
            _command("hardware", str(scenario_file), "--check"), capture_output=True, text=True, timeout=120
        )
        assert check.returncode == 0, check.stdout + check.stderr
        assert "wiring check passed: 12 of 12 motors answered" in check.stdout
        host_output = tmp_path / "host.log"
        with open(host_output, "w") as log:
            host = subprocess.Popen(
                _command("hardware", str(scenario_file), "--out", str(tmp_path / "out"), "--no-recording"),
                stdout=log,
                stderr=subprocess.STDOUT,
                text=True,
            )
            # a host that ends early (a fall, a fault) stops the emulator's clock: end its output too
            threading.Thread(target=lambda: host.wait() is not None and emulator.kill(), daemon=True).start()
            statuses = []
            emulator_lines = []
            for line in emulator.stdout:
                emulator_lines.append(line.strip())
                status = _status(line)
                if status is not None:
                    statuses.append(status)
                    if status["t"] >= KILL_AT - 1e-6:
                        break
            emulator.send_signal(signal.SIGKILL)
            killed_at = time.monotonic()
            assert host.wait(timeout=60) == 0
            stop_time = time.monotonic() - killed_at
        output = host_output.read_text()
    finally:
        timer.cancel()
        emulator.kill()
        if host is not None and host.poll() is None:
            host.kill()

    # trotting until the kill, on the ground truth of the emulator
    assert statuses and statuses[-1]["t"] >= KILL_AT - 1e-6, "\n".join(emulator_lines + output.splitlines()[-20:])
    assert not any(status["fallen"] for status in statuses)
    assert all(status["z"] > 0.35 for status in statuses)
    distance = statuses[-1]["x"] - next(s["x"] for s in statuses if s["t"] >= 2.0 - 1e-6)
    assert distance > 0.8 * TROT_SPEED * (KILL_AT - 2.0)

    # the supervisor ran the whole time before the kill, with few replies missed
    loop_line = r"t ([\d.]+) s: loop .*? missed replies (\d+) \(read late (\d+)\); supervisor (\w+)"
    progress = [(float(t), int(missed), int(late), state) for t, missed, late, state in re.findall(loop_line, output)]
    before_kill = [entry for entry in progress if entry[0] <= KILL_AT - 1.0]
    assert len(before_kill) >= 5
    assert all(state == "running" for *_, state in before_kill)
    t, missed, late, _ = before_kill[-1]
    frames_sent = 12 * t / 0.002
    loop_lines = "\n".join(line for line in output.splitlines() if "s: loop" in line)
    assert missed <= LATE_REPLY_BOUND * frames_sent, loop_lines
    assert missed - late <= LOST_REPLY_BOUND * frames_sent, loop_lines

    # the kill: one line naming the fault, damping, then out of motor mode, metrics written
    faults = [line for line in output.splitlines() if "safety fault" in line]
    # the motors stop answering together: the fault names those that reached the limit first
    assert len(faults) == 1 and re.search(r"no reply from \d+ motor\(s\)", faults[0]), faults
    assert "Traceback" not in output
    assert stop_time < 15.0
    metrics = json.loads((tmp_path / "out" / "metrics.json").read_text())
    assert metrics["supervisor_state"] == "stopped"
    assert metrics["supervisor_fault"].startswith("no reply from")
    assert KILL_AT - 1.0 < metrics["duration"] < KILL_AT + 5.0  # ended by the fault, not by the scenario
