"""The sweep runner on a small grid and a local Dask cluster: every point
runs, results land in the table, and a second run resumes."""

import pandas as pd
import pytest

from analysis.sweep import SweepRunner, apply_point, grid, heat_map, point_key

pytestmark = pytest.mark.closed_loop

BASE = """
duration: 1.5
commands:
  - {time: 0.0, gait: trot}
  - {time: 0.5, gait: trot, vx: 0.5}
"""


def test_grid_and_apply_point():
    points = grid(controller__mpc__horizon=[4, 10], commands__1__vx=[0.5, 1.0])
    assert len(points) == 4 and points[0] == {"controller.mpc.horizon": 4, "commands.1.vx": 0.5}
    base = {"commands": [{"time": 0.0}, {"time": 0.5, "vx": 0.2}]}
    changed = apply_point(base, {"controller.mpc.horizon": 4, "commands.1.vx": 1.0})
    assert changed["controller"]["mpc"]["horizon"] == 4 and changed["commands"][1]["vx"] == 1.0
    assert base["commands"][1]["vx"] == 0.2  # the base is not modified
    assert "_trial" not in apply_point(base, {"_trial": 3})  # labels are not applied
    assert point_key(points[0]) == point_key(dict(reversed(list(points[0].items()))))


def test_sweep_runs_in_parallel_and_resumes(tmp_path):
    base = tmp_path / "base.yaml"
    base.write_text(BASE)
    results = tmp_path / "results.csv"
    first = grid(controller__mpc__horizon=[5, 10])
    table = SweepRunner(base, first, results).run(workers=2, progress=False)
    assert len(table) == 2 and set(table["controller.mpc.horizon"]) == {5, 10}
    assert not table["fell"].any()
    assert ((table["mean_vx"] > 0.15) & (table["mean_vx"] < 0.6)).all()  # walking at the commanded 0.5 m/s after 0.5 s
    # a larger grid computes only the new point
    runner = SweepRunner(base, grid(controller__mpc__horizon=[5, 10, 16]), results)
    assert [p["controller.mpc.horizon"] for p in runner.pending()] == [16]
    table = runner.run(workers=1, progress=False)
    assert len(table) == 3 and len(pd.read_csv(results)) == 3
    bad = SweepRunner(base, [{"controller.mpc.horizon": 0}], tmp_path / "bad.csv").run(workers=1, progress=False)
    assert "controller.mpc.horizon: must be at least 1" in bad["error"][0]
    table["controller.mpc.step"] = 0.033
    path = heat_map(table, "controller.mpc.horizon", "controller.mpc.step", "rms_vx_error", tmp_path / "map.png")
    assert path.stat().st_size > 5_000


@pytest.fixture(autouse=True)
def _quiet_dask(monkeypatch):
    monkeypatch.setenv("DASK_DISTRIBUTED__LOGGING__DISTRIBUTED", "error")
