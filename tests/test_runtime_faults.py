"""Runtime faults end cleanly or are survived: a failed QP (or a non-finite
solution) falls back to the shifted plan and is counted, a non-finite state
or plan never reaches the motors, Ctrl-C keeps what was recorded, a fall
ends the run early with fell: true."""

import contextlib
import json

import numpy as np
import pytest
from pydrake.solvers import MathematicalProgramResult

from cheetah3.diagrams import SCENARIOS_DIR
from cheetah3.diagrams.metrics import compute_metrics
from cheetah3.diagrams.runner import build_diagram, run_diagram
from cheetah3.diagrams.scenario import load_scenario, parse_scenario
from cheetah3.mpc.force_planner import SolveStatus


def _trot_with_every_nth_solve_replaced(n: int, replacement):
    """3 s of trot whose every n-th QP is answered by replacement(guess)
    instead of the solver; (metrics, run)."""
    scenario = load_scenario(SCENARIOS_DIR / "trot.yaml")
    scenario.duration = 3.0
    simulation = build_diagram(scenario)
    planner = simulation.controller.mpc.planner
    solver = planner._solver
    calls = {"n": 0}

    class ReplacingSolver:
        def Solve(self, program, guess, options):
            calls["n"] += 1
            return replacement(guess) if calls["n"] % n == 0 else solver.Solve(program, guess, options)

    planner._solver = ReplacingSolver()
    planner.interior_first = False  # every plan from the (replaced) solver, the trot's interior ones too
    run = run_diagram(simulation)
    return compute_metrics(scenario, run), run


@pytest.mark.closed_loop
def test_failed_qps_fall_back_and_are_counted():
    metrics, run = _trot_with_every_nth_solve_replaced(3, lambda guess: MathematicalProgramResult())
    assert not metrics["fell"]
    # every third solve replaced: a third of the updates failed, each counted
    # (the log samples the records; the MPC's counts hold every update)
    assert metrics["mpc_failures"] == run.mpc_totals["failures"] >= 25
    assert abs(metrics["mpc_failures"] - metrics["mpc_solves"] / 3) <= 1
    assert metrics["mpc_failures"] >= sum(r.status == SolveStatus.FAILED for r in run.mpc_records) > 0
    assert metrics["segments"][1]["mean_vx"] == pytest.approx(1.0, abs=0.15)


@pytest.mark.closed_loop
def test_ctrl_c_keeps_the_recording(tmp_path, monkeypatch, capsys):
    import cheetah3.diagrams.cli as cli

    @contextlib.contextmanager
    def interrupting_progress(duration, description="simulating", enabled=True):
        def show(t):
            if t >= 1.0:
                raise KeyboardInterrupt

        yield show

    monkeypatch.setattr(cli, "simulation_progress", interrupting_progress)
    assert cli.main(["simulate", str(SCENARIOS_DIR / "trot.yaml"), "--out", str(tmp_path)]) == 130
    metrics = json.loads((tmp_path / "metrics.json").read_text())
    assert metrics["interrupted"] is True and metrics["duration"] == pytest.approx(1.0)
    assert (tmp_path / "run.rrd").stat().st_size > 10_000
    assert "interrupted at 1.00 s" in capsys.readouterr().out


@pytest.mark.closed_loop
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


def test_a_non_finite_state_or_plan_never_reaches_the_motors(description, kinematics, lumped_body):
    """The leg controller holds the joints damped on the speeds it knows
    and counts the tick; a finite tick afterwards runs the law again."""
    from tests.conftest import apply_discrete_update, leg_controller_on, standing_state, trot_gait_timing, uniform_plan

    forces = np.tile([0.0, 0.0, lumped_body.mass * 9.81 / 4], (4, 1))
    controller, context = leg_controller_on(
        description, kinematics, trot_gait_timing(), uniform_plan(description, forces), [0] * 4
    )
    state = standing_state(description)
    state[25:37] = np.linspace(-1.0, 1.0, 12)  # joint speeds
    state[4] = np.nan  # the estimate's x
    controller.GetInputPort("robot_state").FixValue(context, state)
    apply_discrete_update(controller, context)
    torques = controller.GetOutputPort("joint_torques").Eval(context)
    np.testing.assert_allclose(torques, -3.0 * np.linspace(-1.0, 1.0, 12))
    assert controller.non_finite_ticks(context) == 1
    plan = uniform_plan(description, forces)
    plan[5] = np.inf
    state[4] = 0.0
    controller.GetInputPort("robot_state").FixValue(context, state)
    controller.GetInputPort("plan").FixValue(context, plan)
    apply_discrete_update(controller, context)
    assert controller.non_finite_ticks(context) == 2 and np.all(
        np.isfinite(controller.GetOutputPort("joint_torques").Eval(context))
    )
    controller.GetInputPort("plan").FixValue(context, uniform_plan(description, forces))
    apply_discrete_update(controller, context)
    assert controller.non_finite_ticks(context) == 2
    assert np.abs(controller.GetOutputPort("joint_torques").Eval(context)[2::3]).min() > 10.0  # the stance law's knees


def test_a_finite_state_beyond_the_laws_arithmetic_never_reaches_the_motors(description, kinematics, lumped_body):
    """The trot's stride map at a 55 ms MPC step has no orbit; its chord
    step proposed joint speeds of 5e3 rad/s and beyond, and at 1e160 rad/s
    (finite) the law's torques are NaN, which reached the plant (SAP: NaN in
    its momentum cost). The leg controller holds such a tick damped and
    counts it, in stance and in swing."""
    from tests.conftest import apply_discrete_update, leg_controller_on, standing_state, trot_gait_timing, uniform_plan

    forces = np.tile([0.0, 0.0, lumped_body.mass * 9.81 / 4], (4, 1))
    for contact in ([1] * 4, [0] * 4):
        controller, context = leg_controller_on(
            description, kinematics, trot_gait_timing(), uniform_plan(description, forces), contact
        )
        state = standing_state(description)
        state[25:37] = 1e160 * np.linspace(-1.0, 1.0, 12)  # joint speeds, finite
        assert np.all(np.isfinite(state))
        controller.GetInputPort("robot_state").FixValue(context, state)
        apply_discrete_update(controller, context)
        torques = controller.GetOutputPort("joint_torques").Eval(context)
        np.testing.assert_allclose(torques, -3.0e160 * np.linspace(-1.0, 1.0, 12))
        assert controller.non_finite_ticks(context) == 1
        state[25:37] = np.linspace(-1.0, 1.0, 12)  # within the law's reach again
        controller.GetInputPort("robot_state").FixValue(context, state)
        apply_discrete_update(controller, context)
        assert controller.non_finite_ticks(context) == 1
        assert np.all(np.isfinite(controller.GetOutputPort("joint_torques").Eval(context)))


def test_the_mpc_keeps_its_last_good_plan_when_the_state_is_not_finite(lumped_body):
    from cheetah3.controller_config import MpcConfig
    from cheetah3.mpc.force_planner import CondensedForcePlanner

    planner = CondensedForcePlanner(MpcConfig(), lumped_body.mass, lumped_body.inertia, lumped_body.gravity)
    k = planner.config.horizon
    x0 = np.zeros(13)
    x0[5], x0[12] = 0.45, -9.81
    reference = np.tile(x0, (k, 1))
    schedule = np.ones((k, 4))
    feet = np.tile(
        np.array([[0.3, -0.2, -0.45], [0.3, 0.2, -0.45], [-0.3, -0.2, -0.45], [-0.3, 0.2, -0.45]]), (k, 1, 1)
    )
    good = planner.solve(x0, reference, schedule, feet, 0.033)
    assert good.status == SolveStatus.SOLVED
    broken = x0.copy()
    broken[3] = np.nan
    held = planner.solve(
        broken, reference, schedule, feet, 0.033, previous_forces=good.forces, steps_since_last_solve=1
    )
    assert held.status == SolveStatus.NON_FINITE
    np.testing.assert_allclose(held.forces[:-1], good.forces[1:])  # the good plan, one step on
    assert np.all(np.isfinite(held.forces))


@pytest.mark.closed_loop
def test_non_finite_solutions_fall_back_and_are_counted_in_the_metrics():
    class NanResult:
        def __init__(self, size):
            self.size = size

        def is_success(self):
            return True

        def get_x_val(self):
            return np.full(self.size, np.nan)

    metrics, run = _trot_with_every_nth_solve_replaced(4, lambda guess: NanResult(len(guess)))
    assert not metrics["fell"]
    assert metrics["mpc_failures"] >= 20  # a NaN solution is a failed one: the shifted plan stands
    assert metrics["non_finite"] == {"estimator_samples": 0, "mpc_updates": 0, "leg_controller_ticks": 0}
    assert all(np.all(np.isfinite(torques)) for torques in run.signals["joint_torques"])
