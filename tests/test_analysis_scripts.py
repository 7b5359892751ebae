"""Every script under analysis/ runs in the suite: each one that no other
test runs is run here through its own command line on its tiniest setting
(a few simulated seconds, one worker), so that an interface change breaks a
test, not a user; and a new script that no test names fails the first test."""

import json
import re
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

ANALYSIS = Path(__file__).resolve().parents[1] / "analysis"
TESTS = Path(__file__).resolve().parent
NUMBER = r"[-+]?\d+(?:\.\d+)?"


def test_every_analysis_script_is_named_in_a_test():
    """Each analysis/NAME.py is named (as analysis.NAME, analysis/NAME.py or
    `from analysis import NAME`) in a test file other than this one's list."""
    scripts = sorted(path.stem for path in ANALYSIS.glob("*.py") if path.stem != "__init__")
    texts = [path.read_text() for path in TESTS.glob("test_*.py") if path.name != Path(__file__).name]
    this = Path(__file__).read_text()
    run_here = set(re.findall(r"from analysis import (\w+)", this))

    def named(script: str) -> bool:
        patterns = (f"analysis.{script}", f"analysis/{script}.py", f"from analysis import {script}")
        return script in run_here or any(pattern in text for text in texts for pattern in patterns)

    assert len(scripts) >= 20
    assert [script for script in scripts if not named(script)] == []


def _numbers(line: str) -> list[float]:
    return [float(value) for value in re.findall(NUMBER, line)]


@pytest.mark.closed_loop
def test_sim_to_sim_on_both_engines_and_its_table(tmp_path, capsys):
    from analysis import sim_to_sim

    out = tmp_path / "sim_to_sim"
    arguments = ["--out", str(out), "--engines", "drake", "mujoco", "--seconds", "2.5"]
    sim_to_sim.main([*arguments, "--scenarios", "low_friction", "kick"])
    results = json.loads(out.with_suffix(".json").read_text())["runs"]
    assert [(row["scenario"], row["physics"]) for row in results] == [
        ("low_friction", "drake"),
        ("low_friction", "mujoco"),
        ("kick", "drake"),
        ("kick", "mujoco"),
    ]
    for row in results[:2]:
        assert row["duration"] == 2.5 and not row["fell"] and sim_to_sim.holds(row)
        assert 0.0 < row["max_roll_deg"] < 10.0 and 0.0 < row["max_pitch_deg"] < 10.0
        [segment] = row["segments"]
        assert segment["command"] == 1.0 and segment["mean"] == pytest.approx(1.0, rel=0.1) and segment["held"]
    for row in results[2:]:  # the kick comes at 3 s: not reached, so not held
        assert row["peak_vy"] is None and not sim_to_sim.holds(row)
    printed = capsys.readouterr().out
    assert printed.count("| low_friction (2.5 s) |") == 2 and printed.count("ended before the kick") == 2
    # the table rewritten from the results alone
    out.with_suffix(".md").unlink()
    sim_to_sim.main(["--out", str(out), "--table-only"])
    stamp, *table = out.with_suffix(".md").read_text().splitlines()
    assert stamp.startswith("<!-- measured: commit ")  # the commit and date it was measured on
    assert len(table) == 6 and table[3].startswith("| low_friction (2.5 s) | mujoco | trot vx +1.0")
    assert table[5].startswith("| kick (2.5 s) | mujoco | ended before the kick |") and table[5].endswith("| no |")


@pytest.mark.closed_loop
def test_stairs_trials_on_one_layout(capsys):
    from analysis import stairs_trials

    stairs_trials.main(["--seeds", "2", "--workers", "1", "--seconds", "1.0"])
    lines = capsys.readouterr().out.splitlines()
    row = next(line for line in lines if line.split()[:1] == ["2"])
    seed, final_x, top_z, roll, pitch = _numbers(row)
    assert seed == 2 and "stopped" in row  # not across the stairs in 1 s, not fallen
    assert 0.0 < final_x < 0.5 and top_z == pytest.approx(0.46, abs=0.03) and 0.0 < roll < 5.0 and 0.0 < pitch < 5.0
    assert lines[-1] == "0 of 1 layouts: up and down the stairs without a fall"


@pytest.mark.closed_loop
def test_planned_pitch_of_a_short_trot(capsys):
    from analysis import planned_pitch

    planned_pitch.main(["--gait", "trot", "--speed", "1.0", "--seconds", "2.0", "--cycles", "1"])
    line = capsys.readouterr().out.strip().splitlines()[-1]
    assert line.startswith("trot at 1 m/s (estimator): pitch up to ")
    speed, pitch, planned, mean, unplanned, roll, planned_roll = _numbers(line)
    assert speed == 1.0
    assert 0.5 < pitch < 10.0 and 0.5 < planned < 10.0 and 0.0 < mean <= planned
    assert unplanned == pytest.approx(pitch - planned, abs=0.06)
    assert 0.0 < roll < 5.0 and 0.0 < planned_roll < 5.0


@pytest.mark.closed_loop
def test_multirate_study_on_one_point(tmp_path, capsys, monkeypatch):
    from analysis import multirate_study

    monkeypatch.setenv("DASK_DISTRIBUTED__LOGGING__DISTRIBUTED", "error")
    out = tmp_path / "multirate"
    arguments = ["--out", str(out), "--workers", "1", "--seconds", "2.0"]
    multirate_study.main([*arguments, "--mpc-steps", "0.02", "--horizons", "10", "--leg-periods", "0.002"])
    table = pd.read_csv(out / "multirate.csv")
    assert len(table) == 1 and not table["fell"].any()
    assert 0.0 < table["rms_vx_error"][0] < 0.5  # the trot from rest to 1 m/s at 1 s
    assert (out / "rms_vx_error_leg500hz.png").stat().st_size > 5_000
    printed = capsys.readouterr().out
    assert re.search(r"^\s+50\s+" + NUMBER + r"$", printed, re.MULTILINE), printed  # 50 Hz, horizon 10


@pytest.mark.closed_loop
def test_bench_sim_for_half_a_second(capsys):
    from analysis import bench_sim

    bench_sim.main(["--seconds", "0.5", "--repeats", "1"])
    printed = capsys.readouterr().out
    factor = re.search(r"real-time factor best (" + NUMBER + ")", printed)
    assert factor and 0.0 < float(factor.group(1)) < 50.0
    approximations = re.search(r"per contact approximation: (.*)", printed).group(1)
    steps = [float(us) for us in re.findall(r"(\d+) us", approximations)]
    assert len(steps) >= 3 and all(0.0 < step < 1e5 for step in steps)
    callbacks = float(re.search(r"Python callbacks per 1 ms tick: (" + NUMBER + ")", printed).group(1))
    assert 3.0 <= callbacks < 10.0  # at least the leg controller, the estimator and the MPC's cadence
    shares = [float(share) for share in re.findall(r"(" + NUMBER + r") %", printed)]
    assert sum(shares) == pytest.approx(100.0, abs=1.0)


@pytest.mark.closed_loop
def test_bench_hardware_loop_for_half_a_second(capsys):
    from analysis import bench_hardware_loop

    # priority 0: the test's process is not put on SCHED_FIFO
    arguments = ["--seconds", "0.5", "--planners", "in_loop", "--in-process", "--realtime-priority", "0"]
    bench_hardware_loop.main(arguments)
    row = next(line for line in capsys.readouterr().out.splitlines() if line.lstrip().startswith("1000  in_loop"))
    numbers = _numbers(row.replace("%", ""))
    rate, compute_p50, compute_p99, wait, period_p50, period_p99, period_max, missed, planned, delivered, ticks = (
        numbers
    )
    assert rate == 1000 and 0.0 < compute_p50 <= compute_p99 and wait >= 0.0
    assert 0.0 < period_p50 <= period_p99 <= period_max and 0.0 <= missed <= 100.0
    # 2.5 s at 1 kHz, then the damped stop (a loaded machine drops late ticks)
    assert ticks >= 2000 and planned == delivered and planned > 50
    assert np.isfinite(numbers).all()
