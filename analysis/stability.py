"""Stability of standing under the convex MPC, from its interior (no
constraint active) feedback law.

1. Single rigid body: the spectral radius of the closed loop (gravity, x, y
   and yaw modes removed) over MPC step and horizon, for the MPC model equal
   to the plant and for the paper's Table I body (43 kg, diag(0.41, 2.1,
   2.1)) controlling the model-derived Cheetah 3 body.
2. Full MultibodyPlant, sampled data: the plant and stance controller
   linearised at 1 ms with the foot forces as input, and the law evaluated
   once per MPC step and held (as ConvexMpc does). Its one-step transition
   matrix gives the step at which the loop loses stability, per horizon.
3. Simulations of standing, after a push, on each side of that step: the
   growth of the roll oscillation agrees with the analysis.

Writes stability.png. Radius >= 1: unstable.

  .venv/bin/python analysis/stability.py [--out out/stability] [--no-simulate]
"""

import argparse
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from cheetah3.controller_config import TABLE_ONE_STATE_WEIGHTS, MpcConfig  # noqa: E402
from cheetah3.mpc import single_rigid_body as srb  # noqa: E402
from cheetah3.mpc.interior_feedback import NEUTRAL_STATES, interior_feedback  # noqa: E402
from cheetah3.mpc.lumped_body import LumpedBody  # noqa: E402
from cheetah3.robot.leg_kinematics import LegKinematics  # noqa: E402
from cheetah3.robot.robot_description import JOINT_NAMES, RobotDescription  # noqa: E402
from diagrams.linearization import (  # noqa: E402
    ForceLinearization,
    linearize_standing,
    linearize_with_force_input,
    make_standing_analysis,
    sampled_data_closed_loop,
    settle,
)

STEPS = [0.01, 0.02, 0.033, 0.05, 0.075, 0.1, 0.15, 0.2, 0.3]
HORIZONS = [1, 2, 3, 4, 6, 8, 10, 12, 16]
SAMPLED_STEPS_MS = [10, 20, 30, 40, 50, 60, 70, 80, 90, 100, 120, 150, 200, 250, 300]
SAMPLED_HORIZONS = [1, 2, 4, 6, 10, 16]
PUSH = "disturbances: [{time: 0.5, duration: 0.1, force: [30.0, 30.0, 0.0]}]"


def closed_loop_radius(model: LumpedBody, plant: LumpedBody, feet: np.ndarray, dt: float, horizon: int) -> float:
    """Spectral radius of the plant under the MPC law designed on `model`."""
    config = MpcConfig(horizon=horizon)
    law = interior_feedback(config, model.mass, model.inertia, feet, np.ones((horizon, 4)), dt)
    A_c = srb.continuous_state_matrix(0.0)
    B_c = srb.continuous_input_matrix(0.0, feet, plant.mass, plant.inertia)
    A, B = srb.zero_order_hold_nilpotent(A_c, B_c, dt)
    keep = [i for i in range(srb.STATE_SIZE) if i not in NEUTRAL_STATES]
    closed = (A - B @ law.K)[np.ix_(keep, keep)]
    return float(np.max(np.abs(np.linalg.eigvals(closed))))


def standing_feet(description: RobotDescription, body: LumpedBody) -> np.ndarray:
    """(4, 3) foot positions from the CoM when standing at the robot's height (m)."""
    standing = description.standing_joint_positions(description.nominal_body_height)
    return LegKinematics(description).foot_positions(standing) - body.center_of_mass


def _config(horizon: int, state_weights: list[float] | None) -> MpcConfig:
    config = MpcConfig(horizon=horizon)
    if state_weights is not None:
        config.state_weights = list(state_weights)
    return config


def flip_mode(
    linear: ForceLinearization,
    body: LumpedBody,
    feet: np.ndarray,
    step_ms: int,
    horizon: int,
    state_weights: list[float] | None = None,
) -> float:
    """The most negative real eigenvalue of the sampled-data loop over one
    MPC step (the period-2 roll sway that grows when the step is too long);
    0 if the loop has none. state_weights: Q of the law (None: the default)."""
    law = interior_feedback(
        _config(horizon, state_weights), body.mass, body.inertia, feet, np.ones((horizon, 4)), step_ms / 1e3
    )
    eigenvalues = np.linalg.eigvals(sampled_data_closed_loop(linear, law.K, step_ms / 1e3))
    real = eigenvalues[np.abs(eigenvalues.imag) < 1e-9].real
    return float(min(real.min(), 0.0))


def flip_boundary(
    linear: ForceLinearization,
    body: LumpedBody,
    feet: np.ndarray,
    horizon: int,
    low: int,
    high: int,
    state_weights: list[float] | None = None,
) -> int:
    """The shortest MPC step (whole ms, in (low, high]) at which the flip
    mode leaves the unit circle, by bisection (low stable, high unstable)."""
    while high - low > 1:
        middle = (low + high) // 2
        if flip_mode(linear, body, feet, middle, horizon, state_weights) < -1.0:
            high = middle
        else:
            low = middle
    return high


def standing_roll_growth(
    step_ms: int, horizon: int, seconds: float = 4.0, state_weights: list[float] | None = None
) -> tuple[float, bool, float]:
    """Simulates standing with a push at 0.5 s; returns the ratio of the
    roll oscillation's rms in the last second to its rms from 1 to 2 s
    (< 1: it dies out), whether the robot fell, and that last rms (deg)."""
    from diagrams.metrics import body_motion
    from diagrams.runner import build_diagram, run_diagram
    from diagrams.scenario import parse_scenario

    scenario = parse_scenario(
        f"duration: {seconds}\nstate_source: ground_truth\ncommands: [{{time: 0.0, gait: stand}}]\n{PUSH}\n"
        f"controller: {{mpc: {{dt: {step_ms / 1e3}, horizon: {horizon}}}}}"
    )
    if state_weights is not None:
        scenario.controller.mpc.state_weights = list(state_weights)
    run = run_diagram(build_diagram(scenario))
    motion = body_motion(run)
    roll, times = motion["roll"] - np.mean(motion["roll"][motion["time"] < 0.5]), motion["time"]
    early = roll[(times >= 1.0) & (times < 2.0)]
    late = roll[times >= times[-1] - 1.0]
    growth = float(np.sqrt(np.mean(late**2)) / max(np.sqrt(np.mean(early**2)), 1e-9))
    return growth, run.fell, float(np.degrees(np.sqrt(np.mean(late**2))))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--out", default="out/stability")
    parser.add_argument("--no-simulate", action="store_true", help="skip the confirming simulations")
    args = parser.parse_args()
    description = RobotDescription.from_robot("cheetah3")
    plant = LumpedBody.from_model(description, MpcConfig())
    table_one = LumpedBody.from_model(description, MpcConfig(mass=43.0, inertia=[0.41, 2.1, 2.1]))
    feet = standing_feet(description, plant)
    grids = {}
    for label, model in (("model = plant", plant), ("Table I model", table_one)):
        grid = np.array([[closed_loop_radius(model, plant, feet, dt, k) for k in HORIZONS] for dt in STEPS])
        grids[label] = (grid, [f"{dt * 1e3:.0f}" for dt in STEPS], HORIZONS)
        print(f"\nspectral radius, {label} (rows: MPC step in ms; columns: horizon)")
        print("  step " + "".join(f"{k:>7}" for k in HORIZONS))
        for dt, row in zip(STEPS, grid):
            print(f"{dt * 1e3:6.0f} " + "".join(f"{r:7.3f}" for r in row))
        unstable = [(dt, k) for dt, row in zip(STEPS, grid) for k, r in zip(HORIZONS, row) if r >= 1.0]
        print(f"  unstable (step ms, horizon): {[(round(d * 1e3), k) for d, k in unstable] or 'none'}")
    print("\nfull MultibodyPlant (1 ms, SAP) standing under the stance controller with the MPC law (33 ms, k 10):")
    analysis = make_standing_analysis(description)
    context = settle(analysis, 2.0)
    A = linearize_standing(analysis, context).A()
    eigenvalues, vectors = np.linalg.eig(A)
    names = ["roll", "pitch", "yaw", "x", "y", "z"] + [f"{joint}" for joint in JOINT_NAMES]
    names += [f"d/dt {name}" for name in names]
    for i in np.argsort(-np.abs(eigenvalues))[:8]:
        vector = np.real(vectors[:, i]) / np.max(np.abs(vectors[:, i]))
        dominant = ", ".join(f"{names[j]} {vector[j]:+.2f}" for j in np.argsort(-np.abs(vector))[:4])
        rate = np.log(np.abs(eigenvalues[i])) / 1e-3
        print(f"  |lambda| {np.abs(eigenvalues[i]):.6f} (growth {rate:+.2f} 1/s): {dominant}")

    force_analysis = make_standing_analysis(description, force_input=True)
    linear = linearize_with_force_input(force_analysis, settle(force_analysis, 2.0))
    creep = np.max(np.abs(np.linalg.eigvals(linear.A)))
    for label, weights in (("the default Q", None), ("Table I's Q", TABLE_ONE_STATE_WEIGHTS)):
        print(f"\nfull MultibodyPlant, sampled data, {label}: the law evaluated once per MPC step and held")
        flips = np.array(
            [[flip_mode(linear, plant, feet, ms, k, weights) for k in SAMPLED_HORIZONS] for ms in SAMPLED_STEPS_MS]
        )
        print("  flip-mode eigenvalue (rows: MPC step in ms; columns: horizon; below -1: unstable)")
        print("  step " + "".join(f"{k:>8}" for k in SAMPLED_HORIZONS))
        for ms, row in zip(SAMPLED_STEPS_MS, flips):
            print(f"{ms:6d} " + "".join(f"{r:8.3f}" for r in row))
        boundaries = {}
        for column, horizon in enumerate(SAMPLED_HORIZONS):
            unstable = [ms for ms, value in zip(SAMPLED_STEPS_MS, flips[:, column]) if value < -1.0]
            stable = [
                ms
                for ms, value in zip(SAMPLED_STEPS_MS, flips[:, column])
                if value >= -1.0 and ms < min(unstable, default=0)
            ]
            if unstable and stable:
                boundaries[horizon] = flip_boundary(linear, plant, feet, horizon, max(stable), min(unstable), weights)
        lost = ", ".join(f"horizon {k}: {ms}" for k, ms in boundaries.items())
        print(f"  stability lost from an MPC step of (ms): {lost}")
        print(f"  (open loop, 1 ms: largest |lambda| {creep:.6f}, the slow foot-creep modes, present at every step)")
        grids[f"sampled data, {label}: flip mode"] = (np.abs(flips), SAMPLED_STEPS_MS, SAMPLED_HORIZONS)
        if not args.no_simulate and 10 in boundaries:
            print(f"  simulated standing after a 3 N s push (ground truth), horizon 10, {label}:")
            print("  roll growth (rms of the last second over rms from 1 to 2 s; below 1: it dies out)")
            for ms in (boundaries[10] - 15, boundaries[10] - 5, boundaries[10] + 5, boundaries[10] + 15):
                growth, fell, late = standing_roll_growth(ms, 10, state_weights=weights)
                side = "stable" if ms < boundaries[10] else "unstable"
                fall = "  fell" if fell else ""
                print(f"  {ms:4d} ms (analysis: {side:8s}): growth {growth:6.2f}, last rms {late:5.2f} deg{fall}")

    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    figure, axes = plt.subplots(1, len(grids), figsize=(20, 4.5))
    for axis, (label, (grid, steps, horizons)) in zip(axes, grids.items()):
        image = axis.imshow(grid, origin="lower", cmap="viridis", vmin=0, vmax=max(1.0, grid.max()))
        axis.contour(grid, levels=[1.0], colors="red")
        axis.set_xticks(range(len(horizons)), horizons)
        axis.set_yticks(range(len(steps)), steps)
        axis.set_xlabel("horizon (steps)")
        axis.set_ylabel("MPC step (ms)")
        axis.set_title(label)
        figure.colorbar(image, ax=axis, label="spectral radius")
    figure.suptitle("Standing closed loop under the unconstrained MPC law (red: |lambda| = 1)")
    figure.tight_layout()
    figure.savefig(out / "stability.png", dpi=100)
    print(f"\nwrote {out}/stability.png")


if __name__ == "__main__":
    main()
