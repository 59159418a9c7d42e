"""Flat arenas: boundary walls, static and moving obstacles, free-space queries, named layouts.

The geometry lives in Python first: a :class:`Layout` (frozen) lists the arena size and its
obstacles, and answers 2-D queries -- signed distance to the nearest obstacle or wall,
:meth:`Layout.is_free`, an :class:`OccupancyGrid` -- without any physics, so a planner
(e.g. RRT*) and the simulation share the same geometry. :func:`generate_layout` draws a
layout from an :class:`ArenaSpec` and a seeded ``np.random.Generator``; :func:`named_layout`
returns fixed layouts from the papers. :class:`Arena` then builds a layout in a
:class:`~roughnav.sim.world.World` (primitive shapes only), moves its moving obstacles at
every control step and samples start and goal positions by rejection against the 2-D
geometry, never through physics queries.

The arena spans [-size_x / 2, size_x / 2] x [-size_y / 2, size_y / 2]; the walls stand just
outside it.
"""

from __future__ import annotations

import dataclasses
import functools
import itertools
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Literal

import numpy as np
import pybullet
from numba import njit

from roughnav.sim.world import World

__all__ = [
    "NAMED_LAYOUTS",
    "SHAPES",
    "Arena",
    "ArenaSpec",
    "Layout",
    "MovingObstacle",
    "MovingSpec",
    "Obstacle",
    "OccupancyGrid",
    "generate_layout",
    "named_layout",
]

Shape = Literal["box", "cylinder", "sphere"]
SHAPES: tuple[Shape, ...] = ("box", "cylinder", "sphere")
"""Obstacle shapes an arena can hold."""

_WALL_RGBA = (0.55, 0.55, 0.6, 1.0)
_STATIC_RGBA = (0.9, 0.55, 0.2, 1.0)
_MOVING_RGBA = (0.85, 0.15, 0.15, 1.0)


@dataclass(frozen=True)
class Obstacle:
    """A static obstacle standing on the ground.

    Attributes:
        shape: ``"box"``, ``"cylinder"`` or ``"sphere"``.
        x, y: centre of the footprint (m).
        half_x, half_y: footprint half-extents along the obstacle's own axes (boxes), or the
            radius twice (cylinders, spheres) (m).
        height: height (m); a sphere's is its diameter.
        yaw: rotation of a box about z (rad).
    """

    shape: Shape
    x: float
    y: float
    half_x: float
    half_y: float
    height: float
    yaw: float = 0.0

    def __post_init__(self) -> None:
        if self.shape not in SHAPES:
            raise ValueError(f"shape must be one of {SHAPES}, got {self.shape!r}")
        if not (self.half_x > 0.0 and self.half_y > 0.0 and self.height > 0.0):
            raise ValueError(f"obstacle sizes must be > 0, got {self}")

    @classmethod
    def box(
        cls, x: float, y: float, size: Sequence[float] = (0.5, 0.5, 0.5), yaw: float = 0.0
    ) -> Obstacle:
        """A box of full size (length, width, height) centred at (x, y), rotated by yaw."""
        return cls("box", x, y, 0.5 * size[0], 0.5 * size[1], float(size[2]), yaw)

    @classmethod
    def cylinder(cls, x: float, y: float, radius: float = 0.25, height: float = 0.5) -> Obstacle:
        """An upright cylinder at (x, y)."""
        return cls("cylinder", x, y, radius, radius, height)

    @classmethod
    def sphere(cls, x: float, y: float, radius: float = 0.25) -> Obstacle:
        """A sphere resting on the ground at (x, y)."""
        return cls("sphere", x, y, radius, radius, 2.0 * radius)

    @property
    def bounding_radius(self) -> float:
        """Radius of the smallest circle about (x, y) that covers the footprint (m)."""
        return math.hypot(self.half_x, self.half_y) if self.shape == "box" else self.half_x

    def at(self, x: float, y: float) -> Obstacle:
        """The same obstacle moved to (x, y)."""
        return dataclasses.replace(self, x=x, y=y)


@dataclass(frozen=True)
class MovingObstacle:
    """An obstacle that travels along waypoints at a constant speed.

    ``mode="pingpong"`` goes back and forth along the open polyline; ``mode="loop"`` closes
    it and goes round. The obstacle's own x, y are ignored; it starts at the first waypoint.

    Attributes:
        obstacle: shape and size.
        waypoints: path vertices ((x, y), ...), at least two (m).
        speed: speed along the path (m/s; the DDPG paper's moving obstacles: 0.2 m/s).
        mode: ``"pingpong"`` or ``"loop"``.
    """

    obstacle: Obstacle
    waypoints: tuple[tuple[float, float], ...]
    speed: float
    mode: Literal["pingpong", "loop"] = "pingpong"

    def __post_init__(self) -> None:
        if len(self.waypoints) < 2:
            raise ValueError(f"waypoints needs at least two points, got {self.waypoints!r}")
        if self.mode not in ("pingpong", "loop"):
            raise ValueError(f"mode must be 'pingpong' or 'loop', got {self.mode!r}")
        if self.speed < 0.0:
            raise ValueError(f"speed must be >= 0, got {self.speed!r}")

    @functools.cached_property
    def _path(self) -> tuple[np.ndarray, np.ndarray]:
        """Path vertices (closed for loops) and cumulative arc length at each."""
        points = np.array(self.waypoints, dtype=float)
        if self.mode == "loop":
            points = np.vstack([points, points[:1]])
        lengths = np.hypot(*np.diff(points, axis=0).T)
        return points, np.concatenate([[0.0], np.cumsum(lengths)])

    @property
    def length(self) -> float:
        """Length of the path (m), the closing segment included for loops."""
        return float(self._path[1][-1])

    def position(self, t: float) -> tuple[float, float]:
        """Position (x, y) after ``t`` seconds of travel from the first waypoint."""
        points, arc = self._path
        total = arc[-1]
        if total <= 0.0:
            return float(points[0, 0]), float(points[0, 1])
        s = (self.speed * t) % (2.0 * total if self.mode == "pingpong" else total)
        if s > total:
            s = 2.0 * total - s
        i = min(int(np.searchsorted(arc, s, side="right")) - 1, len(arc) - 2)
        frac = (s - arc[i]) / (arc[i + 1] - arc[i]) if arc[i + 1] > arc[i] else 0.0
        p = points[i] + frac * (points[i + 1] - points[i])
        return float(p[0]), float(p[1])


@dataclass(frozen=True)
class OccupancyGrid:
    """A 2-D occupancy grid: ``occupied[row, col]`` covers the cell whose centre is
    (origin[0] + (col + 0.5) resolution, origin[1] + (row + 0.5) resolution)."""

    occupied: np.ndarray
    origin: tuple[float, float]
    resolution: float


@njit(cache=True)
def _point_footprint_distance(x: float, y: float, circles: np.ndarray, boxes: np.ndarray) -> float:
    """Signed distance from one point to the nearest footprint; +inf with no obstacles."""
    best = np.inf
    for i in range(circles.shape[0]):
        d = math.hypot(x - circles[i, 0], y - circles[i, 1]) - circles[i, 2]
        best = min(best, d)
    for i in range(boxes.shape[0]):
        dx, dy = x - boxes[i, 0], y - boxes[i, 1]
        c, s = boxes[i, 2], boxes[i, 3]
        qx = abs(c * dx + s * dy) - boxes[i, 4]
        qy = abs(-s * dx + c * dy) - boxes[i, 5]
        outside = math.hypot(max(qx, 0.0), max(qy, 0.0))
        inside = min(max(qx, qy), 0.0)
        best = min(best, outside + inside)
    return best


@njit(cache=True)
def _footprint_distance(
    px: np.ndarray, py: np.ndarray, circles: np.ndarray, boxes: np.ndarray
) -> np.ndarray:
    """Signed distance from points (N,) to the nearest footprint; +inf with no obstacles.

    ``circles`` rows are (x, y, r); ``boxes`` rows are (x, y, cos yaw, sin yaw, hx, hy).
    Compiled: an env asks this once per step, for one point, and numpy's per-call overhead
    would cost more than the geometry.
    """
    out = np.empty(px.shape[0])
    for k in range(px.shape[0]):
        out[k] = _point_footprint_distance(px[k], py[k], circles, boxes)
    return out


def _footprint_arrays(obstacles: Sequence[Obstacle]) -> tuple[np.ndarray, np.ndarray]:
    """Pack footprints into the circle and box arrays of :func:`_footprint_distance`."""
    circles = [(o.x, o.y, o.half_x) for o in obstacles if o.shape != "box"]
    boxes = [
        (o.x, o.y, math.cos(o.yaw), math.sin(o.yaw), o.half_x, o.half_y)
        for o in obstacles
        if o.shape == "box"
    ]
    return np.array(circles, dtype=float).reshape(-1, 3), np.array(boxes, dtype=float).reshape(
        -1, 6
    )


@dataclass(frozen=True)
class Layout:
    """The 2-D description of a flat arena: size, walls, static and moving obstacles.

    Geometry queries here cover the walls and the static obstacles; :class:`Arena` adds the
    moving obstacles at their current positions.

    Attributes:
        size_x, size_y: inner size of the arena (m).
        obstacles: static obstacles.
        moving: moving obstacles.
        walls: whether boundary walls enclose the arena (when False, the arena edge still
            bounds sampling and counts as an obstacle in the queries).
        wall_height, wall_thickness: wall dimensions (m).
    """

    size_x: float
    size_y: float
    obstacles: tuple[Obstacle, ...] = ()
    moving: tuple[MovingObstacle, ...] = ()
    walls: bool = True
    wall_height: float = 0.5
    wall_thickness: float = 0.1

    def __post_init__(self) -> None:
        if not (self.size_x > 0.0 and self.size_y > 0.0):
            raise ValueError(f"size_x and size_y must be > 0, got {self.size_x}, {self.size_y}")

    @functools.cached_property
    def _arrays(self) -> tuple[np.ndarray, np.ndarray]:
        return _footprint_arrays(self.obstacles)

    def distance(self, x: float | np.ndarray, y: float | np.ndarray) -> float | np.ndarray:
        """Signed distance (m) from points to the nearest static obstacle or the arena edge.

        Negative inside an obstacle or outside the arena. Accepts scalars or arrays.
        """
        hx, hy = 0.5 * self.size_x, 0.5 * self.size_y
        if isinstance(x, float | int) and isinstance(y, float | int):
            edge = min(x + hx, hx - x, y + hy, hy - y)
            return min(edge, _point_footprint_distance(float(x), float(y), *self._arrays))
        px, py = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
        flat_x, flat_y = np.atleast_1d(px).ravel(), np.atleast_1d(py).ravel()
        edge = np.minimum(
            np.minimum(flat_x + hx, hx - flat_x), np.minimum(flat_y + hy, hy - flat_y)
        )
        d = np.minimum(edge, _footprint_distance(flat_x, flat_y, *self._arrays))
        return float(d[0]) if px.ndim == 0 and py.ndim == 0 else d.reshape(np.shape(px))

    def is_free(
        self, x: float | np.ndarray, y: float | np.ndarray, radius: float = 0.0
    ) -> bool | np.ndarray:
        """Whether a disc of ``radius`` at (x, y) touches no static obstacle and no wall."""
        d = self.distance(x, y)
        return bool(d >= radius) if isinstance(d, float) else d >= radius

    def occupancy_grid(self, resolution: float = 0.05, inflation: float = 0.0) -> OccupancyGrid:
        """Grid over the arena; a cell is occupied when its centre is within ``inflation``
        of an obstacle or wall (inflate by the robot radius for a planner)."""
        if not resolution > 0.0:
            raise ValueError(f"resolution must be > 0, got {resolution!r}")
        nx = math.ceil(self.size_x / resolution)
        ny = math.ceil(self.size_y / resolution)
        x0, y0 = -0.5 * self.size_x, -0.5 * self.size_y
        xs = x0 + (np.arange(nx) + 0.5) * resolution
        ys = y0 + (np.arange(ny) + 0.5) * resolution
        gx, gy = np.meshgrid(xs, ys)
        occupied = np.asarray(self.distance(gx, gy)) < inflation
        return OccupancyGrid(occupied, (x0, y0), float(resolution))


@dataclass(frozen=True)
class MovingSpec:
    """How to generate one moving obstacle.

    Attributes:
        shape: obstacle shape.
        size: footprint diameter (box side) (m).
        height: obstacle height (m; spheres use their diameter).
        speed: speed along the path (m/s).
        n_waypoints: number of random waypoints.
        mode: ``"pingpong"`` or ``"loop"``.
    """

    shape: Shape = "cylinder"
    size: float = 0.3
    height: float = 0.5
    speed: float = 0.2
    n_waypoints: int = 2
    mode: Literal["pingpong", "loop"] = "pingpong"


@dataclass(frozen=True)
class ArenaSpec:
    """Parameters of a random flat arena (see :func:`generate_layout`).

    Attributes:
        size_x, size_y: inner size of the arena (m).
        n_obstacles: number of static obstacles; ignored when ``density`` is set.
        density: static obstacles per square metre (rounded to a count), or None.
        shapes: shapes to draw obstacles from, uniformly.
        size_range: (min, max) footprint diameter or box side, uniform (m).
        height: obstacle height (m; spheres use their diameter).
        min_clearance: smallest gap between obstacles, and between obstacles and walls (m).
        n_passages: number of partition walls across the arena, evenly spaced along x, each
            with one gap of ``passage_width`` at a random position (narrow passages).
        passage_width: width of each gap (m).
        moving: moving obstacles to add.
        keep_out: discs (x, y, r) that obstacles must not touch (e.g. a fixed start).
        walls: whether boundary walls enclose the arena.
        wall_height: wall and partition height (m).
        max_tries: placement attempts per obstacle before giving up.
    """

    size_x: float = 10.0
    size_y: float = 10.0
    n_obstacles: int = 8
    density: float | None = None
    shapes: tuple[Shape, ...] = SHAPES
    size_range: tuple[float, float] = (0.3, 1.0)
    height: float = 0.5
    min_clearance: float = 0.5
    n_passages: int = 0
    passage_width: float = 1.0
    moving: tuple[MovingSpec, ...] = ()
    keep_out: tuple[tuple[float, float, float], ...] = ()
    walls: bool = True
    wall_height: float = 0.5
    max_tries: int = 500

    def __post_init__(self) -> None:
        if not (self.size_x > 0.0 and self.size_y > 0.0):
            raise ValueError(f"size_x and size_y must be > 0, got {self.size_x}, {self.size_y}")
        if self.n_obstacles < 0:
            raise ValueError(f"n_obstacles must be >= 0, got {self.n_obstacles!r}")
        if self.density is not None and self.density < 0.0:
            raise ValueError(f"density must be >= 0 or None, got {self.density!r}")
        bad = [s for s in self.shapes if s not in SHAPES]
        if not self.shapes or bad:
            raise ValueError(f"shapes must be a non-empty subset of {SHAPES}, got {self.shapes}")
        low, high = self.size_range
        if not 0.0 < low <= high:
            raise ValueError(f"size_range must satisfy 0 < min <= max, got {self.size_range}")
        if self.min_clearance < 0.0:
            raise ValueError(f"min_clearance must be >= 0, got {self.min_clearance!r}")
        if self.n_passages < 0 or not 0.0 < self.passage_width < self.size_y:
            raise ValueError(
                "n_passages must be >= 0 and 0 < passage_width < size_y, got "
                f"{self.n_passages!r}, {self.passage_width!r}"
            )

    @property
    def obstacle_count(self) -> int:
        """Number of static obstacles to place."""
        if self.density is None:
            return self.n_obstacles
        return round(self.density * self.size_x * self.size_y)


def _make_obstacle(
    shape: Shape, x: float, y: float, size: float, height: float, yaw: float
) -> Obstacle:
    """An obstacle of footprint diameter (or box side) ``size``."""
    if shape == "box":
        return Obstacle.box(x, y, (size, size, height), yaw)
    if shape == "cylinder":
        return Obstacle.cylinder(x, y, 0.5 * size, height)
    return Obstacle.sphere(x, y, 0.5 * size)


def _partitions(spec: ArenaSpec, rng: np.random.Generator) -> list[Obstacle]:
    """Partition walls across the arena, each with one gap, evenly spaced along x."""
    walls: list[Obstacle] = []
    thickness = 0.1
    hy = 0.5 * spec.size_y
    for i in range(spec.n_passages):
        x = -0.5 * spec.size_x + (i + 1) * spec.size_x / (spec.n_passages + 1)
        gap_low = rng.uniform(-hy, hy - spec.passage_width)
        for y0, y1 in ((-hy, gap_low), (gap_low + spec.passage_width, hy)):
            if y1 - y0 > 1e-6:
                walls.append(
                    Obstacle.box(x, 0.5 * (y0 + y1), (thickness, y1 - y0, spec.wall_height))
                )
    return walls


def generate_layout(spec: ArenaSpec, rng: np.random.Generator) -> Layout:
    """Draw a random layout: partitions, then static obstacles, then moving obstacles.

    Each obstacle is placed by rejection sampling until its footprint keeps
    ``spec.min_clearance`` from every wall, partition, earlier obstacle and keep-out disc
    (checked exactly against earlier footprints, conservatively with the new obstacle's
    bounding circle). A moving obstacle's waypoints and the segments between them keep the
    same clearance from the static geometry (moving obstacles may cross each other's paths).
    The same spec and generator state give the same layout.

    Raises:
        RuntimeError: when an obstacle cannot be placed in ``spec.max_tries`` attempts.
    """
    placed = _partitions(spec, rng)
    keep_out = np.array(spec.keep_out, dtype=float).reshape(-1, 3)
    hx, hy = 0.5 * spec.size_x, 0.5 * spec.size_y

    def clearance(x: np.ndarray, y: np.ndarray) -> np.ndarray:
        layout = Layout(spec.size_x, spec.size_y, tuple(placed))
        d = np.asarray(layout.distance(x, y))
        if len(keep_out):
            d = np.minimum(d, _footprint_distance(x, y, keep_out, np.zeros((0, 6))))
        return d

    low, high = spec.size_range
    count = spec.obstacle_count
    for k in range(count):
        shape = spec.shapes[int(rng.integers(len(spec.shapes)))]
        size = float(rng.uniform(low, high))
        yaw = float(rng.uniform(-math.pi, math.pi)) if shape == "box" else 0.0
        for _ in range(spec.max_tries):
            x, y = float(rng.uniform(-hx, hx)), float(rng.uniform(-hy, hy))
            candidate = _make_obstacle(shape, x, y, size, spec.height, yaw)
            need = candidate.bounding_radius + spec.min_clearance
            if clearance(np.array([x]), np.array([y]))[0] >= need:
                placed.append(candidate)
                break
        else:
            raise RuntimeError(
                f"could not place static obstacle {k + 1} of {count} in {spec.max_tries} tries; "
                "lower n_obstacles/density, size_range or min_clearance, or enlarge the arena"
            )
    moving: list[MovingObstacle] = []
    for k, m in enumerate(spec.moving):
        template = _make_obstacle(m.shape, 0.0, 0.0, m.size, m.height, 0.0)
        need = template.bounding_radius + spec.min_clearance
        for _ in range(spec.max_tries):
            points = np.column_stack(
                [rng.uniform(-hx, hx, m.n_waypoints), rng.uniform(-hy, hy, m.n_waypoints)]
            )
            ends = np.vstack([points, points[:1]]) if m.mode == "loop" else points
            samples = [
                np.linspace(a, b, max(2, math.ceil(np.hypot(*(b - a)) / 0.05)))
                for a, b in itertools.pairwise(ends)
            ]
            path = np.vstack(samples)
            if clearance(path[:, 0], path[:, 1]).min() >= need:
                waypoints = tuple((float(px), float(py)) for px, py in points)
                moving.append(MovingObstacle(template, waypoints, m.speed, m.mode))
                break
        else:
            raise RuntimeError(
                f"could not place moving obstacle {k + 1} of {len(spec.moving)} in "
                f"{spec.max_tries} tries; lower its size or min_clearance, or enlarge the arena"
            )
    return Layout(
        spec.size_x,
        spec.size_y,
        tuple(placed),
        tuple(moving),
        walls=spec.walls,
        wall_height=spec.wall_height,
    )


def _four_corners(size: float = 4.0, cube: float = 0.5, inset: float = 1.0) -> Layout:
    """Four cubes, one near each corner (Yuan, DDPG paper, Fig. 2b; the paper gives no
    coordinates, so the cube centres are at (±(size / 2 - inset), ±(size / 2 - inset)))."""
    c = 0.5 * size - inset
    cubes = tuple(
        Obstacle.box(sx * c, sy * c, (cube, cube, cube)) for sx in (-1, 1) for sy in (-1, 1)
    )
    return Layout(size, size, cubes)


NAMED_LAYOUTS: dict[str, Callable[[], Layout]] = {
    "empty_4x4": lambda: Layout(4.0, 4.0),
    "four_corners_4x4": _four_corners,
}
"""Fixed layouts by name: ``empty_4x4`` (walls only; DDPG paper Fig. 2a) and
``four_corners_4x4`` (DDPG paper Fig. 2b)."""


def named_layout(name: str) -> Layout:
    """The fixed layout called ``name`` (see :data:`NAMED_LAYOUTS`)."""
    try:
        return NAMED_LAYOUTS[name]()
    except KeyError:
        raise ValueError(f"name must be one of {sorted(NAMED_LAYOUTS)}, got {name!r}") from None


@dataclass
class _MovingBody:
    """A moving obstacle in the world: its body, travel time and current position."""

    spec: MovingObstacle
    body_id: int
    t: float
    xy: tuple[float, float]


class Arena:
    """A :class:`Layout` built in a world, with moving obstacles advanced every control step.

    Static obstacles and walls are static bodies (mass 0) of primitive shapes; moving
    obstacles are static bodies moved with ``resetBasePositionAndOrientation`` before the
    physics of each :meth:`World.step`. Queries add the moving obstacles, at their current
    positions, to the layout's.

    Args:
        world: the world to build in.
        layout: what to build.
        lateral_friction: friction of walls and obstacles.
    """

    def __init__(self, world: World, layout: Layout, *, lateral_friction: float = 0.5) -> None:
        self.world = world
        self.layout = layout
        self.wall_ids: list[int] = []
        self.obstacle_ids: list[int] = []
        if layout.walls:
            t, h = layout.wall_thickness, layout.wall_height
            hx, hy = 0.5 * layout.size_x, 0.5 * layout.size_y
            for x, y, sx, sy in (
                (0.0, hy + 0.5 * t, layout.size_x + 2 * t, t),
                (0.0, -hy - 0.5 * t, layout.size_x + 2 * t, t),
                (hx + 0.5 * t, 0.0, t, layout.size_y),
                (-hx - 0.5 * t, 0.0, t, layout.size_y),
            ):
                self.wall_ids.append(self._spawn(Obstacle.box(x, y, (sx, sy, h)), _WALL_RGBA))
        for obstacle in layout.obstacles:
            self.obstacle_ids.append(self._spawn(obstacle, _STATIC_RGBA))
        self._moving: list[_MovingBody] = []
        for m in layout.moving:
            xy = m.position(0.0)
            self._moving.append(
                _MovingBody(m, self._spawn(m.obstacle.at(*xy), _MOVING_RGBA), 0.0, xy)
            )
        for body in self.body_ids:
            world.client.changeDynamics(body, -1, lateralFriction=lateral_friction)
        world.add_step_callback(self.advance)

    @property
    def body_ids(self) -> list[int]:
        """Body ids of walls, static obstacles and moving obstacles."""
        return self.wall_ids + self.obstacle_ids + self.moving_ids

    @property
    def moving_ids(self) -> list[int]:
        """Body ids of the moving obstacles, in layout order."""
        return [m.body_id for m in self._moving]

    def moving_positions(self) -> np.ndarray:
        """Current (x, y) of each moving obstacle, shape (k, 2)."""
        return np.array([m.xy for m in self._moving], dtype=float).reshape(-1, 2)

    def _spawn(self, obstacle: Obstacle, rgba: tuple[float, float, float, float]) -> int:
        """Create a static body for an obstacle; return its id."""
        c = self.world.client
        if obstacle.shape == "box":
            half = (obstacle.half_x, obstacle.half_y, 0.5 * obstacle.height)
            col = c.createCollisionShape(pybullet.GEOM_BOX, halfExtents=half)
            vis = c.createVisualShape(pybullet.GEOM_BOX, halfExtents=half, rgbaColor=rgba)
        elif obstacle.shape == "cylinder":
            # Collides as a capsule whose straight part is the cylinder (its caps lie below the
            # ground and above the top): the same surface wherever a robot or a ray meets it,
            # and Bullet casts a ray at a capsule in a quarter of a cylinder's time (120 rays
            # past 8 of them on this machine: 165 against 614 us).
            r, h = obstacle.half_x, obstacle.height
            col = c.createCollisionShape(pybullet.GEOM_CAPSULE, radius=r, height=h)
            vis = c.createVisualShape(pybullet.GEOM_CYLINDER, radius=r, length=h, rgbaColor=rgba)
        else:
            r = obstacle.half_x
            col = c.createCollisionShape(pybullet.GEOM_SPHERE, radius=r)
            vis = c.createVisualShape(pybullet.GEOM_SPHERE, radius=r, rgbaColor=rgba)
        return c.createMultiBody(
            baseMass=0.0,
            baseCollisionShapeIndex=col,
            baseVisualShapeIndex=vis,
            basePosition=(obstacle.x, obstacle.y, 0.5 * obstacle.height),
            baseOrientation=c.getQuaternionFromEuler((0.0, 0.0, obstacle.yaw)),
        )

    def _place(self, moving: _MovingBody, t: float) -> None:
        """Put a moving obstacle where it is after ``t`` s of travel."""
        moving.t = t
        moving.xy = moving.spec.position(t)
        pybullet.resetBasePositionAndOrientation(
            moving.body_id,
            (moving.xy[0], moving.xy[1], 0.5 * moving.spec.obstacle.height),
            (0.0, 0.0, 0.0, 1.0),
            physicsClientId=self.world.client_id,
        )

    def advance(self, dt: float) -> None:
        """Move every moving obstacle ``dt`` seconds along its path (called by the world)."""
        for m in self._moving:
            self._place(m, m.t + dt)

    def reset(self, times: Sequence[float] | None = None) -> None:
        """Put the moving obstacles back at their first waypoint, or ``times`` s along."""
        times = [0.0] * len(self._moving) if times is None else list(times)
        if len(times) != len(self._moving):
            raise ValueError(f"times needs {len(self._moving)} entries, got {len(times)}")
        for m, t in zip(self._moving, times, strict=True):
            self._place(m, float(t))

    def distance(self, x: float | np.ndarray, y: float | np.ndarray) -> float | np.ndarray:
        """Signed distance (m) to the nearest obstacle (moving ones where they are now) or
        the arena edge; negative inside. Accepts scalars or arrays."""
        d = self.layout.distance(x, y)
        if not self._moving:
            return d
        px = np.atleast_1d(np.asarray(x, dtype=float)).ravel()
        py = np.atleast_1d(np.asarray(y, dtype=float)).ravel()
        current = [m.spec.obstacle.at(*m.xy) for m in self._moving]
        dm = _footprint_distance(px, py, *_footprint_arrays(current))
        if isinstance(d, float):
            return min(d, float(dm[0]))
        return np.minimum(d, dm.reshape(np.shape(d)))

    def is_free(
        self, x: float | np.ndarray, y: float | np.ndarray, radius: float = 0.0
    ) -> bool | np.ndarray:
        """Whether a disc of ``radius`` at (x, y) touches no obstacle (moving ones where they
        are now) and no wall."""
        d = self.distance(x, y)
        return bool(d >= radius) if isinstance(d, float) else d >= radius

    def sample_free(
        self, rng: np.random.Generator, clearance: float, *, batch: int = 64, max_tries: int = 100
    ) -> tuple[float, float]:
        """A uniformly random point whose disc of radius ``clearance`` is free.

        Raises:
            RuntimeError: when ``batch * max_tries`` candidates are all occupied.
        """
        hx, hy = 0.5 * self.layout.size_x, 0.5 * self.layout.size_y
        for _ in range(max_tries):
            xs, ys = rng.uniform(-hx, hx, batch), rng.uniform(-hy, hy, batch)
            free = np.flatnonzero(np.asarray(self.distance(xs, ys)) >= clearance)
            if len(free):
                return float(xs[free[0]]), float(ys[free[0]])
        raise RuntimeError(f"no free point with clearance {clearance} m found; lower it")

    def sample_start_goal(
        self,
        rng: np.random.Generator,
        clearance: float,
        *,
        min_distance: float = 0.0,
        max_distance: float = math.inf,
        max_tries: int = 1000,
    ) -> tuple[tuple[float, float], tuple[float, float]]:
        """A free start and a free goal between ``min_distance`` and ``max_distance`` apart.

        Raises:
            RuntimeError: when no such pair is found in ``max_tries`` goal draws.
        """
        start = self.sample_free(rng, clearance)
        for _ in range(max_tries):
            goal = self.sample_free(rng, clearance)
            if min_distance <= math.dist(start, goal) <= max_distance:
                return start, goal
            if rng.random() < 0.05:
                start = self.sample_free(rng, clearance)
        raise RuntimeError(
            f"no start/goal pair {min_distance}-{max_distance} m apart with clearance "
            f"{clearance} m found; relax the distances"
        )

    def remove(self) -> None:
        """Remove the arena's bodies from the world and stop moving its obstacles."""
        self.world.remove_step_callback(self.advance)
        for body in self.body_ids:
            self.world.client.removeBody(body)
        self.wall_ids, self.obstacle_ids, self._moving = [], [], []
