"""Runtime faults end cleanly or are survived: a failed QP falls back to the
shifted plan and is counted, Ctrl-C keeps what was recorded, a fall ends the
run early with fell: true."""

import json

import numpy as np
import pytest
from pydrake.solvers import MathematicalProgramResult

from cheetah3.mpc.force_planner import SolveStatus
from diagrams import SCENARIOS_DIR
from diagrams.metrics import compute_metrics
from diagrams.runner import build_diagram, run_diagram
from diagrams.scenario import load_scenario, parse_scenario


def test_failed_qps_fall_back_and_are_counted():
    scenario = load_scenario(SCENARIOS_DIR / "trot.yaml")
    scenario.duration = 3.0
    simulation = build_diagram(scenario)
    planner = simulation.controller.mpc.planner
    solver = planner._solver
    calls = {"n": 0}

    class FlakySolver:
        def Solve(self, *args):
            calls["n"] += 1
            return MathematicalProgramResult() if calls["n"] % 3 == 0 else solver.Solve(*args)

    planner._solver = FlakySolver()
    run = run_diagram(simulation)
    metrics = compute_metrics(scenario, run)
    assert not metrics["fell"]
    assert metrics["mpc_failures"] == sum(r.status == SolveStatus.FAILED for r in run.mpc_records) >= 25
    assert metrics["segments"][1]["mean_vx"] == pytest.approx(1.0, abs=0.15)


def test_ctrl_c_keeps_the_recording(tmp_path, monkeypatch, capsys):
    import diagrams.cli as cli

    def interrupting_printer(stream):
        def progress(t, duration):
            if t >= 1.0:
                raise KeyboardInterrupt

        return progress

    monkeypatch.setattr(cli, "_progress_printer", interrupting_printer)
    assert cli.main(["simulate", str(SCENARIOS_DIR / "trot.yaml"), "--out", str(tmp_path)]) == 0
    metrics = json.loads((tmp_path / "metrics.json").read_text())
    assert metrics["interrupted"] is True and metrics["duration"] == pytest.approx(1.0)
    assert (tmp_path / "run.rrd").stat().st_size > 10_000
    assert "interrupted at 1.00 s" in capsys.readouterr().out


def test_a_fall_ends_the_run_early():
    # the controller's model is 37 kg too light and its force limit far too low
    scenario = parse_scenario(
        """
duration: 6.0
controller: {mpc: {mass: 10.0, f_max: 40.0}}
commands: [{time: 0, gait: trot, vx: 1.0}]
"""
    )
    run = run_diagram(build_diagram(scenario))
    metrics = compute_metrics(scenario, run)
    assert metrics["fell"] is True
    assert 0.0 < metrics["time_of_fall"] < metrics["duration"] < 6.0
    assert np.isfinite(metrics["max_abs_pitch"])
