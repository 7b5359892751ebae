"""How a sweep scales on Dask: the same sweep of short trot runs on one
local worker, then on two, timed from submission to the last row (the
workers started and warmed first: each has imported the controller and
built one diagram), and the ratio of the two times; then the same sweep on a
cluster reached by its scheduler's address (a `dask scheduler` and `dask
worker` processes started by this script, as on a cluster of machines, or
`--scheduler ADDRESS` for one already running), checked to give the same
rows.

A run is a function of its scenario, so every way of running the sweep
gives the same metrics, bit for bit; the script says so or exits 1.

  .venv/bin/python analysis/bench_sweep.py [--runs 16] [--seconds 2] [--scheduler ADDRESS]

It prints, per way: wall time, runs per second, and the ratio of two
workers' time to one worker's (issue: at most 0.6 on a 2-core machine),
with the machine's phase (`sum(range(3*10**7))`'s time) beside them.
"""

import argparse
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

if __package__ in (None, ""):  # run as a script: the repository root on the path, for `analysis.*`
    sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

import pandas as pd  # noqa: E402

from analysis.sweep import SweepRunner, open_client  # noqa: E402

BASE = """
duration: {seconds}
commands:
  - {{time: 0.0, gait: trot}}
  - {{time: 0.3, gait: trot, vx: 0.5}}
"""
COMPARED = ("fell", "mean_vx", "mean_vy", "rms_vx_error", "max_abs_roll", "max_abs_pitch")


def machine_phase() -> float:
    """Seconds for sum(range(3*10**7)): this machine's speed just now."""
    start = time.perf_counter()
    sum(range(3 * 10**7))
    return time.perf_counter() - start


def sweep_points(runs: int) -> list[dict]:
    """`runs` points: the trot's command and sensor seed varied."""
    return [{"commands.1.vx": 0.3 + 0.05 * (i % 8), "sensors.seed": 1 + i} for i in range(runs)]


def _warm(base: dict):
    """What each worker runs before the timed sweep: the imports and one
    built diagram (a worker's start-up, not the sweep's cost)."""

    def warm() -> int:
        import yaml

        from cheetah3.diagrams.runner import build_diagram
        from cheetah3.diagrams.scenario import parse_scenario

        build_diagram(parse_scenario(yaml.safe_dump(base), "warm-up"))
        return 0

    return warm


def timed_sweep(client, base: dict, points: list[dict], folder: Path) -> tuple[float, pd.DataFrame]:
    """(wall seconds, the rows by point key) of the sweep on `client`'s
    workers, each warmed first."""
    client.run(_warm(base))
    results = folder / "rows.csv"
    results.unlink(missing_ok=True)
    start = time.perf_counter()
    table = SweepRunner(base, points, results).run(client=client, progress=False)
    elapsed = time.perf_counter() - start
    return elapsed, table.set_index("key").sort_index()


def _start_cluster_processes(workers: int) -> tuple[str, list[subprocess.Popen], Path]:
    """A `dask scheduler` and `workers` one-thread `dask worker` processes on
    loopback: (address, the processes, the scheduler file's folder)."""
    dask = shutil.which("dask", path=str(Path(sys.executable).parent)) or "dask"
    folder = Path(tempfile.mkdtemp(prefix="bench_sweep_"))
    scheduler_file = folder / "scheduler.json"
    processes = [
        subprocess.Popen(
            [dask, "scheduler", "--host", "127.0.0.1", "--port", "0", "--no-dashboard"]
            + ["--scheduler-file", str(scheduler_file)],
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
        )
    ]
    deadline = time.monotonic() + 60
    while not scheduler_file.exists():
        if time.monotonic() > deadline or processes[0].poll() is not None:
            raise SystemExit("bench_sweep: the dask scheduler did not start")
        time.sleep(0.1)
    time.sleep(0.2)  # the file is written whole before the scheduler listens; give it a moment
    import json

    address = json.loads(scheduler_file.read_text())["address"]
    processes += [
        subprocess.Popen(
            [dask, "worker", address, "--nthreads", "1", "--nworkers", "1", "--no-dashboard"],
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
        )
        for _ in range(workers)
    ]
    return address, processes, folder


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--runs", type=int, default=16, help="points in the sweep")
    parser.add_argument("--seconds", type=float, default=2.0, help="simulated seconds a run")
    parser.add_argument("--scheduler", help="a running cluster's scheduler address (default: one started here)")
    args = parser.parse_args(argv)
    import yaml
    from distributed import Client

    base = yaml.safe_load(BASE.format(seconds=args.seconds))
    points = sweep_points(args.runs)
    print(f"sweep: {args.runs} trot runs of {args.seconds:g} s; machine phase {machine_phase():.2f} s")
    tables = {}
    times = {}
    with tempfile.TemporaryDirectory() as scratch:
        folder = Path(scratch)
        client, cluster = open_client(None, 1)
        try:
            for workers in (1, 2):
                cluster.scale(workers)
                client.wait_for_workers(workers, timeout=120)
                times[workers], tables[f"{workers} local"] = timed_sweep(client, base, points, folder)
                way = "1 local worker" if workers == 1 else f"{workers} local workers"
                print(f"  {way}: {times[workers]:6.2f} s, {args.runs / times[workers]:.2f} runs/s")
        finally:
            client.close()
            cluster.close()
        processes: list[subprocess.Popen] = []
        started = None
        try:
            if args.scheduler is None:
                address, processes, started = _start_cluster_processes(2)
            else:
                address = args.scheduler
            client = Client(address, timeout=60)
            try:
                client.wait_for_workers(1 if args.scheduler else 2, timeout=120)
                n = len(client.scheduler_info()["workers"])
                elapsed, tables["address"] = timed_sweep(client, base, points, folder)
            finally:
                client.close()
            print(f"  at {address} ({n} workers): {elapsed:6.2f} s, {args.runs / elapsed:.2f} runs/s")
        finally:
            for process in processes:
                process.terminate()
            for process in processes:
                process.wait(timeout=30)
            if started is not None:
                shutil.rmtree(started, ignore_errors=True)
    ratio = times[2] / times[1]
    print(f"two workers / one: {ratio:.2f} (target at most 0.6); machine phase {machine_phase():.2f} s")
    reference = tables["1 local"][list(COMPARED)]
    for name, table in tables.items():
        if len(table) != args.runs or not reference.equals(table[list(COMPARED)]):
            print(f"bench_sweep: the sweep on {name} gave other rows than on one local worker", file=sys.stderr)
            return 1
    print(f"the same {args.runs} rows, bit for bit, on every way")
    return 0


if __name__ == "__main__":
    sys.exit(main())
