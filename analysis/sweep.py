"""The sweep runner: a base scenario, a grid of changes to it, every point
simulated in parallel on Dask's distributed scheduler (a local cluster by
default, or the cluster at `scheduler`), with the results kept in a CSV table
that the next run resumes from.

A point is a mapping from dotted paths into the scenario YAML to values,
e.g. {"controller.mpc.step": 0.02, "controller.mpc.horizon": 6,
"commands.1.vx": 1.0} (integers index lists); keys that start with "_" are
labels, kept in the table but not applied. Each finished point adds one
row: its parameters, a key, and the run's metrics (fell, tracking errors,
MPC solve times, real-time factor...).
"""

import copy
import hashlib
import itertools
import json
from collections.abc import Callable
from pathlib import Path

import pandas as pd
import yaml

from cheetah3.diagrams.progress import progress_bar

METRIC_COLUMNS = (
    "fell",
    "time_of_fall",
    "duration",
    "mean_vx",
    "mean_vy",
    "mean_yaw_rate",
    "rms_vx_error",
    "rms_vy_error",
    "rms_yaw_rate_error",
    "rms_height_error",
    "max_abs_roll",
    "max_abs_pitch",
    "mpc_failures",
    "real_time_factor",
)


def grid(**axes) -> list[dict]:
    """Every combination of the axes' values; axis names are dotted paths
    (use `__` for `.` in keyword names: controller__mpc__step)."""
    names = [name.replace("__", ".") for name in axes]
    return [dict(zip(names, values)) for values in itertools.product(*axes.values())]


def point_key(point: dict) -> str:
    """A stable identifier of a point's parameters."""
    return hashlib.sha1(json.dumps(point, sort_keys=True, default=str).encode()).hexdigest()[:12]


def apply_point(base: dict, point: dict) -> dict:
    """A copy of the scenario data `base` with the point's values set."""
    data = copy.deepcopy(base)
    for path, value in point.items():
        if path.startswith("_"):
            continue
        parts = path.split(".")
        node = data
        for part in parts[:-1]:
            key = int(part) if isinstance(node, list) else part
            if isinstance(node, dict) and key not in node:
                node[key] = {}
            node = node[key]
        last = int(parts[-1]) if isinstance(node, list) else parts[-1]
        node[last] = value
    return data


def run_point(base: dict, point: dict) -> dict:
    """Simulates one point (in a worker) and returns its result row."""
    from cheetah3.diagrams.metrics import compute_metrics
    from cheetah3.diagrams.runner import build_diagram, run_diagram
    from cheetah3.diagrams.scenario import ScenarioError, parse_scenario

    row = {**point, "key": point_key(point), "error": ""}
    try:
        scenario = parse_scenario(yaml.safe_dump(apply_point(base, point)), f"point {row['key']}")
        metrics = compute_metrics(scenario, run_diagram(build_diagram(scenario)))
    except ScenarioError as error:
        row["error"] = str(error)
        return row
    return _with_metrics(row, metrics)


# the parameters a trial draws from its seed, not from its built diagram
PER_TRIAL = ("sensors.seed", "_trial")


def diagram_key(point: dict) -> str:
    """What identifies the built diagram of a point: its parameters but its
    seed (points of one key differ only in their random state)."""
    return point_key({name: value for name, value in point.items() if name not in PER_TRIAL})


def run_trials(base: dict, points: list[dict]) -> list[dict]:
    """Simulates trials (in a worker) that share one diagram_key on one
    built diagram, each by Drake's RandomSimulation from its own seed (its
    sensors.seed), and returns their result rows."""
    from cheetah3.diagrams.metrics import compute_metrics
    from cheetah3.diagrams.monte_carlo import random_trial
    from cheetah3.diagrams.runner import build_diagram
    from cheetah3.diagrams.scenario import ScenarioError, parse_scenario

    rows = [{**point, "key": point_key(point), "error": ""} for point in points]
    try:
        scenario = parse_scenario(yaml.safe_dump(apply_point(base, points[0])), f"point {rows[0]['key']}")
        run = build_diagram(scenario)
    except ScenarioError as error:
        return [{**row, "error": str(error)} for row in rows]
    for row, point in zip(rows, points):
        seed = int(point.get("sensors.seed", scenario.sensors.seed))
        _with_metrics(row, compute_metrics(scenario, random_trial(run, seed)))
    return rows


def _with_metrics(row: dict, metrics: dict) -> dict:
    row.update({name: metrics[name] for name in METRIC_COLUMNS})
    row["mpc_solve_ms_median"] = metrics["mpc_solve_ms"]["median"]
    # how the run ended: the last command segment's mean velocity
    last_segment = metrics["segments"][-1]
    row["last_segment_vx"] = last_segment["mean_vx"]
    row["last_segment_vy"] = last_segment["mean_vy"]
    return row


def open_client(scheduler: str | None = None, workers: int = 2):
    """(client, cluster): a Client of the cluster at `scheduler`, or of a
    new local cluster of `workers` one-thread processes (cluster None when
    the scheduler is given). Close both when done."""
    from distributed import Client, LocalCluster

    if scheduler is not None:
        return Client(scheduler), None
    cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=":0")
    return Client(cluster), cluster


class SweepRunner:
    """Runs the points of a sweep, skipping those already in `results`.
    base_scenario: a scenario file, or its data; task: what computes a
    point's row in a worker, task(base, point) (default run_point, which
    simulates the scenario and takes its metrics; a study may measure
    something else, as long as the row keeps the point and its key)."""

    def __init__(
        self,
        base_scenario: str | Path | dict,
        points: list[dict],
        results: str | Path,
        task: Callable[[dict, dict], dict] | None = None,
    ):
        if isinstance(base_scenario, dict):
            self.base = copy.deepcopy(base_scenario)
        else:
            self.base = yaml.safe_load(Path(base_scenario).read_text()) or {}
        self.points = points
        self.results = Path(results)
        self.task = run_point if task is None else task

    def finished(self) -> pd.DataFrame:
        """The rows already on disk (empty when none)."""
        if self.results.exists() and self.results.stat().st_size > 0:
            return pd.read_csv(self.results)
        return pd.DataFrame()

    def pending(self) -> list[dict]:
        done = set(self.finished().get("key", pd.Series(dtype=str)).astype(str))
        return [point for point in self.points if point_key(point) not in done]

    def run(
        self,
        scheduler: str | None = None,
        workers: int = 2,
        progress: bool = True,
        client=None,
        by_diagram: bool = False,
    ) -> pd.DataFrame:
        """Computes the pending points and returns the whole table, on
        `client` (a dask.distributed Client kept open by the caller) if
        given, else on the cluster at `scheduler` or a local one. With
        `by_diagram`, the points of one diagram_key are one task: one built
        diagram, each point a trial of Drake's RandomSimulation on it."""
        from distributed import as_completed

        todo = self.pending()
        if todo:
            self.results.parent.mkdir(parents=True, exist_ok=True)
            own_client = client is None
            if own_client:
                client, cluster = open_client(scheduler, workers)
            try:
                if by_diagram:
                    groups: dict[str, list[dict]] = {}
                    for point in todo:
                        groups.setdefault(diagram_key(point), []).append(point)
                    futures = [client.submit(run_trials, self.base, group, pure=False) for group in groups.values()]
                else:
                    futures = [client.submit(self.task, self.base, point, pure=False) for point in todo]
                with progress_bar(len(todo), "sweep", progress, unit="point") as bar:
                    for future in as_completed(futures):
                        rows = future.result()
                        for row in rows if by_diagram else [rows]:
                            self._append(row)
                        bar.update(len(rows) if by_diagram else 1)
            finally:
                if own_client:
                    client.close()
                    if cluster is not None:
                        cluster.close()
        return self.finished()

    def _append(self, row: dict) -> None:
        frame = pd.DataFrame([row])
        header = not (self.results.exists() and self.results.stat().st_size > 0)
        if not header:
            columns = list(pd.read_csv(self.results, nrows=0).columns)
            frame = frame.reindex(columns=columns + [c for c in frame.columns if c not in columns])
            if list(frame.columns) != columns:  # new columns: rewrite the table with them
                table = pd.concat([self.finished(), frame], ignore_index=True)
                table.to_csv(self.results, index=False)
                return
        frame.to_csv(self.results, mode="a", header=header, index=False)


def heat_map(table: pd.DataFrame, x: str, y: str, value: str, path: str | Path, title: str = "") -> Path:
    """A PNG of `value` over the (x, y) grid (mean over any other axes)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    pivot = table.pivot_table(index=y, columns=x, values=value, aggfunc="mean")
    figure, axis = plt.subplots(figsize=(7, 5))
    image = axis.imshow(pivot.values.astype(float), origin="lower", cmap="viridis", aspect="auto")
    axis.set_xticks(range(len(pivot.columns)), [f"{c:g}" for c in pivot.columns])
    axis.set_yticks(range(len(pivot.index)), [f"{i:g}" for i in pivot.index])
    axis.set_xlabel(x)
    axis.set_ylabel(y)
    for (i, j), v in pd.DataFrame(pivot.values).stack().items():
        axis.text(j, i, f"{v:.2g}", ha="center", va="center", color="white", fontsize=8)
    figure.colorbar(image, ax=axis, label=value)
    axis.set_title(title or value)
    figure.tight_layout()
    figure.savefig(path, dpi=100)
    plt.close(figure)
    return Path(path)
