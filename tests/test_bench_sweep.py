"""analysis/bench_sweep.py on its tiniest setting: the same sweep on one and
two local workers and on a cluster reached by its scheduler's address (a
`dask scheduler` and two `dask worker` processes on loopback) gives the
same rows, and the script reports each way's time and their ratio."""

import re

import pytest

from analysis import bench_sweep


@pytest.mark.closed_loop
def test_bench_sweep_runs_the_same_sweep_every_way(capsys):
    assert bench_sweep.main(["--runs", "2", "--seconds", "0.2"]) == 0
    printed = capsys.readouterr().out
    times = {
        way: float(seconds)
        for way, seconds in re.findall(
            r"^  (1 local worker|2 local workers|at tcp://\S+ \(2 workers\)):\s+([\d.]+) s", printed, re.M
        )
    }
    assert len(times) == 3 and all(0.0 < seconds < 120.0 for seconds in times.values())
    [ratio] = re.findall(r"two workers / one: ([\d.]+)", printed)
    assert float(ratio) == pytest.approx(
        times["2 local workers"] / times["1 local worker"], rel=0.05
    )  # of the printed times
    assert "the same 2 rows, bit for bit, on every way" in printed


def test_sweep_points_vary_the_command_and_the_seed():
    points = bench_sweep.sweep_points(16)
    assert len({point["sensors.seed"] for point in points}) == 16
    assert sorted({point["commands.1.vx"] for point in points}) == pytest.approx([0.3 + 0.05 * i for i in range(8)])
