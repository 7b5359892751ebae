"""Every script under analysis/ runs in the suite: each one that no other
test runs is run here through its own command line on its tiniest setting
(a few simulated seconds, one worker), so that an interface change breaks a
test, not a user; and a new script that no test runs fails the first test."""

import json
import re
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from analysis import results_file

ANALYSIS = Path(__file__).resolve().parents[1] / "analysis"
TESTS = Path(__file__).resolve().parent
NUMBER = r"[-+]?\d+(?:\.\d+)?"


def test_every_analysis_script_runs_through_its_command_line_in_a_test():
    """Each analysis/NAME.py that runs as a script (`if __name__ ==
    "__main__"`) has a main(argv) that some test calls (`NAME.main(`, on a
    tiny setting); each library beside them (no __main__) is named
    (analysis.NAME or `from analysis import NAME`) in a test."""
    scripts = {path.stem: path.read_text() for path in ANALYSIS.glob("*.py") if path.stem != "__init__"}
    texts = [path.read_text() for path in TESTS.glob("test_*.py")]
    runnable = sorted(name for name, text in scripts.items() if 'if __name__ == "__main__":' in text)
    libraries = sorted(set(scripts) - set(runnable))
    assert len(runnable) >= 20 and len(libraries) >= 4
    assert [name for name in runnable if "def main(argv: list[str] | None = None)" not in scripts[name]] == []
    assert [name for name in runnable if not any(f"{name}.main(" in text for text in texts)] == []
    own = Path(__file__).read_text()
    texts = [text for text in texts if text != own]  # not this file's own list of names

    def named(library: str) -> bool:
        patterns = (f"analysis.{library} import", f"from analysis import {library}")
        return any(pattern in text for text in texts for pattern in patterns)

    assert [library for library in libraries if not named(library)] == []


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
def test_bench_sim_for_half_a_second(capsys, tmp_path):
    from analysis import bench_sim

    report = tmp_path / "bench_sim.txt"
    bench_sim.main(["--seconds", "0.5", "--repeats", "1", "--out", str(report)])
    printed = capsys.readouterr().out
    # the report as printed, stamped with the commit it was measured on
    text, measured = results_file.read_text(report)
    assert measured["commit"] and text.strip() == printed.strip()
    factor = re.search(r"real-time factor best (" + NUMBER + ")", printed)
    assert factor and 0.0 < float(factor.group(1)) < 50.0
    # the closed loop against its plant alone, a pair measured back to back
    ratio = re.search(
        r"^\| drake \| (\d+) \| (\d+) \| (" + NUMBER + r") \|.* \| (\d+) \| (" + NUMBER + r") \| (-?\d+) \|$",
        printed,
        re.MULTILINE,
    )
    assert ratio and 1.0 < float(ratio.group(3)) < 20.0, printed
    # the plant alone on the trot's own states and torques (replayed), and the closed loop's ratio to it
    on_trot = int(ratio.group(4))
    assert 0 < on_trot < int(ratio.group(1)) and float(ratio.group(5)) == pytest.approx(
        int(ratio.group(1)) / on_trot, rel=0.3
    )
    # the controller and sensors' cost: the closed loop's less its plant's (pairs' medians: within a few us)
    closed, alone, controller = int(ratio.group(1)), int(ratio.group(2)), int(ratio.group(6))
    assert 0 < controller and abs(controller - (closed - alone)) <= 0.1 * closed
    approximations = re.search(r"per contact approximation: (.*)", printed).group(1)
    steps = [float(us) for us in re.findall(r"(\d+) us", approximations)]
    assert len(steps) >= 3 and all(0.0 < step < 1e5 for step in steps)
    callbacks = float(re.search(r"Python callbacks per 1 ms tick: (" + NUMBER + ")", printed).group(1))
    assert 3.0 <= callbacks < 10.0  # at least the leg controller, the estimator and the MPC's cadence
    shares = [float(share) for share in re.findall(r"(" + NUMBER + r") %", printed)]
    assert sum(shares) == pytest.approx(100.0, abs=1.0)


@pytest.mark.closed_loop
def test_bench_hardware_loop_for_half_a_second(capsys, tmp_path):
    from analysis import bench_hardware_loop

    # priority 0: the test's process is not put on SCHED_FIFO; the pipelined exchange (the lock-step one is
    # the emulation tests')
    arguments = ["--seconds", "0.5", "--planners", "in_loop", "--exchanges", "pipelined", "--in-process"]
    table = tmp_path / "hardware_loop.md"
    bench_hardware_loop.main([*arguments, "--realtime-priority", "0", "--out", str(table)])
    out = capsys.readouterr().out.splitlines()
    # the run as a row of the stamped results table that docs/hardware.md renders
    text, measured = results_file.read_text(table)
    [row_of_table] = [line for line in text.splitlines() if line.startswith("| Cheetah 3 |")]
    assert "| 1000 Hz | in_loop | pipelined |" in row_of_table and row_of_table.endswith("| no |")
    assert measured["commit"]
    # the machine's floor first: the loop's own pacing around 0.25 ms of busy wait, for the whole run's time
    floor = _numbers(next(line for line in out if line.lstrip().startswith("1000    floor")).replace("%", ""))
    assert floor[0] == 1000 and floor[1] == pytest.approx(0.25, abs=0.05) and floor[-2] >= 2400
    assert 0.0 < floor[3] <= floor[4] <= floor[5] and 0.0 <= floor[6] <= 100.0
    floor_row = "| the machine's floor | - | 1000 Hz | none: 0.25 ms busy |"
    assert any(line.startswith(floor_row) for line in text.splitlines())
    row = next(line for line in out if line.lstrip().startswith("1000  in_loop pipelined"))
    numbers = _numbers(row.replace("%", ""))
    rate, compute_p50, compute_p99, wait, period_p50, period_p99, period_max, missed, planned, delivered, ticks = (
        numbers
    )
    assert rate == 1000 and 0.0 < compute_p50 <= compute_p99 and wait >= 0.0
    assert 0.0 < period_p50 <= period_p99 <= period_max and 0.0 <= missed <= 100.0
    # 2.5 s at 1 kHz, then the damped stop (a loaded machine drops late ticks)
    assert ticks >= 2000 and planned == delivered and planned > 50
    assert np.isfinite(numbers).all()


@pytest.mark.closed_loop
def test_robustness_on_one_trial_of_one_kind(tmp_path, capsys, monkeypatch):
    from analysis import robustness

    monkeypatch.setenv("DASK_DISTRIBUTED__LOGGING__DISTRIBUTED", "error")
    arguments = ["--out", str(tmp_path), "--kinds", "kick_lateral", "--rounds", "1", "--batch", "1"]
    robustness.main([*arguments, "--workers", "1"])
    kind = robustness.KIND_BY_NAME["kick_lateral"]
    level = kind.levels[kind.first]
    [trial] = pd.read_csv(tmp_path / "trials.csv").to_dict("records")
    expected = robustness.trial_point(kind, level, 0)
    assert (trial["_kind"], trial["_level"], trial["_trial"]) == ("kick_lateral", level, 0)
    assert trial["sensors.seed"] == expected["sensors.seed"] and pd.isna(trial["error"])
    # the 6 s trot at 0.5 m/s, kicked sideways between 2 and 4 s
    assert trial["duration"] == 6.0 or trial["fell"]
    assert -0.5 < trial["last_segment_vx"] < 1.5 and abs(trial["last_segment_vy"]) < 1.5
    succeeded = robustness.trial_succeeded(pd.Series(trial))
    text, measured = results_file.read_text(tmp_path / "robustness.md")
    assert measured == results_file.STARTED_ON
    header, rule, row = text.splitlines()
    assert header.startswith("| kind | largest level held |") and rule.count("|") == header.count("|")
    # one trial decides nothing: the search stays open at its first level
    assert row.startswith(f"| `kick_lateral` ({kind.label}) | none (search open) | 0/0 | 0.000 | ")
    assert row.endswith(f"| {level:g}: {int(succeeded)}/1 |")
    assert (tmp_path / "robustness.png").stat().st_size > 10_000
    assert "round 1: 1 trials" in capsys.readouterr().out


@pytest.mark.closed_loop
def test_latency_study_on_one_latency_and_one_seed(tmp_path, capsys, monkeypatch):
    from analysis import latency_study

    monkeypatch.setenv("DASK_DISTRIBUTED__LOGGING__DISTRIBUTED", "error")
    arguments = ["--out", str(tmp_path), "--cases", "cheetah3_trot", "--latencies", "0.02", "--seeds", "1"]
    latency_study.main([*arguments, "--seconds", "4.5", "--workers", "1"])
    [run] = pd.read_csv(tmp_path / "latency_cheetah3_trot.csv").to_dict("records")
    assert (run["controller.mpc.latency"], run["sensors.seed"], run["duration"]) == (0.02, 1, 4.5)
    # the trot at 1 m/s from 1 s, its plans used 20 ms late: the last segment's
    # mean (from 4 s, a second after it starts) within 10 % of the command
    assert not run["fell"] and run["last_segment_vx"] == pytest.approx(1.0, abs=0.1)
    text, measured = results_file.read_text(tmp_path / "latency.md")
    assert measured == results_file.STARTED_ON
    assert text.splitlines()[2] == "| Cheetah 3 trot, 1 m/s | 20 ms | - | - |"
    assert (tmp_path / "latency.png").stat().st_size > 10_000
    assert "Cheetah 3 trot, 1 m/s: 1 runs" in capsys.readouterr().out


@pytest.mark.closed_loop
def test_gait_envelope_on_the_trots_first_levels(tmp_path, capsys):
    from analysis import gait_envelope

    arguments = ["--out", str(tmp_path), "--gaits", "trot", "--levels", "1", "--level-seconds", "2.5"]
    gait_envelope.main([*arguments, "--workers", "1"])
    data, measured = results_file.read_json(tmp_path / "gait_envelope.json")
    assert measured == results_file.STARTED_ON and list(data) == ["trot"]
    vx, yaw_rate = data["trot"]["vx"], data["trot"]["yaw_rate"]
    # stand, the trot from 0.5 s, the level from 1.5 s for 2.5 s: its mean over its last 1.5 s
    assert vx["levels"] == [0.5] and vx["held"] == [0.5] and not vx["fell"] and vx["duration"] == 4.0
    assert vx["means"][0] == pytest.approx(0.5, abs=0.05) and 0.0 < vx["pitch_rms_deg"] < 5.0
    assert yaw_rate["levels"] == [1.5] and yaw_rate["held"] == [1.5] and not yaw_rate["fell"]
    assert yaw_rate["means"][0] == pytest.approx(1.5, abs=0.15) and 0.0 < yaw_rate["roll_rms_deg"] < 5.0
    row = next(line for line in capsys.readouterr().out.splitlines() if line.split()[:1] == ["trot"])
    assert row.split()[1:5] == ["0.50", "m/s", "1.20", "85.94"]  # 0.5 m/s held beside the paper's 1.2; 1.5 rad/s
    assert (tmp_path / "gait_envelope.png").stat().st_size > 10_000


@pytest.mark.closed_loop
def test_stability_without_its_simulations_on_two_mpc_steps(tmp_path, capsys):
    from analysis import stability

    stability.main(["--out", str(tmp_path), "--no-simulate", "--steps-ms", "50", "100", "--horizons", "6", "10"])
    printed = capsys.readouterr().out
    # the single rigid body's loop: stable at the paper's 33 ms, at every horizon
    grid = printed.split("spectral radius, model = plant")[1].split("unstable")[0]
    row_33ms = next(line for line in grid.splitlines() if line.split()[:1] == ["33"])
    radii = _numbers(row_33ms)[1:]
    assert len(radii) == len(stability.HORIZONS) and all(0.0 < radius < 1.0 for radius in radii)
    # the full plant's sampled-data loop: stable at 50 ms, not at 100, and its
    # boundary between them by bisection (the default Q: 92 ms; Table I's: 67)
    lost = re.findall(r"stability lost from an MPC step of \(ms\): horizon 6: (\d+), horizon 10: (\d+)", printed)
    assert [[int(ms) for ms in line] for line in lost] == [
        [pytest.approx(92, abs=2)] * 2,
        [pytest.approx(67, abs=2)] * 2,
    ]
    flips = [
        _numbers(line) for line in printed.splitlines() if re.fullmatch(r"\s+(50|100)(\s+" + NUMBER + "){2}", line)
    ]
    assert [(int(ms), horizon_10 < -1.0) for ms, _, horizon_10 in flips] == [(50, False), (100, True)] * 2
    assert (tmp_path / "stability.png").stat().st_size > 20_000


def test_the_hardware_loop_table_takes_rows_of_its_own_commit_only(tmp_path):
    from analysis import bench_hardware_loop

    table = tmp_path / "hardware_loop.md"
    results_file.write_text(
        table,
        bench_hardware_loop.TABLE_HEADER + "| Cheetah 3 | 1000 Hz | old |\n",
        {
            "commit": "0000000",
            "date": "2026-01-01",
        },
    )
    with pytest.raises(SystemExit, match="measured on 0000000.*re-run its whole table"):
        bench_hardware_loop.write_table(table, ["| Mini Cheetah | 500 Hz | new |"], append=True)
    assert "| old |" in table.read_text()  # nothing lost
    bench_hardware_loop.write_table(table, ["| Mini Cheetah | 500 Hz | new |"], append=False)
    text, measured = results_file.read_text(table)
    assert "| old |" not in text and "| new |" in text and measured == results_file.measured_on()
