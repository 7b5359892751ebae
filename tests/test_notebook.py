"""examples/tutorial.ipynb runs from top to bottom (nbclient, a fresh
kernel), on one simulated second a run, and shows what it says it shows."""

from __future__ import annotations

import os
import re
from pathlib import Path

import nbformat
import pytest
from nbclient import NotebookClient

pytestmark = pytest.mark.closed_loop

TUTORIAL = Path(__file__).resolve().parents[1] / "examples" / "tutorial.ipynb"


def outputs(cell) -> tuple[str, int]:
    """A code cell's text (streams and plain-text results) and its count of PNG images."""
    text, images = [], 0
    for output in cell.get("outputs", []):
        if output.output_type == "stream":
            text.append(output.text)
        elif output.output_type in ("execute_result", "display_data"):
            text.append(output.data.get("text/plain", ""))
            images += "image/png" in output.data
    return "".join(text), images


@pytest.fixture(scope="module")
def executed(tmp_path_factory):
    notebook = nbformat.read(TUTORIAL, as_version=4)
    for cell in notebook.cells:
        assert not cell.get("outputs"), "the notebook is stored without outputs"
    environment = {"CHEETAH3_TUTORIAL_SECONDS": "1.0", "CHEETAH3_TUTORIAL_ROBOT": "go1"}
    saved = {key: os.environ.get(key) for key in environment}
    os.environ.update(environment)
    try:
        work = tmp_path_factory.mktemp("tutorial")
        NotebookClient(notebook, timeout=600, kernel_name="python3", resources={"metadata": {"path": work}}).execute()
    finally:
        for key, value in saved.items():
            if value is None:
                os.environ.pop(key, None)
            else:
                os.environ[key] = value
    return [cell for cell in notebook.cells if cell.cell_type == "code"]


def test_the_tutorial_stands_trots_turns_and_walks_another_robot(executed):
    text = "\n".join(outputs(cell)[0] for cell in executed)
    assert "IFrame" in text  # Meshcat shown inline
    stand = re.search(r"fell: False; body height ([0-9.]+) m \(standing height ([0-9.]+) m\)", text)
    assert stand is not None, text[:3000]
    assert float(stand.group(1)) == pytest.approx(float(stand.group(2)), abs=0.02)
    trot = re.search(r"fell: False; x (-?[0-9.]+) m; MPC median", text)
    assert trot is not None and float(trot.group(1)) > 0.05
    turned = re.search(r"heading turned ([-0-9.]+) rad", text)
    assert turned is not None and 0.2 < float(turned.group(1)) < 1.0
    # the Go1's own gains, not the Cheetah 3's
    assert re.search(r"go1: standing height 0\.[0-9]+ m, stance foot damping 14\.04 N s/m", text)


def test_the_tutorial_plots_and_sweeps(executed):
    images = sum(outputs(cell)[1] for cell in executed)
    assert images >= 2  # tracking and foot forces, the turn
    sweep, _ = outputs(executed[-1])
    rows = re.findall(r"^\d+\s+([0-9.]+)\s+([-0-9.]+)\s+(True|False)$", sweep, flags=re.M)
    assert len(rows) == 2, sweep
    (slow_command, slow, slow_fell), (fast_command, fast, fast_fell) = rows
    assert (float(slow_command), float(fast_command)) == (0.3, 0.9)
    assert slow_fell == fast_fell == "False"
    assert float(fast) > float(slow) + 0.2
