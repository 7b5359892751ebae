"""The ground the robot walks on, selected by a scenario's `terrain` block:
flat ground, stairs (up, a landing, and down), a step (up or down), a slope,
rough ground (a grid of small blocks of random height), and loose debris
(light free boxes that slide under the feet) on top of any of them.

Static terrain is a list of boxes over a ground half-space; `ground_height`
gives the height of the terrain surface at (x, y), for tests and metrics.
The controller is told nothing of any of it.
"""

import dataclasses
import math

import numpy as np
from pydrake.geometry import Box, HalfSpace
from pydrake.math import RigidTransform, RollPitchYaw
from pydrake.multibody.plant import CoulombFriction
from pydrake.multibody.tree import SpatialInertia, UnitInertia

from cheetah3.config_fields import setting

TERRAIN_KINDS = ("flat", "stairs", "step", "slope", "rough")
BLOCK_DEPTH = 0.2  # m: how far below its top surface each terrain block reaches
GROUND_SIZE = 200.0  # m: side of the ground slab under terrain blocks


@dataclasses.dataclass
class Stairs:
    """`steps` steps up, each `rise` high and `tread` deep, starting at
    x = `start`; a landing `landing` long; then (if `descend`) as many steps
    down. `width` across y (m)."""

    start: float = 1.0
    steps: int = setting(4, minimum=1)
    rise: float = setting(0.16, unit="m", above=0.0, maximum=0.3)
    tread: float = setting(0.30, unit="m", above=0.0)
    landing: float = setting(1.0, unit="m", above=0.0)
    descend: bool = True
    width: float = setting(3.0, unit="m", above=0.0)


@dataclasses.dataclass
class Step:
    """One step at x = `position`: the ground beyond it is `height` higher
    (negative: a step down) (m)."""

    position: float = 1.5
    height: float = setting(-0.05, unit="m", minimum=-0.3, maximum=0.3)


@dataclasses.dataclass
class Slope:
    """A ramp from x = `start`, inclined `angle` (deg, positive climbs),
    `length` long along x, then level ground at its top."""

    start: float = 1.0
    angle: float = setting(10.0, unit="deg", above=-45.0, below=45.0)
    length: float = setting(2.0, unit="m", above=0.0)


@dataclasses.dataclass
class Rough:
    """Square blocks `cell` wide with tops uniformly random in [0, amplitude]
    (m) over x in [start, end] and |y| <= width / 2; `seed` picks the layout."""

    amplitude: float = setting(0.03, unit="m", minimum=0.0, maximum=0.2)
    cell: float = setting(0.25, unit="m", above=0.02)
    start: float = 0.6
    end: float = 8.0
    width: float = 2.0
    seed: int = 0

    def check(self) -> None:
        """The rules between fields (validate() checks each field first)."""
        if not self.end > self.start:
            raise ValueError(f"end: must lie beyond start ({self.start} m), got {self.end}")


@dataclasses.dataclass
class Debris:
    """`count` free boxes of `size` (m) and `mass` (kg) each, dropped at
    random positions in region [x_min, x_max, y_min, y_max] (m) and random
    yaw; `seed` picks the layout."""

    count: int = setting(0, minimum=0)
    size: list[float] = setting(default_factory=lambda: [0.10, 0.08, 0.03], unit="m", length=3, above=0.0)
    mass: float = setting(0.3, unit="kg", above=0.0)
    region: list[float] = setting(
        default_factory=lambda: [0.6, 4.0, -0.3, 0.3], unit="m", length=4, entries=("x_min", "x_max", "y_min", "y_max")
    )
    seed: int = 0

    def check(self) -> None:
        """The rules between fields (validate() checks each field first)."""
        x_min, x_max, y_min, y_max = self.region
        if not (x_min < x_max and y_min < y_max):
            raise ValueError(f"region: needs [x_min, x_max, y_min, y_max] with min < max, got {self.region}")


@dataclasses.dataclass
class Terrain:
    """kind: one of TERRAIN_KINDS, configured by the block of that name;
    friction: Coulomb coefficient of every terrain surface; debris: loose
    boxes on top of any kind."""

    kind: str = setting("flat", choices=TERRAIN_KINDS, noun="terrain")
    friction: float = setting(0.8, above=0.0)
    stairs: Stairs = dataclasses.field(default_factory=Stairs)
    step: Step = dataclasses.field(default_factory=Step)
    slope: Slope = dataclasses.field(default_factory=Slope)
    rough: Rough = dataclasses.field(default_factory=Rough)
    debris: Debris = dataclasses.field(default_factory=Debris)


@dataclasses.dataclass
class TerrainBlock:
    """A static box: centre (m), size (m), pitch about y (rad)."""

    center: np.ndarray
    size: np.ndarray
    pitch: float = 0.0


def _slab(x_from: float, x_to: float, top: float, width: float, y: float = 0.0) -> TerrainBlock:
    """A level block from x_from to x_to whose top surface is at `top`."""
    return TerrainBlock(
        np.array([(x_from + x_to) / 2, y, top - BLOCK_DEPTH / 2]), np.array([x_to - x_from, width, BLOCK_DEPTH])
    )


def _stair_tops(stairs: Stairs) -> list[tuple[float, float, float]]:
    """(x_from, x_to, top) of each level of the staircase, bottom to top and
    back down."""
    levels = [(stairs.start + k * stairs.tread, (k + 1) * stairs.rise) for k in range(stairs.steps - 1)]
    top_start = stairs.start + (stairs.steps - 1) * stairs.tread
    top_end = top_start + stairs.tread + stairs.landing
    tops = [(x, x + stairs.tread, height) for x, height in levels]
    tops.append((top_start, top_end if stairs.descend else top_start + 50.0, stairs.steps * stairs.rise))
    if stairs.descend:
        tops += [
            (top_end + i * stairs.tread, top_end + (i + 1) * stairs.tread, h) for i, (_, h) in enumerate(levels[::-1])
        ]
    return tops


def _rough_tops(rough: Rough) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Cell centres x (nx,), y (ny,) and top heights (nx, ny) of rough ground."""
    nx = max(1, int(round((rough.end - rough.start) / rough.cell)))
    ny = max(1, int(round(rough.width / rough.cell)))
    xs = rough.start + rough.cell * (np.arange(nx) + 0.5)
    ys = rough.cell * (np.arange(ny) - (ny - 1) / 2)
    heights = np.random.default_rng(rough.seed).uniform(0.0, rough.amplitude, (nx, ny))
    return xs, ys, heights


def ground_base_height(terrain: Terrain) -> float:
    """z of the ground half-space under the blocks (m)."""
    return min(0.0, terrain.step.height) if terrain.kind == "step" else 0.0


def terrain_blocks(terrain: Terrain) -> list[TerrainBlock]:
    """The static boxes of `terrain` (none for flat ground)."""
    if terrain.kind == "stairs":
        width = terrain.stairs.width
        return [_slab(x_from, x_to, top, width) for x_from, x_to, top in _stair_tops(terrain.stairs)]
    if terrain.kind == "step":
        step = terrain.step
        if step.height < 0:  # the robot starts on a platform that ends at the step
            return [_slab(-50.0, step.position, 0.0, 100.0)]
        return [_slab(step.position, step.position + 50.0, step.height, 100.0)]
    if terrain.kind == "slope":
        slope = terrain.slope
        angle = math.radians(slope.angle)
        run = slope.length * math.cos(angle)
        rise = slope.length * math.sin(angle)
        # The ramp's top face runs from (start, 0) to (start + run, rise).
        normal = np.array([-math.sin(angle), 0.0, math.cos(angle)])
        middle = np.array([slope.start + run / 2, 0.0, rise / 2]) - normal * BLOCK_DEPTH / 2
        ramp = TerrainBlock(middle, np.array([slope.length, 4.0, BLOCK_DEPTH]), -angle)
        return [ramp, _slab(slope.start + run, slope.start + run + 50.0, rise, 4.0)]
    if terrain.kind == "rough":
        rough = terrain.rough
        xs, ys, heights = _rough_tops(rough)
        half = rough.cell / 2
        return [
            _slab(x - half, x + half, heights[i, j], rough.cell, y) for i, x in enumerate(xs) for j, y in enumerate(ys)
        ]
    return []


def ground_height(terrain: Terrain, x: float, y: float, blocks: list[TerrainBlock] | None = None) -> float:
    """Height of the static terrain surface at (x, y) (m), debris excluded;
    `blocks`: terrain_blocks(terrain), when the caller already has them."""
    height = ground_base_height(terrain)
    if terrain.kind == "slope":
        slope = terrain.slope
        run = slope.length * math.cos(math.radians(slope.angle))
        along = min(max(x - slope.start, 0.0), run)
        return float(math.tan(math.radians(slope.angle)) * along)
    for block in terrain_blocks(terrain) if blocks is None else blocks:
        low = block.center - block.size / 2
        high = block.center + block.size / 2
        if low[0] <= x <= high[0] and low[1] <= y <= high[1]:
            height = max(height, float(high[2]))
    return height


def add_terrain(plant, terrain: Terrain) -> list:
    """Registers the terrain's ground, blocks and debris with an unfinalized
    `plant` (debris bodies in their own model instance, "debris"); returns
    the debris bodies."""

    def friction() -> CoulombFriction:
        return CoulombFriction(terrain.friction, terrain.friction)

    world = plant.world_body()
    blocks = terrain_blocks(terrain)
    base = ground_base_height(terrain)
    if blocks:
        # A large slab, not a half-space: Drake 1.51 crashed registering
        # about 180 boxes after a half-space (the broad phase's unbounded box).
        ground, ground_pose = Box(GROUND_SIZE, GROUND_SIZE, 1.0), RigidTransform([0.0, 0.0, base - 0.5])
    else:
        ground, ground_pose = HalfSpace(), RigidTransform([0.0, 0.0, base])
    plant.RegisterCollisionGeometry(world, ground_pose, ground, "ground", friction())
    for index, block in enumerate(blocks):
        pose = RigidTransform(RollPitchYaw(0.0, block.pitch, 0.0), block.center)
        plant.RegisterCollisionGeometry(world, pose, Box(*block.size), f"terrain_block_{index}", friction())
        plant.RegisterVisualGeometry(world, pose, Box(*block.size), f"terrain_block_{index}", [0.55, 0.5, 0.45, 1.0])
    debris = terrain.debris
    bodies = []
    if debris.count == 0:
        return bodies
    model_instance = plant.AddModelInstance("debris")
    size = np.array(debris.size)
    inertia = SpatialInertia(debris.mass, np.zeros(3), UnitInertia.SolidBox(*size))
    for index in range(debris.count):
        body = plant.AddRigidBody(f"debris_{index}", model_instance, inertia)
        plant.RegisterCollisionGeometry(body, RigidTransform(), Box(*size), f"debris_{index}", friction())
        plant.RegisterVisualGeometry(body, RigidTransform(), Box(*size), f"debris_{index}", [0.3, 0.3, 0.8, 1.0])
        bodies.append(body)
    return bodies


def debris_poses(terrain: Terrain) -> list[RigidTransform]:
    """Where each debris box starts: random (seeded) x, y and yaw in the
    region, resting on the terrain surface."""
    debris = terrain.debris
    rng = np.random.default_rng(debris.seed)
    x_min, x_max, y_min, y_max = debris.region
    poses = []
    blocks = terrain_blocks(terrain)
    for _ in range(debris.count):
        x, y = rng.uniform(x_min, x_max), rng.uniform(y_min, y_max)
        z = ground_height(terrain, x, y, blocks) + debris.size[2] / 2 + 1e-3
        poses.append(RigidTransform(RollPitchYaw(0.0, 0.0, rng.uniform(-math.pi, math.pi)), [x, y, z]))
    return poses
