"""Force-planning problems recorded from closed-loop runs, for the MPC
benchmark and for the regression test that guards the planner's solutions.

A recorded problem is everything `CondensedForcePlanner.solve` receives in one
MPC update: x0 (13), the reference (k, 13), the contact schedule (k, 4), the
feet relative to the CoM (k, 4, 3), the MPC step dt and the warm-start shift,
plus the plan the planner returned (k, 4, 3). The recorder also keeps what
ReferenceTrajectory was given for that update (the operator command and the
ground under the body), so that a benchmark can time the reference too; the
fixture file leaves those out.

  .venv/bin/python analysis/mpc_problems.py   # rewrites tests/data/mpc_problems.npz
      [--out PATH] [--gaits trot ...] [--horizons 10 16] [--seconds S] [--every 4]
"""

import argparse
import dataclasses
import inspect
import pathlib

import numpy as np

from cheetah3.controller import reference as reference_system
from cheetah3.diagrams import SCENARIOS_DIR
from cheetah3.diagrams.runner import build_diagram, run_diagram
from cheetah3.diagrams.scenario import load_scenario
from cheetah3.mpc.reference_trajectory import reference_trajectory
from cheetah3.signals import OperatorCommandVector

FIXTURE = pathlib.Path(__file__).resolve().parents[1] / "tests" / "data" / "mpc_problems.npz"
# gait -> (scenario, seconds of it to run, from when to record): the run reaches the gait and its speed;
# the Mini Cheetah's standing plans (its scaled controller's horizon of 20: 240 forces) before it trots
GAIT_RUNS = {
    "trot": ("trot.yaml", 4.0, 1.0),
    "bound": ("bound.yaml", 3.0, 1.0),
    "gallop": ("gallop.yaml", 5.0, 1.0),
    "mini_cheetah_stand": ("robots/mini_cheetah.yaml", 0.45, 0.1),
}
FIXTURE_GAITS = ("trot", "bound", "gallop")  # the problem sets of tests/data/mpc_problems.npz
MPC_FIELDS = ("state_weights", "force_weight", "mu", "f_min", "f_max")
FIELDS = ("x0", "reference", "contact_schedule", "foot_positions_relative", "dt", "shift", "forces")


@dataclasses.dataclass
class RecordedProblems:
    """Stacked problems of one gait and horizon (first axis: the update)."""

    gait: str
    horizon: int
    x0: np.ndarray
    reference: np.ndarray
    contact_schedule: np.ndarray
    foot_positions_relative: np.ndarray
    dt: np.ndarray
    shift: np.ndarray
    forces: np.ndarray
    body: tuple[float, np.ndarray, float]  # mass (kg), body inertia (3 x 3), gravity
    # the MpcConfig fields the problems were posed with (state_weights,
    # force_weight, mu, f_min, f_max)
    weights: dict
    # ReferenceTrajectory's inputs: command (4) and ground height, CoM height
    # offset, the two ground slopes and the yaw rate's correction (5, rad/s:
    # the filtered heading error's); absent in the fixture
    command: np.ndarray | None = None
    ground: np.ndarray | None = None

    def __len__(self) -> int:
        return len(self.dt)

    def arguments(self, index: int) -> tuple:
        """The problem's positional arguments of `CondensedForcePlanner.solve`
        (x0, reference, contact schedule, feet, dt; the tests' oracle cost
        tests/mpc_oracle.objective takes them too); its
        warm start is the previous problem's plan, `warm_start_shift(index)` steps on."""
        return (
            self.x0[index],
            self.reference[index],
            self.contact_schedule[index],
            self.foot_positions_relative[index],
            float(self.dt[index]),
        )

    def warm_start_shift(self, index: int) -> int:
        """Steps from the previous problem's plan to this one's."""
        return int(self.shift[index])

    def recompute_reference(self, index: int) -> np.ndarray:
        """Recomputes the reference of one problem from ReferenceTrajectory's
        recorded inputs (what the MPC update evaluates first), over the
        problem's steps (a gait's own horizon may be shorter)."""
        height, offset, slope_x, slope_y, correction = self.ground[index]
        return reference_trajectory(
            self.x0[index],
            OperatorCommandVector(self.command[index]),
            float(self.dt[index]),
            self.horizon,
            ground_height=height,
            com_height_offset=offset,
            ground_slope=(slope_x, slope_y),
            yaw_rate_correction=float(correction),
        )[: len(self.reference[index])]


def record_problems(
    gait: str, horizon: int | None = 10, seconds: float | None = None, start: float | None = None
) -> tuple[RecordedProblems, object]:
    """Runs the gait's scenario (GAIT_RUNS) for `seconds` (None: its own)
    with the given MPC horizon (None: the scenario's) and records every MPC
    problem from `start` seconds (None: the gait's); returns the
    RecordedProblems and the ScenarioRun (its `mpc_records` hold the
    closed-loop update times)."""
    if gait not in GAIT_RUNS:
        raise ValueError(f"record_problems: unknown gait {gait!r} (one of {', '.join(GAIT_RUNS)})")
    scenario_file, default_seconds, default_start = GAIT_RUNS[gait]
    start = default_start if start is None else start
    scenario = load_scenario(SCENARIOS_DIR / scenario_file)
    scenario.duration = default_seconds if seconds is None else seconds
    if horizon is not None:
        scenario.controller.mpc.horizon = horizon
    simulation = build_diagram(scenario)
    planner = simulation.controller.mpc.planner
    mpc = simulation.controller.mpc
    solve = planner.solve
    rows: list[tuple] = []

    last_reference_inputs: list = []
    update_time = [0.0]  # of the update in progress
    update_plan = mpc._update_plan

    def timed_update(context, discrete_state, regular=True):
        update_time[0] = context.get_time()
        return update_plan(context, discrete_state, regular)

    # its arguments by name, bound by hand: Signature.bind costs tens of us
    # inside the update whose time the run records (the benchmark's closed loop)
    parameters = inspect.signature(reference_trajectory).parameters
    names = tuple(parameters)
    defaults = {name: p.default for name, p in parameters.items() if p.default is not inspect.Parameter.empty}

    def recording_reference(*args, **kwargs):
        inputs = {**defaults, **dict(zip(names, args)), **kwargs}
        slope, correction = inputs["ground_slope"], inputs["yaw_rate_correction"]
        ground = [inputs["ground_height"], inputs["com_height_offset"], *slope, correction]
        last_reference_inputs[:] = [inputs["command"].value().copy(), ground]
        return reference_trajectory(*args, **kwargs)

    def recording_solve(
        x0,
        reference,
        contact_schedule,
        foot_positions_relative,
        dt,
        previous_forces=None,
        steps_since_last_solve=1,
        **kw,
    ):
        plan = solve(
            x0, reference, contact_schedule, foot_positions_relative, dt, previous_forces, steps_since_last_solve, **kw
        )
        if update_time[0] >= start:
            problem = (x0, reference, contact_schedule, foot_positions_relative, dt, steps_since_last_solve)
            rows.append((*problem, plan.forces, *last_reference_inputs))
        return plan

    mpc._update_plan = timed_update
    planner.solve = recording_solve
    reference_system.reference_trajectory = recording_reference
    try:
        run = run_diagram(simulation)
    finally:
        reference_system.reference_trajectory = reference_trajectory
    body = simulation.controller.body
    names = (*FIELDS, "command", "ground")
    stacked = {name: np.array([np.asarray(row[i], dtype=float) for row in rows]) for i, name in enumerate(names)}
    config = planner.config
    weights = {name: getattr(config, name) for name in MPC_FIELDS}
    body = (body.mass, np.asarray(body.inertia), body.gravity)
    problems = RecordedProblems(gait, config.horizon, **stacked, body=body, weights=weights)
    return problems, run


def save_fixture(problem_sets: list[RecordedProblems], every: int, path: pathlib.Path = FIXTURE) -> None:
    """Writes every `every`-th problem of each set to one .npz file."""
    arrays = {}
    for problems in problem_sets:
        key = f"{problems.gait}_h{problems.horizon}"
        for name in FIELDS:
            arrays[f"{key}/{name}"] = getattr(problems, name)[::every]
    mass, inertia, gravity = problem_sets[0].body
    arrays["body/mass"], arrays["body/inertia"], arrays["body/gravity"] = mass, inertia, gravity
    for name in MPC_FIELDS:
        arrays[f"mpc/{name}"] = np.asarray(problem_sets[0].weights[name])
    np.savez_compressed(path, **arrays)


def load_fixture(path: pathlib.Path = FIXTURE) -> list[RecordedProblems]:
    """The problem sets of `save_fixture`, one per gait and horizon."""
    with np.load(path) as data:
        body = (float(data["body/mass"]), data["body/inertia"], float(data["body/gravity"]))
        weights = {name: data[f"mpc/{name}"].tolist() for name in MPC_FIELDS}
        keys = sorted({name.split("/")[0] for name in data.files if not name.startswith(("body/", "mpc/"))})
        sets = []
        for key in keys:
            gait, horizon = key.rsplit("_h", 1)
            fields = {name: data[f"{key}/{name}"] for name in FIELDS}
            sets.append(RecordedProblems(gait, int(horizon), **fields, body=body, weights=weights))
    return sets


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--out", type=pathlib.Path, default=FIXTURE, help="the problems' file (default: the fixture)")
    parser.add_argument("--gaits", nargs="+", default=list(FIXTURE_GAITS), choices=list(GAIT_RUNS))
    parser.add_argument("--horizons", type=int, nargs="+", default=[10, 16], help="MPC horizons (steps)")
    parser.add_argument("--seconds", type=float, help="run each gait's scenario this long (default: GAIT_RUNS')")
    parser.add_argument("--every", type=int, default=4, help="keep every N-th problem")
    args = parser.parse_args(argv)
    sets = [record_problems(gait, horizon, args.seconds)[0] for gait in args.gaits for horizon in args.horizons]
    save_fixture(sets, every=args.every, path=args.out)
    for problems in sets:
        print(f"{problems.gait:>7} horizon {problems.horizon:2d}: {len(problems)} problems recorded")
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
