"""Stability of standing under the convex MPC, from its interior (no
constraint active) feedback law on the single-rigid-body model.

Prints the spectral radius of the closed loop (gravity, x, y and yaw modes
removed) over MPC step and horizon, for the MPC model equal to the plant and
for the paper's Table I body (43 kg, diag(0.41, 2.1, 2.1)) controlling the
model-derived Cheetah 3 body; writes stability.png. Radius >= 1: unstable.

  .venv/bin/python analysis/stability.py [--out out/stability]
"""

import argparse
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from cheetah3 import CHEETAH3_URDF  # noqa: E402
from cheetah3.controller_config import MpcConfig  # noqa: E402
from cheetah3.mpc import single_rigid_body as srb  # noqa: E402
from cheetah3.mpc.interior_feedback import NEUTRAL_STATES, interior_feedback  # noqa: E402
from cheetah3.mpc.lumped_body import LumpedBody  # noqa: E402
from cheetah3.robot.leg_kinematics import LegKinematics  # noqa: E402
from cheetah3.robot.robot_description import JOINT_NAMES, RobotDescription  # noqa: E402
from diagrams.linearization import linearize_standing, make_standing_analysis, settle  # noqa: E402

STEPS = [0.01, 0.02, 0.033, 0.05, 0.075, 0.1, 0.15, 0.2, 0.3]
HORIZONS = [1, 2, 3, 4, 6, 8, 10, 12, 16]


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


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--out", default="out/stability")
    args = parser.parse_args()
    description = RobotDescription.from_urdf(CHEETAH3_URDF)
    plant = LumpedBody.from_model(description, MpcConfig())
    table_one = LumpedBody.from_model(description, MpcConfig(mass=43.0, inertia=[0.41, 2.1, 2.1]))
    feet = LegKinematics(description).foot_positions(description.standing_joint_positions(0.45)) - plant.center_of_mass
    grids = {}
    for label, model in (("model = plant", plant), ("Table I model", table_one)):
        grid = np.array([[closed_loop_radius(model, plant, feet, dt, k) for k in HORIZONS] for dt in STEPS])
        grids[label] = grid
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
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    figure, axes = plt.subplots(1, len(grids), figsize=(11, 4.5))
    for axis, (label, grid) in zip(axes, grids.items()):
        image = axis.imshow(grid, origin="lower", cmap="viridis", vmin=0, vmax=max(1.0, grid.max()))
        axis.contour(grid, levels=[1.0], colors="red")
        axis.set_xticks(range(len(HORIZONS)), HORIZONS)
        axis.set_yticks(range(len(STEPS)), [f"{s * 1e3:.0f}" for s in STEPS])
        axis.set_xlabel("horizon (steps)")
        axis.set_ylabel("MPC step (ms)")
        axis.set_title(label)
        figure.colorbar(image, ax=axis, label="spectral radius")
    figure.suptitle("Standing closed loop under the unconstrained MPC law (red: radius 1)")
    figure.tight_layout()
    figure.savefig(out / "stability.png", dpi=100)
    print(f"\nwrote {out}/stability.png")


if __name__ == "__main__":
    main()
