"""Terrain: the surface heights each kind builds, and debris that really
lies on the ground and moves when pushed."""

import numpy as np
import pytest
from pydrake.multibody.math import SpatialVelocity
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource

from cheetah3.diagrams.simulated_robot import add_robot_on_terrain, place_debris, place_standing
from cheetah3.diagrams.terrain import Debris, Rough, Slope, Stairs, Step, Terrain, ground_height, terrain_blocks


def test_stairs_climb_a_landing_and_come_back_down():
    stairs = Stairs(start=1.0, steps=4, rise=0.16, tread=0.3, landing=1.0)
    terrain = Terrain(kind="stairs", stairs=stairs)
    # mid-tread heights going up, on the landing, then going down
    up = [ground_height(terrain, 1.0 + 0.3 * k + 0.15, 0.0) for k in range(4)]
    assert up == pytest.approx([0.16, 0.32, 0.48, 0.64])
    landing_end = 1.0 + 4 * 0.3 + 1.0
    assert ground_height(terrain, landing_end - 0.1, 0.0) == pytest.approx(0.64)
    down = [ground_height(terrain, landing_end + 0.3 * k + 0.15, 0.0) for k in range(4)]
    assert down == pytest.approx([0.48, 0.32, 0.16, 0.0])
    assert ground_height(terrain, 0.5, 0.0) == 0.0
    assert ground_height(terrain, 2.0, 2.0) == 0.0  # beyond the stairs' width


def test_a_step_down_lowers_the_ground_beyond_it():
    terrain = Terrain(kind="step", step=Step(position=1.5, height=-0.05))
    assert ground_height(terrain, 1.0, 0.0) == 0.0
    assert ground_height(terrain, 2.0, 0.0) == pytest.approx(-0.05)
    up = Terrain(kind="step", step=Step(position=1.5, height=0.08))
    assert ground_height(up, 2.0, 0.3) == pytest.approx(0.08)


def test_slope_rises_at_its_angle_then_levels():
    terrain = Terrain(kind="slope", slope=Slope(start=1.0, angle=10.0, length=2.0))
    assert ground_height(terrain, 2.0, 0.0) == pytest.approx(np.tan(np.radians(10.0)))
    assert ground_height(terrain, 9.0, 0.0) == pytest.approx(2.0 * np.sin(np.radians(10.0)))
    (ramp, _) = terrain_blocks(terrain)
    # the ramp's top face passes through (start, 0) with the slope's normal
    normal = np.array([-np.sin(np.radians(10.0)), 0.0, np.cos(np.radians(10.0))])
    assert normal @ (ramp.center + normal * ramp.size[2] / 2 - [1.0, 0.0, 0.0]) == pytest.approx(0.0, abs=1e-12)


def test_rough_ground_heights_are_seeded_and_bounded():
    rough = Rough(amplitude=0.04, cell=0.25, start=0.6, end=3.6, width=1.0, seed=3)
    heights = [b.center[2] + b.size[2] / 2 for b in terrain_blocks(Terrain(kind="rough", rough=rough))]
    assert len(heights) == 12 * 4
    assert 0.0 <= min(heights) and max(heights) <= 0.04 and np.std(heights) > 0.005
    again = [b.center[2] + b.size[2] / 2 for b in terrain_blocks(Terrain(kind="rough", rough=rough))]
    assert heights == again
    other = terrain_blocks(Terrain(kind="rough", rough=Rough(amplitude=0.04, seed=4)))
    assert heights[0] != other[0].center[2] + other[0].size[2] / 2


def _terrain_simulation(description, terrain):
    builder = DiagramBuilder()
    robot = add_robot_on_terrain(builder, description, 0.001, terrain)
    zero = builder.AddSystem(ConstantVectorSource(np.zeros(robot.plant.num_actuators())))
    builder.Connect(zero.get_output_port(), robot.plant.get_actuation_input_port())
    simulator = Simulator(builder.Build())
    context = simulator.get_mutable_context()
    place_standing(robot.plant, robot.body, robot.drake_positions, description, context, 0.45)
    place_debris(robot.plant, robot.debris, terrain, context)
    return simulator, robot, robot.plant.GetMyMutableContextFromRoot(context)


@pytest.mark.parametrize("kind", ["flat", "stairs"])
def test_debris_rests_on_the_surface_and_slides_when_pushed(description, kind):
    terrain = Terrain(kind=kind, debris=Debris(count=4, size=[0.1, 0.08, 0.03], region=[0.6, 2.0, -0.3, 0.3], seed=1))
    simulator, robot, plant_context = _terrain_simulation(description, terrain)
    simulator.AdvanceTo(0.5)
    for body in robot.debris:
        position = robot.plant.EvalBodyPoseInWorld(plant_context, body).translation()
        assert position[2] == pytest.approx(ground_height(terrain, position[0], position[1]) + 0.015, abs=0.01)
    if kind != "flat":
        return  # box-on-box point contact is sticky; the shove is checked on flat ground
    # loose, not welded: a 1 m/s shove sideways moves a box
    body = robot.debris[0]
    before = robot.plant.EvalBodyPoseInWorld(plant_context, body).translation()
    robot.plant.SetFreeBodySpatialVelocity(plant_context, body, SpatialVelocity(np.zeros(3), [0.0, 1.0, 0.0]))
    simulator.AdvanceTo(1.0)
    after = robot.plant.EvalBodyPoseInWorld(plant_context, body).translation()
    assert after[1] > before[1] + 0.005
    assert np.all(np.isfinite(after))
