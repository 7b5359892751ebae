"""The live view: the robot in Meshcat (the plant in simulation, the
estimate on hardware) and the plan drawn over it, the camera following the
body, the run recorded and its self-contained replay page. Meshcat listens
on localhost only."""

import base64
import math
import re
import signal
import subprocess
import sys

import msgpack
import numpy as np
import pytest
from pydrake.systems.analysis import Simulator

from cheetah3.diagrams import SCENARIOS_DIR
from cheetah3.diagrams.live_view import (
    CAMERA_OFFSET,
    CAMERA_TARGET_PATH,
    CAMERA_TIME_CONSTANT,
    FORCE_SCALE,
    FRAME_RATE,
    GROUND_PATH,
    CameraFollower,
    PlanDrawer,
    publish_replay,
    start_meshcat,
)
from cheetah3.diagrams.runner import build_diagram, run_diagram, start_simulator
from cheetah3.diagrams.scenario import load_scenario
from cheetah3.diagrams.terrain import terrain_blocks
from cheetah3.robot.leg_kinematics import LegKinematics
from cheetah3.signals import MpcPlanVector


class RecordingMeshcat:
    """Stands in for Meshcat: keeps what was drawn, by path."""

    def __init__(self):
        self.objects, self.transforms, self.lines, self.recorded = {}, {}, {}, {}
        self.camera = None

    def SetObject(self, path, shape, rgba):  # noqa: N802 (Meshcat's names)
        self.objects[path] = shape

    def SetTransform(self, path, transform, time_in_recording=None):  # noqa: N802
        self.transforms[path] = transform.translation()
        if time_in_recording is not None:
            self.recorded.setdefault(path, []).append(time_in_recording)

    def SetCameraPose(self, camera_in_world, target_in_world):  # noqa: N802
        self.camera = (np.array(camera_in_world), np.array(target_in_world))

    def SetLine(self, path, vertices, width, rgba):  # noqa: N802
        self.lines[path] = np.array(vertices)


@pytest.fixture(scope="module")
def meshcat():
    return start_meshcat("localhost")


def test_the_plan_is_drawn_from_the_feet(description):
    drawn = RecordingMeshcat()
    drawer = PlanDrawer(description, drawn, horizon=10)
    context = drawer.CreateDefaultContext()
    state = np.zeros(37)
    state[0] = 1.0
    state[4:7] = [1.0, 2.0, 0.45]
    state[7:19] = description.standing_joint_positions(0.45)
    plan = MpcPlanVector.of(10, footholds=np.arange(12.0))
    forces = np.tile([0.0, 0.0, 250.0], 4)
    drawer.GetInputPort("robot_state").FixValue(context, state)
    drawer.GetInputPort("plan").FixValue(context, plan.value())
    drawer.GetInputPort("foot_forces").FixValue(context, forces)
    context.SetTime(1.25)
    drawer.ForcedPublish(context)
    assert set(drawn.objects) == {f"/plan/footholds/{leg}" for leg in ("FR", "FL", "HR", "HL")}
    np.testing.assert_allclose(drawn.transforms["/plan/footholds/HR"], [6.0, 7.0, 8.0])
    assert drawn.recorded["/plan/footholds/HR"] == [1.25]  # recorded at its time, for the replay
    feet = state[4:7] + LegKinematics(description).foot_positions(state[7:19])
    line = drawn.lines["/plan/forces/FL"]
    np.testing.assert_allclose(line[:, 0], feet[1], atol=1e-12)
    np.testing.assert_allclose(line[:, 1] - line[:, 0], [0.0, 0.0, 250.0 * FORCE_SCALE], atol=1e-12)


def test_a_simulation_shows_the_plant_and_the_plan(meshcat):
    scenario = load_scenario(SCENARIOS_DIR / "trot.yaml")
    scenario.duration = 0.3
    simulator = start_simulator(build_diagram(scenario, meshcat=meshcat))
    simulator.AdvanceTo(0.2)
    assert meshcat.HasPath("/drake/visualizer/cheetah3/body")
    assert meshcat.HasPath("/plan/footholds/FR") and meshcat.HasPath("/plan/forces/HL")


def test_hardware_shows_the_robot_from_its_estimate(meshcat):
    meshcat.Delete()
    scenario = load_scenario(SCENARIOS_DIR / "hardware_trot.yaml")
    scenario.duration = 0.2
    diagram = build_diagram(scenario, hardware=True, emulate=True, meshcat=meshcat)
    try:
        simulator = start_simulator(diagram)
        simulator.AdvanceTo(0.1)
    finally:
        diagram.station.close()
    assert meshcat.HasPath("/drake/visualizer/cheetah3/body")
    assert meshcat.HasPath("/plan/forces/FR")
    # the view's plant has no state of its own: the diagram's is the station's and the controller's
    assert diagram.diagram.num_continuous_states() == 0


def test_a_run_streams_to_a_rerun_viewer_on_its_address():
    """--rerun-connect: the recording goes out as the run goes, to a rerun
    gRPC server on loopback (the SDK's own, as a viewer's), and the stream
    closes cleanly at the end: every message flushed, none left to fail at
    the process's exit."""
    import socket

    import rerun as rr

    from cheetah3.diagrams.runner import run_diagram

    with socket.socket() as probe:  # a free port on loopback
        probe.bind(("127.0.0.1", 0))
        port = probe.getsockname()[1]
    viewer_side = rr.RecordingStream("cheetah3-test-viewer")
    address = rr.serve_grpc(grpc_port=port, recording=viewer_side, server_memory_limit="64MiB")
    scenario = load_scenario(SCENARIOS_DIR / "stand.yaml")
    scenario.duration = 0.3
    simulation = build_diagram(scenario, rerun_address=address)
    run = run_diagram(simulation)
    assert not run.fell
    streamer = simulation.rerun_streamer
    assert not streamer.closed
    simulation.close()  # flushes: raises if the server had not taken the frames
    assert streamer.closed
    viewer_side.disconnect()


def standing_state(description, position) -> np.ndarray:
    state = np.zeros(37)
    state[0] = 1.0
    state[4:7] = position
    state[7:19] = description.standing_joint_positions(position[2])
    return state


def test_the_camera_follows_the_body_low_pass_filtered(description):
    """It starts on the body; after the body jumps 1 m, the target closes
    1 - exp(-t / CAMERA_TIME_CONSTANT) of the gap in t (to within one frame),
    and the camera stands CAMERA_OFFSET body lengths from the target,
    which is recorded at each frame's time."""
    drawn = RecordingMeshcat()
    follower = CameraFollower(description, drawn)
    simulator = Simulator(follower)
    context = simulator.get_mutable_context()
    follower.get_input_port().FixValue(context, standing_state(description, [2.0, 1.0, 0.45]))
    simulator.Initialize()
    simulator.AdvanceTo(0.5)
    camera, target = drawn.camera
    np.testing.assert_allclose(target, [2.0, 1.0, 0.45], atol=1e-12)
    np.testing.assert_allclose(camera - target, CAMERA_OFFSET * description.body_size[0], atol=1e-12)
    follower.get_input_port().FixValue(context, standing_state(description, [3.0, 1.0, 0.45]))
    simulator.AdvanceTo(0.5 + CAMERA_TIME_CONSTANT)
    left = 3.0 - drawn.camera[1][0]
    one_frame = math.exp(-1.0 / (FRAME_RATE * CAMERA_TIME_CONSTANT))
    assert math.exp(-1.0) * one_frame - 1e-9 <= left <= math.exp(-1.0) / one_frame + 1e-9
    simulator.AdvanceTo(0.5 + 12 * CAMERA_TIME_CONSTANT)
    np.testing.assert_allclose(drawn.camera[1], [3.0, 1.0, 0.45], atol=1e-4)
    times = drawn.recorded[CAMERA_TARGET_PATH]
    assert len(times) >= FRAME_RATE * 12 * CAMERA_TIME_CONSTANT and times == sorted(times)


def replay_commands(html: str) -> list[dict]:
    """The Meshcat commands a StaticHtml page replays (msgpack, base64)."""
    blobs = re.findall(r"data:application/octet-binary;base64,([A-Za-z0-9+/=]+)", html)
    return [msgpack.unpackb(base64.b64decode(blob), strict_map_key=False) for blob in blobs]


def assert_replay_holds_the_run(html: str, scenario, robot_links: list[str], duration: float) -> None:
    """The page draws the robot's links and the terrain (its blocks and the
    ground), and its animation moves the robot and the camera's target over
    the run."""
    commands = replay_commands(html)
    objects = {c["path"] for c in commands if c["type"] == "set_object"}
    for link in robot_links:
        assert any(path.startswith(f"/drake/visualizer/cheetah3/{link}/") for path in objects), link
    blocks = terrain_blocks(scenario.terrain)
    for index in range(len(blocks)):
        assert any(path.startswith(f"/drake/visualizer/terrain_block_{index}") for path in objects), index
    assert GROUND_PATH in objects
    (animation,) = [c for c in commands if c["type"] == "set_animation"]
    tracks = {a["path"]: a["clip"] for a in animation["animations"]}
    for path in ("/drake/visualizer/cheetah3/body", CAMERA_TARGET_PATH):
        keys = {track["name"]: track["keys"] for track in tracks[path]["tracks"]}[".position"]
        last_frame = max(key["time"] for key in keys)
        assert last_frame >= math.floor(duration * FRAME_RATE) - 1, path
    assert "viewer.controls.target.copy(target)" in html  # the camera follows as it plays


LINKS = ["body"] + [f"{leg}_{part}" for leg in ("FR", "FL", "HR", "HL") for part in ("thigh", "shank", "foot")]


@pytest.mark.parametrize("physics", ["drake", "mujoco"])
def test_the_replay_page_holds_the_robot_and_the_terrain(meshcat, physics, tmp_path):
    """On both engines: the stairs' blocks (drawn by Drake's plant; beside
    the robot's view of MuJoCo's), the ground, the robot's links, the
    recording of the run."""
    meshcat.Delete()
    meshcat.DeleteRecording()
    scenario = load_scenario(SCENARIOS_DIR / "stairs.yaml")
    scenario.physics = physics
    scenario.duration = 0.3
    scenario.terrain.debris.count = 0
    simulation = build_diagram(scenario, meshcat=meshcat)
    run = run_diagram(simulation)
    assert not run.fell
    publish_replay(meshcat, simulation.description, tmp_path / "replay.html")
    html = (tmp_path / "replay.html").read_text()
    assert_replay_holds_the_run(html, scenario, LINKS, scenario.duration)


def test_meshcat_on_the_command_line_serves_the_replay_until_ctrl_c(tmp_path):
    """`--meshcat`: after the run the page stays up with the recording and
    replay.html is written beside the outputs; Ctrl-C ends it (status 0)."""
    command = [sys.executable, "-m", "cheetah3.diagrams.cli", "simulate", "stand", "--duration", "0.25"]
    command += ["--meshcat", "--no-recording", "--out", str(tmp_path)]
    process = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True)
    try:
        lines = []
        for line in process.stdout:
            lines.append(line)
            if "replay at" in line:
                break
        assert any("replay at http://" in line for line in lines), lines
        assert process.poll() is None  # still serving
        process.send_signal(signal.SIGINT)
        assert process.wait(timeout=30) == 0
    finally:
        if process.poll() is None:
            process.kill()
    html = (tmp_path / "replay.html").read_text()
    objects = {c["path"] for c in replay_commands(html) if c["type"] == "set_object"}
    assert "/drake/visualizer/cheetah3/body/cheetah3/Box" in objects and GROUND_PATH in objects


@pytest.mark.closed_loop
@pytest.mark.realtime  # a browser drawing the page: alone, not beside other tests
def test_the_screenshot_script_shows_the_robot_in_view(tmp_path, capsys):
    """analysis/meshcat_screenshot.py on a 1 s trot: the replay page written
    and holding the robot; where Chromium is installed, a screenshot in
    which the robot (the pixels that change when it is hidden) covers part
    of the frame near its centre."""
    from analysis import meshcat_screenshot

    number = r"\d+(?:\.\d+)?"
    image, replay = tmp_path / "trot.png", tmp_path / "replay.html"
    arguments = ["--seconds", "1", "--out", str(image), "--replay", str(replay), "--window", "480", "270"]
    status = meshcat_screenshot.main(arguments)  # its own command line
    printed = [line for line in capsys.readouterr().out.splitlines() if line.startswith("meshcat_screenshot: ")]
    scenario = load_scenario(SCENARIOS_DIR / "trot.yaml")
    assert_replay_holds_the_run(replay.read_text(), scenario, LINKS, 1.0)
    ran, wrote, *shot = printed
    assert re.fullmatch(rf"meshcat_screenshot: trot 1 s, body at \(({number}|-{number}), .*\) m", ran), ran
    assert wrote == f"meshcat_screenshot: wrote the replay page {replay}"
    if meshcat_screenshot.find_chromium() is None:
        assert status == 1 and not image.exists() and shot[0].startswith("meshcat_screenshot: no screenshot")
        return
    assert status == 0  # the robot in view, its centre within 0.2 of the frame's
    assert image.stat().st_size > 2_000
    from PIL import Image

    assert Image.open(image).size == (480, 270)
    found = re.fullmatch(
        rf"meshcat_screenshot: wrote {re.escape(str(image))}; the robot covers ({number}) % of the frame, "
        rf"its centre at \(({number}), ({number})\) of the frame's width and height",
        shot[0],
    )
    assert found, shot
    coverage, *centre = (float(value) for value in found.groups())
    assert 0.3 < coverage < 30.0  # %
    assert all(abs(c - 0.5) < 0.15 for c in centre), centre
