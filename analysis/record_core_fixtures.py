"""Golden data for the per-tick laws and the closed loop
(tests/data/core_fixtures.npz).

The per-law arrays (every 1 ms tick's inputs and outputs of the leg law, the
contact detector, the state estimator on the seeded noisy sensors and the
footstep planner over 2 s of trot and of bound; seeded cases past the
footstep clamp, across the legs' range and past the torque-speed curve) were
recorded from the numpy laws before the compiled core replaced them, by this
script as it was at commit f01379e (`git show f01379e:analysis/record_core_fixtures.py`);
they stay as they were, the reference the core is held to (1e-9).

This script rewrites only the closed-loop part: the robot's states over a
2 s trot on ground truth, which the test holds the whole loop to (1e-6).
Re-record it only when the loop changes on purpose, and say why in the
commit: last, when the reference's velocity turned with the measured yaw
instead of the held heading (the 6 m/s gallop's crab; the trot's states
moved by up to 4.6e-3, its 2 s distance by 1e-5 m); before, when the MPC's
weights moved to the heading frame and its reference began holding the
heading across plans (the gallop's heading; the trot's states moved by up
to 5e-3), when the MPC's roll-rate
weight went from 0.02 to 0.05 (the moving pronk's roll), and when the
footholds moved to the MPC's rate and the contact detection into the leg
controller's tick.

  .venv/bin/python analysis/record_core_fixtures.py
"""

import pathlib

import numpy as np
from cheetah3.diagrams import SCENARIOS_DIR
from cheetah3.diagrams.runner import build_diagram, run_diagram
from cheetah3.diagrams.scenario import load_scenario

FIXTURE = pathlib.Path(__file__).resolve().parents[1] / "tests" / "data" / "core_fixtures.npz"
GROUND_TRUTH_TROT_SECONDS = 2.0


def record_ground_truth_trot() -> dict[str, np.ndarray]:
    scenario = load_scenario(SCENARIOS_DIR / "trot.yaml")
    scenario.duration = GROUND_TRUTH_TROT_SECONDS
    scenario.state_source = "ground_truth"
    run = run_diagram(build_diagram(scenario), stop_on_fall=False)
    return {"ground_truth_trot/times": run.times, "ground_truth_trot/robot_states": run.robot_states}


def main() -> None:
    arrays = dict(np.load(FIXTURE))
    arrays.update(record_ground_truth_trot())
    np.savez_compressed(FIXTURE, **arrays)
    print(f"wrote {FIXTURE} ({FIXTURE.stat().st_size / 1e6:.2f} MB): the ground-truth trot re-recorded")


if __name__ == "__main__":
    main()
