"""The live view: the robot in Meshcat (the plant in simulation, the
estimate on hardware) and the plan drawn over it. Meshcat listens on
localhost only."""

import numpy as np
import pytest
from cheetah3.diagrams import SCENARIOS_DIR
from cheetah3.diagrams.live_view import FORCE_SCALE, PlanDrawer, start_meshcat
from cheetah3.diagrams.runner import build_diagram, start_simulator
from cheetah3.diagrams.scenario import load_scenario

from cheetah3.robot.leg_kinematics import LegKinematics
from cheetah3.signals import MpcPlanVector


class RecordingMeshcat:
    """Stands in for Meshcat: keeps what was drawn, by path."""

    def __init__(self):
        self.objects, self.transforms, self.lines = {}, {}, {}

    def SetObject(self, path, shape, rgba):  # noqa: N802 (Meshcat's names)
        self.objects[path] = shape

    def SetTransform(self, path, transform):  # noqa: N802
        self.transforms[path] = transform.translation()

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
    drawer.ForcedPublish(context)
    assert set(drawn.objects) == {f"/plan/footholds/{leg}" for leg in ("FR", "FL", "HR", "HL")}
    np.testing.assert_allclose(drawn.transforms["/plan/footholds/HR"], [6.0, 7.0, 8.0])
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
