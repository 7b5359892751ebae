"""A screenshot of the Meshcat view at the end of a trot, taken in a real
browser (headless Chromium), and the run's self-contained replay page.

Runs the scenario (default `trot`) for `--seconds` with the live view,
loads Meshcat's self-contained page of the run's end (live_view.replay_html
before the recording is published) in headless Chromium, driven over its
DevTools protocol: once the page is drawn (the robot in, the camera's target
on the body) it takes a screenshot, then another with the robot hidden. The
pixels that differ are the robot's: the script says how much of the frame
they cover and where their centre lies (the camera follows the body, so it
should lie near the frame's centre). Then it publishes the recording and
writes the replay page, the page a user opens.

  .venv/bin/python analysis/meshcat_screenshot.py [--seconds 10] [--scenario trot]
      [--out docs/images/meshcat_trot.png] [--replay out/meshcat_screenshot/replay.html] [--window 1280 720]

Chromium: `apt-get install chromium`. Without it the replay is still
written, a one-line note says what is missing, and the exit status is 1.
"""

from __future__ import annotations

import argparse
import base64
import contextlib
import dataclasses
import json
import os
import re
import shutil
import signal
import subprocess
import sys
import tempfile
import time
import urllib.request
import xml.etree.ElementTree as ElementTree
from pathlib import Path

import numpy as np
from PIL import Image
from websockets.sync.client import connect

from cheetah3.diagrams.live_view import CAMERA_OFFSET, PLAN_PATH, publish_replay, replay_html, start_meshcat
from cheetah3.diagrams.runner import build_diagram, run_diagram
from cheetah3.diagrams.scenario import load_scenario
from cheetah3.package_data import scenario_path

REPOSITORY = Path(__file__).resolve().parents[1]
DEFAULT_IMAGE = REPOSITORY / "docs" / "images" / "meshcat_trot.png"
DEFAULT_REPLAY = REPOSITORY / "out" / "meshcat_screenshot" / "replay.html"
CHROMIUM_NAMES = ("chromium", "chromium-browser", "google-chrome")
WINDOW = (1280, 720)  # px
PAGE_TIMEOUT = 120.0  # s: the longest the page may take to answer or to draw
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


class HeadlessPage:
    """A page in headless `chromium` (software WebGL), driven over the
    DevTools protocol: open(url), evaluate(expression), screenshot()."""

    def __init__(self, chromium: str, window: tuple[int, int] = WINDOW):
        self._profile = tempfile.TemporaryDirectory(ignore_cleanup_errors=True)  # chromium may still be writing
        command = [
            chromium,
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--use-angle=swiftshader",
            "--enable-unsafe-swiftshader",
            "--hide-scrollbars",
            "--remote-debugging-port=0",
            f"--user-data-dir={self._profile.name}",
            f"--window-size={window[0]},{window[1]}",
            "about:blank",
        ]
        # its own process group: the browser's helpers end with it
        self._process = subprocess.Popen(
            command, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True, start_new_session=True
        )
        port = None
        for line in self._process.stderr:
            found = re.search(r"DevTools listening on ws://[^:]+:(\d+)/", line)
            if found:
                port = int(found.group(1))
                break
        if port is None:
            self.close()
            raise RuntimeError("chromium did not open its DevTools port")
        with urllib.request.urlopen(f"http://127.0.0.1:{port}/json/list", timeout=30) as answer:
            pages = [target for target in json.load(answer) if target["type"] == "page"]
        self._connection = contextlib.ExitStack()
        self._socket = self._connection.enter_context(
            connect(pages[0]["webSocketDebuggerUrl"], max_size=None, open_timeout=30)
        )
        self._next_id = 0
        # the page exactly `window` (the window's own frame takes some of its height)
        self._call(
            "Emulation.setDeviceMetricsOverride", width=window[0], height=window[1], deviceScaleFactor=1, mobile=False
        )

    def _call(self, method: str, **params) -> dict:
        self._next_id += 1
        self._socket.send(json.dumps({"id": self._next_id, "method": method, "params": params}))
        while True:
            message = json.loads(self._socket.recv(timeout=PAGE_TIMEOUT))
            if message.get("id") == self._next_id:
                if "error" in message:
                    raise RuntimeError(f"chromium: {method}: {message['error'].get('message')}")
                return message.get("result", {})

    def open(self, url: str) -> None:
        self._call("Page.enable")
        self._call("Page.navigate", url=url)

    def evaluate(self, expression: str):
        """The value of a JavaScript expression in the page (awaited)."""
        result = self._call("Runtime.evaluate", expression=expression, returnByValue=True, awaitPromise=True)
        if "exceptionDetails" in result:
            raise RuntimeError(f"chromium: {expression[:60]}: {result['exceptionDetails'].get('text')}")
        return result["result"].get("value")

    def wait_for(self, condition: str, timeout: float = PAGE_TIMEOUT) -> None:
        """Waits until the JavaScript `condition` holds, then for two frames."""
        deadline = time.monotonic() + timeout
        while not self.evaluate(
            f"(() => {{ try {{ return Boolean({condition}); }} catch (e) {{ return false; }} }})()"
        ):
            if time.monotonic() > deadline:
                raise RuntimeError(f"chromium: the page never got to {condition}")
            time.sleep(0.2)
        self.evaluate(_TWO_FRAMES)

    def screenshot(self, path: Path) -> Path:
        data = self._call("Page.captureScreenshot", format="png")["data"]
        path.write_bytes(base64.b64decode(data))
        return path

    def close(self) -> None:
        if getattr(self, "_connection", None) is not None:
            self._connection.close()
        group = os.getpgid(self._process.pid) if self._process.poll() is None else None
        if group is not None:
            os.killpg(group, signal.SIGTERM)
        try:
            self._process.wait(timeout=10)
        except subprocess.TimeoutExpired:
            os.killpg(group, signal.SIGKILL)
            self._process.wait()
        self._profile.cleanup()


_TWO_FRAMES = "new Promise(done => requestAnimationFrame(() => requestAnimationFrame(() => done(true))))"
# the replay page is drawn: the robot's geometry is in, the camera's target
# is on its frame and the camera at its distance (m) from it
_DRAWN = (
    "viewer.scene_tree.find(%(robot)s).object.children.length > 0 && "
    "viewer.controls.target.distanceTo(viewer.scene_tree.find(['camera_target']).object"
    ".getWorldPosition(viewer.controls.target.clone())) < 1e-9 && "
    "viewer.scene_tree.find(['camera_target']).object.position.length() > 0 && "
    "Math.abs(viewer.camera.position.distanceTo(viewer.controls.target) / %(distance)r - 1) < 0.2"
)


def shoot(
    chromium: str, url: str, robot: list[str], distance: float, image: Path, window: tuple[int, int] = WINDOW
) -> RobotInView:
    """Screenshots the replay page at `url` to `image` once it is drawn (the
    camera `distance` m from its target), then again with the robot (the
    scene paths `robot`) hidden: where the robot lies in the first."""
    page = HeadlessPage(chromium, window)
    try:
        page.open(url)
        parts = [[part for part in path.split("/") if part] for path in robot]
        page.wait_for(_DRAWN % {"robot": json.dumps(parts[0]), "distance": distance})
        page.screenshot(image)
        hide = "; ".join(f"viewer.scene_tree.find({json.dumps(p)}).object.visible = false" for p in parts)
        page.evaluate(f"{hide}; viewer.set_dirty(); true")
        page.evaluate(_TWO_FRAMES)
        with tempfile.TemporaryDirectory() as folder:
            hidden = page.screenshot(Path(folder) / "hidden.png")
            return robot_in_view(image, hidden)
    finally:
        page.close()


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
            distance = float(np.linalg.norm(CAMERA_OFFSET) * run.description.body_size[0])
            found = shoot(chromium, still.as_uri(), robot, distance, image, window)
    replay.parent.mkdir(parents=True, exist_ok=True)
    publish_replay(meshcat, run.description, replay)
    return found


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=10.0, help="how long to trot (s)")
    parser.add_argument("--scenario", default="trot", help="a shipped scenario's name")
    parser.add_argument("--out", type=Path, default=DEFAULT_IMAGE, help="the screenshot (PNG)")
    parser.add_argument("--replay", type=Path, default=DEFAULT_REPLAY, help="the replay page (HTML)")
    parser.add_argument(
        "--window", type=int, nargs=2, default=WINDOW, metavar=("WIDTH", "HEIGHT"), help="the screenshot's size (px)"
    )
    args = parser.parse_args(argv)
    if not args.seconds > 0:
        parser.error(f"--seconds: must be positive, got {args.seconds}")
    chromium = find_chromium()
    found = run_and_shoot(args.scenario, args.seconds, args.out, args.replay, chromium, tuple(args.window))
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
