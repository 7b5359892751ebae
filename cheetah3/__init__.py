"""cheetah3: the MIT Cheetah 3 convex-MPC locomotion controller as Drake systems.

Subpackages:
  robot          the robot description read from the model file and its robot
                 file (cheetah3.models), leg kinematics
  mpc            the single-rigid-body model, condensed QP and force planner
  gait           gait tables and the contact schedule
  legs           footstep planner, swing trajectory, swing and stance laws
  estimation     the state estimator's configuration and laws
  controller     one Drake LeafSystem per controller block
  world          the simulated world's own systems (actuators, sensors, kicks)
  hardware       CAN, the IMU, the gamepad, the safety supervisor
  linearization  scalar-convertible systems for Drake's Linearize (analysis)
  diagrams       the wiring: whole Diagrams, scenarios, the command line
  models         the shipped robot descriptions (package data)
and controller_scaling, the configuration scaled from the Cheetah 3 to any robot.
"""

from importlib.metadata import PackageNotFoundError, version

try:
    __version__ = version("cheetah3-mpc")
except PackageNotFoundError:  # a source tree that is not installed
    __version__ = "0+unknown"


def __getattr__(name: str):
    """The compiled core (`from cheetah3 import _core`), MODELS_DIR (the
    shipped robot descriptions) and CHEETAH3_URDF, loaded when first asked
    for: the core's build imports this package from a source tree in which
    neither the core nor cheetah3.models exists yet. The core links against
    the pin wheel's Pinocchio libraries, found beside it in site-packages;
    importing pinocchio first loads them wherever pin is installed."""
    if name == "_core":
        import importlib

        import pinocchio  # noqa: F401  (loads libpinocchio_*.so for the core)

        return importlib.import_module("cheetah3._core")
    from cheetah3.package_data import models_folder

    if name == "MODELS_DIR":
        return models_folder()
    if name == "CHEETAH3_URDF":
        return models_folder() / "cheetah3.urdf"
    raise AttributeError(f"module 'cheetah3' has no attribute {name!r}")
