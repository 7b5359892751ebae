"""Where the files shipped with the package lie, read with importlib.resources
so that the same calls work in a checkout (an editable install) and in an
installed wheel: the robot descriptions (``cheetah3.models``) and the shipped
scenarios (``cheetah3.diagrams.scenarios``)."""

from __future__ import annotations

import importlib
import importlib.resources
import os
from pathlib import Path


def package_folder(package: str) -> Path:
    """The folder of an importable package on this machine's file system (the
    robot models and scenarios are read by Drake, Pinocchio and MuJoCo,
    which need real paths)."""
    resource = importlib.resources.files(package)
    if isinstance(resource, os.PathLike):
        return Path(os.fspath(resource))
    # an editable install's or a namespace package's multiplexed folder: its first entry
    return Path(next(iter(importlib.import_module(package).__path__)))


def models_folder() -> Path:
    """The robot descriptions: URDFs, and robot files under ``robots/``."""
    return package_folder("cheetah3.models")


def scenarios_folder() -> Path:
    """The shipped scenarios: ``NAME.yaml``, and ``robots/ROBOT.yaml``."""
    return package_folder("cheetah3.diagrams.scenarios")


def shipped_scenarios() -> list[str]:
    """The names of the shipped scenarios (robots' as ``robots/NAME``)."""
    folder = scenarios_folder()
    names = [path.stem for path in folder.glob("*.yaml")]
    names += [f"robots/{path.stem}" for path in (folder / "robots").glob("*.yaml")]
    return sorted(names)


def scenario_path(name: str) -> Path:
    """A shipped scenario's file by name (``trot``, ``robots/go1``, or a robot's
    name alone, ``go1``); FileNotFoundError, naming the known ones, if none."""
    folder = scenarios_folder()
    for candidate in (folder / f"{name}.yaml", folder / "robots" / f"{name}.yaml"):
        if candidate.is_file():
            return candidate
    raise FileNotFoundError(f"no shipped scenario {name!r} (known: {', '.join(shipped_scenarios())})")
