"""The package as a user installs it: the wheel built from this checkout,
installed into a fresh virtual environment outside the checkout, runs a
shipped scenario and a robot's scenario by name and the README's Python quick
start, and nothing it imports comes from the checkout.

The environment reuses the dependencies already installed here (a `.pth`
file names this environment's site-packages, and its `.pth` hooks are
copied, all but this checkout's editable install); the wheel itself goes in
without dependencies.
"""

from __future__ import annotations

import os
import re
import subprocess
import sys
import sysconfig
import venv
from pathlib import Path

import pytest

REPOSITORY_ROOT = Path(__file__).resolve().parents[1]
README = REPOSITORY_ROOT / "README.md"

pytestmark = pytest.mark.closed_loop


def readme_quick_start() -> str:
    """The README's Python quick start: its python block that begins `# quick start`."""
    blocks = re.findall(r"```python\n(.*?)```", README.read_text(), flags=re.S)
    found = [block for block in blocks if block.startswith("# quick start")]
    assert found, "README.md has no ```python block beginning with `# quick start`"
    return found[0]


@pytest.fixture(scope="module")
def installed(tmp_path_factory) -> Path:
    """A fresh virtual environment holding the wheel; its bin folder."""
    work = tmp_path_factory.mktemp("wheel")
    build = subprocess.run(
        [sys.executable, "-m", "pip", "wheel", str(REPOSITORY_ROOT), "--no-deps", "--no-build-isolation", "-q"]
        + ["-w", str(work / "dist")],
        capture_output=True,
        text=True,
        timeout=900,
    )
    assert build.returncode == 0, build.stderr[-3000:]
    (wheel,) = (work / "dist").glob("cheetah3_mpc-*.whl")
    environment = work / "venv"
    venv.EnvBuilder(with_pip=False).create(environment)
    python = environment / "bin" / "python"
    purelib = subprocess.run(
        [python, "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
        capture_output=True,
        text=True,
        check=True,
    ).stdout.strip()
    # this environment's packages, then their own .pth hooks (pin's cmeel prefix), but not the editable install's
    here = Path(sysconfig.get_paths()["purelib"])
    Path(purelib, "00-dependencies.pth").write_text(f"{here}\n")
    for hook in here.glob("*.pth"):
        if "editable" not in hook.name:
            Path(purelib, hook.name).write_text(hook.read_text())
    install = subprocess.run(
        [sys.executable, "-m", "pip", "--python", str(python), "install", "--no-deps", "-q", str(wheel)],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert install.returncode == 0, install.stderr[-3000:]
    return environment / "bin"


def run_outside(command: list, cwd: Path, timeout: float = 600) -> subprocess.CompletedProcess:
    environment = {key: value for key, value in os.environ.items() if key not in ("PYTHONPATH", "VIRTUAL_ENV")}
    return subprocess.run(command, cwd=cwd, env=environment, capture_output=True, text=True, timeout=timeout)


def test_the_wheel_holds_the_package_data_and_no_checkout_folder(installed, tmp_path):
    probe = (
        "import importlib.util, json, cheetah3, cheetah3.diagrams\n"
        "from cheetah3.package_data import models_folder, scenarios_folder\n"
        "print(json.dumps({'package': cheetah3.__file__, 'models': str(models_folder()),\n"
        "    'scenarios': str(scenarios_folder()), 'version': cheetah3.__version__,\n"
        "    'top_level': [name for name in ('diagrams', 'analysis', 'models')\n"
        "                  if importlib.util.find_spec(name) is not None]}))\n"
    )
    result = run_outside([installed / "python", "-c", probe], tmp_path)
    assert result.returncode == 0, result.stderr[-3000:]
    import json

    found = json.loads(result.stdout)
    site = str(installed.parent)
    assert all(found[key].startswith(site) for key in ("package", "models", "scenarios")), found
    assert found["top_level"] == [], f"the wheel installs top-level names of other projects: {found['top_level']}"
    assert found["version"] != "0+unknown"
    assert (Path(found["models"]) / "cheetah3.urdf").is_file()
    assert (Path(found["models"]) / "robots" / "go1.yaml").is_file()
    assert (Path(found["scenarios"]) / "trot.yaml").is_file()


@pytest.mark.parametrize("scenario", ["trot", "go1"])
def test_a_shipped_scenario_runs_by_name_from_the_installed_command(installed, tmp_path, scenario):
    result = run_outside(
        [installed / "cheetah3", "simulate", scenario, "--duration", "1.0", "--no-recording"], tmp_path
    )
    assert result.returncode == 0, result.stderr[-3000:]
    import json

    metrics = json.loads((tmp_path / "out" / scenario / "metrics.json").read_text())
    assert not metrics["fell"]
    assert metrics["duration"] == pytest.approx(1.0)
    assert metrics["final_position"][2] > 0.15


def test_the_readme_quick_start_runs_in_the_installed_package(installed, tmp_path):
    check = (
        "\nimport sys\n"
        f"checkout, dependencies = {str(REPOSITORY_ROOT) + '/'!r}, {sysconfig.get_paths()['purelib']!r}\n"
        "files = {name: getattr(module, '__file__', None) or '' for name, module in list(sys.modules.items())}\n"
        "from_checkout = sorted(name for name, file in files.items()\n"
        "    if file.startswith(checkout) and not file.startswith(dependencies))\n"
        "assert not from_checkout, from_checkout\n"
        "print('QUICK START OK')\n"
    )
    script = tmp_path / "quick_start.py"
    script.write_text(readme_quick_start() + check)
    result = run_outside([installed / "python", script], tmp_path)
    assert result.returncode == 0, result.stderr[-3000:]
    assert "QUICK START OK" in result.stdout
