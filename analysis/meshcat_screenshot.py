"""A screenshot of the Meshcat view at the end of a trot, taken in a real
browser (headless Chromium), and the run's self-contained replay page.

Runs the scenario (default `trot`) for `--seconds` with the live view,
loads Meshcat's self-contained page of the run's end (live_view.replay_html
before the recording is published) in headless Chromium twice: once as it
is, once with the robot hidden. The pixels that differ are the robot's: the
script says how much of the frame they cover and where their centre lies
(the camera follows the body, so it should lie near the frame's centre).
Then it publishes the recording and writes the replay page, the page a user
opens. (Meshcat's live page is not used: headless Chromium's virtual time never
settles on its open websocket.)

  .venv/bin/python analysis/meshcat_screenshot.py [--seconds 10] [--scenario trot]
      [--out docs/images/meshcat_trot.png] [--replay out/meshcat_screenshot/replay.html]

Chromium: `apt-get install chromium`. Without it the replay is still
written, a one-line note says what is missing, and the exit status is 1.
"""

from __future__ import annotations

import argparse
import dataclasses
import shutil
import subprocess
import sys
import tempfile
import xml.etree.ElementTree as ElementTree
from pathlib import Path

import numpy as np
from cheetah3.diagrams.live_view import PLAN_PATH, publish_replay, replay_html, start_meshcat
from cheetah3.diagrams.runner import build_diagram, run_diagram
from cheetah3.diagrams.scenario import load_scenario
from PIL import Image

from cheetah3.package_data import scenario_path

REPOSITORY = Path(__file__).resolve().parents[1]
DEFAULT_IMAGE = REPOSITORY / "docs" / "images" / "meshcat_trot.png"
DEFAULT_REPLAY = REPOSITORY / "out" / "meshcat_screenshot" / "replay.html"
CHROMIUM_NAMES = ("chromium", "chromium-browser", "google-chrome")
WINDOW = (1280, 720)  # px
PAGE_TIME_MS = 2000  # the page's (virtual) time to load and draw before the shot
DIFFERENCE_THRESHOLD = 30  # of 255, summed over the channels: a pixel the robot changes


@dataclasses.dataclass
class RobotInView:
    """Where the robot lies in a screenshot: the fraction of the frame's
    pixels it covers and its centre as fractions of the frame's width and
    height (0.5, 0.5: the centre)."""

    coverage: float
    centre: tuple[float, float]

    def centred(self, margin: float = 0.2) -> bool:
        """Whether it is in view, its centre within `margin` of the frame's
        centre each way."""
        return self.coverage > 1e-3 and all(abs(c - 0.5) <= margin for c in self.centre)


def find_chromium() -> str | None:
    """The headless browser's command, or None without one."""
    for name in CHROMIUM_NAMES:
        found = shutil.which(name)
        if found:
            return found
    return None


def screenshot(
    chromium: str, url: str, path: Path, window: tuple[int, int] = WINDOW, page_time_ms: int = PAGE_TIME_MS
) -> Path:
    """Loads `url` in headless `chromium` (software WebGL) and saves what it
    draws in `page_time_ms` of the page's time to `path` (PNG, `window`
    pixels)."""
    with tempfile.TemporaryDirectory() as profile:
        command = [
            chromium,
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--use-angle=swiftshader",
            "--enable-unsafe-swiftshader",
            "--hide-scrollbars",
            f"--user-data-dir={profile}",
            f"--window-size={window[0]},{window[1]}",
            f"--virtual-time-budget={page_time_ms}",
            f"--screenshot={path}",
            url,
        ]
        subprocess.run(command, capture_output=True, timeout=180, check=True)
    if not path.is_file() or path.stat().st_size == 0:
        raise RuntimeError(f"chromium wrote no screenshot to {path}")
    return path


def robot_in_view(shown: Path, hidden: Path) -> RobotInView:
    """Where the robot is: the pixels that differ between a screenshot with
    it (`shown`) and one without (`hidden`), same camera."""
    with_robot = np.asarray(Image.open(shown).convert("RGB"), dtype=int)
    without = np.asarray(Image.open(hidden).convert("RGB"), dtype=int)
    if with_robot.shape != without.shape:
        raise ValueError(f"screenshots of different sizes: {with_robot.shape} and {without.shape}")
    mask = np.abs(with_robot - without).sum(axis=2) > DIFFERENCE_THRESHOLD
    rows, columns = np.nonzero(mask)
    if len(rows) == 0:
        return RobotInView(0.0, (float("nan"), float("nan")))
    height, width = mask.shape
    return RobotInView(float(mask.mean()), (float(columns.mean() / width), float(rows.mean() / height)))


def model_name(urdf: Path) -> str:
    """The robot's name in its URDF: its model instance's, and so its path
    under Meshcat's /drake/visualizer."""
    return ElementTree.parse(urdf).getroot().attrib["name"]


def run_and_shoot(
    scenario_name: str,
    seconds: float,
    image: Path,
    replay: Path,
    chromium: str | None,
    window: tuple[int, int] = WINDOW,
    page_time_ms: int = PAGE_TIME_MS,
) -> RobotInView | None:
    """Runs `scenario_name` for `seconds` with the live view; screenshots the
    page at the end to `image` (`window` pixels; None without `chromium`);
    writes the replay page to `replay`."""
    scenario = load_scenario(scenario_path(scenario_name))
    scenario.duration = seconds
    meshcat = start_meshcat()
    run = build_diagram(scenario, meshcat=meshcat)
    record = run_diagram(run)
    x, y, z = record.robot_states[-1][4:7]
    print(f"meshcat_screenshot: {scenario_name} {record.duration:g} s, body at ({x:.2f}, {y:.2f}, {z:.2f}) m")
    found = None
    if chromium is not None:
        image.parent.mkdir(parents=True, exist_ok=True)
        robot = [f"/drake/visualizer/{model_name(run.description.urdf_path)}", PLAN_PATH]
        with tempfile.TemporaryDirectory() as folder:
            # the page before the recording is published: held at the run's end
            still = Path(folder) / "still.html"
            still.write_text(replay_html(meshcat, run.description))
            screenshot(chromium, still.as_uri(), image, window, page_time_ms)
            for path in robot:
                meshcat.SetProperty(path, "visible", False)
            still.write_text(replay_html(meshcat, run.description))
            hidden = screenshot(chromium, still.as_uri(), Path(folder) / "hidden.png", window, page_time_ms)
            for path in robot:
                meshcat.SetProperty(path, "visible", True)
            found = robot_in_view(image, hidden)
    replay.parent.mkdir(parents=True, exist_ok=True)
    publish_replay(meshcat, run.description, replay)
    return found


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=10.0, help="how long to trot (s)")
    parser.add_argument("--scenario", default="trot", help="a shipped scenario's name")
    parser.add_argument("--out", type=Path, default=DEFAULT_IMAGE, help="the screenshot (PNG)")
    parser.add_argument("--replay", type=Path, default=DEFAULT_REPLAY, help="the replay page (HTML)")
    args = parser.parse_args(argv)
    if not args.seconds > 0:
        parser.error(f"--seconds: must be positive, got {args.seconds}")
    chromium = find_chromium()
    found = run_and_shoot(args.scenario, args.seconds, args.out, args.replay, chromium)
    print(f"meshcat_screenshot: wrote the replay page {args.replay}")
    if found is None:
        missing = ", ".join(CHROMIUM_NAMES)
        print(f"meshcat_screenshot: no screenshot: none of {missing} found (apt-get install chromium)")
        return 1
    u, v = found.centre
    print(
        f"meshcat_screenshot: wrote {args.out}; the robot covers {100 * found.coverage:.1f} % of the frame, "
        f"its centre at ({u:.2f}, {v:.2f}) of the frame's width and height"
    )
    return 0 if found.centred() else 1


if __name__ == "__main__":
    sys.exit(main())
