"""cheetah3: the MIT Cheetah 3 convex-MPC locomotion controller as Drake systems.

Subpackages:
  robot    the robot description read from the model file and its robot
           file (models/robots/), leg kinematics
  mpc      the single-rigid-body model, condensed QP and force planner
  gait     gait tables and the contact schedule
  legs     footstep planner, swing trajectory, swing and stance control laws
  systems  one Drake LeafSystem per controller block
and controller_scaling, the configuration scaled from the Cheetah 3 to any robot.
"""

from pathlib import Path

REPOSITORY_ROOT = Path(__file__).resolve().parents[1]
MODELS_DIR = REPOSITORY_ROOT / "models"
CHEETAH3_URDF = MODELS_DIR / "cheetah3.urdf"
