"""analysis/mpc_problems.py and analysis/bench_mpc.py run on a tiny setting:
the recorder records every MPC problem of a short run with what its
reference was computed from, and the benchmark replays them before and
after the interior solve."""

import numpy as np
import pytest

from analysis import bench_mpc
from analysis.mpc_problems import record_problems
from cheetah3.controller_config import MpcConfig
from cheetah3.mpc.force_planner import CondensedForcePlanner, SolveStatus
from tests.mpc_oracle import objective


@pytest.mark.closed_loop
def test_recorded_trot_problems_replay_their_reference_and_plans():
    problems, run = record_problems("trot", 10, seconds=1.35)
    assert not run.fell
    # from 1 s to 1.35 s at the trot's 33 ms step (the MPC also plans on surprises)
    assert 10 <= len(problems) <= 14
    planner = CondensedForcePlanner(MpcConfig(horizon=10, **problems.weights), *problems.body)
    for index in range(len(problems)):
        # the reference again from ReferenceTrajectory's recorded inputs, the yaw rate's correction included
        np.testing.assert_allclose(problems.recompute_reference(index), problems.reference[index], rtol=0, atol=1e-12)
        assert not np.isnan(problems.ground[index, 4])
        if index == 0:
            continue  # its warm start, the plan before the recording, is not recorded
        plan = planner.solve(
            *problems.arguments(index),
            previous_forces=problems.forces[index - 1],
            steps_since_last_solve=problems.warm_start_shift(index),
        )
        assert plan.status == SolveStatus.SOLVED
        np.testing.assert_allclose(plan.forces, problems.forces[index], rtol=0, atol=1e-9)


@pytest.mark.closed_loop
def test_the_mini_cheetahs_standing_plans_are_solved_in_the_interior_as_the_solver_solves_them():
    problems, run = record_problems("mini_cheetah_stand", None, seconds=0.3)
    assert problems.horizon == 20 and not run.fell
    assert len(problems) >= 5 and np.all(problems.contact_schedule == 1.0)  # 240 forces
    config = MpcConfig(horizon=20, **problems.weights)
    interior = CondensedForcePlanner(config, *problems.body, prebuild=False)
    solver = CondensedForcePlanner(config, *problems.body, prebuild=False, interior_first=False)
    for index in range(len(problems)):
        arguments = problems.arguments(index)
        exact = interior.solve(*arguments)
        assert exact.interior and exact.num_variables == 240
        iterated = solver.solve(*arguments)
        assert not iterated.interior and iterated.status == SolveStatus.SOLVED
        # OSQP's answer within its tolerance (1e-5 of 100 N) of the exact one; the exact one costs less
        assert np.abs(exact.forces - iterated.forces).max() < 0.05
        assert objective(interior, *arguments, exact.forces) <= objective(interior, *arguments, iterated.forces) + 1e-9


@pytest.mark.closed_loop
def test_bench_mpc_runs_on_a_tiny_setting(capsys):
    bench_mpc.main(["--gaits", "trot", "--horizons", "10", "--seconds", "1.2", "--repeats", "2", "--solvers", "osqp"])
    out = capsys.readouterr().out
    assert out.count("phase") == 2  # the machine's phase before and after
    rows = {line.split("  ")[1].strip(): line.split() for line in out.splitlines() if "replay osqp" in line}
    before, after = rows["replay osqp, before"], rows["replay osqp, after"]
    assert int(before[-2]) == int(after[-2]) >= 2 * 5  # both timed over every problem twice
    assert float(after[-5]) > 0.0 and "% of plans solved in the interior" in out and "% by the active set" in out
    assert int(rows["replay osqp, interior"][-2]) == int(before[-2])


@pytest.mark.closed_loop
def test_the_recorder_writes_a_problems_file_the_benchmark_and_the_regression_test_read(tmp_path, capsys):
    from analysis import mpc_problems

    path = tmp_path / "problems.npz"
    arguments = ["--out", str(path), "--gaits", "trot", "--horizons", "10", "--seconds", "1.1", "--every", "1"]
    mpc_problems.main(arguments)
    printed = capsys.readouterr().out.splitlines()
    [problems] = mpc_problems.load_fixture(path)
    assert (problems.gait, problems.horizon) == ("trot", 10)
    assert printed == [f"   trot horizon 10: {len(problems)} problems recorded", f"wrote {path}"]
    # from 1 s to 1.1 s at the trot's 33 ms step (and any plan on a surprise)
    assert 3 <= len(problems) <= 5 and problems.command is None
    np.testing.assert_allclose(problems.dt, 0.033)
    assert problems.reference.shape == (len(problems), 10, 13) and problems.forces.shape == (len(problems), 10, 4, 3)
    # each first planned step carries the robot's weight on the feet in stance
    mass, _, gravity = problems.body
    weight = problems.forces[:, 0, :, 2].sum(axis=1)
    np.testing.assert_allclose(weight, mass * abs(gravity), rtol=0.3)
    assert np.all(problems.forces[:, 0, :, 2][problems.contact_schedule[:, 0] == 0.0] == 0.0)
