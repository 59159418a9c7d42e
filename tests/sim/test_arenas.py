"""Arenas: footprint geometry, seeded generation, clearance, sampling, moving obstacles."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from roughnav.sim.arenas import (
    Arena,
    ArenaSpec,
    Layout,
    MovingObstacle,
    MovingSpec,
    Obstacle,
    generate_layout,
    named_layout,
)
from roughnav.sim.world import World


def test_signed_distance_to_each_shape_and_the_arena_edge() -> None:
    layout = Layout(
        8.0,
        8.0,
        (
            Obstacle.box(0.0, 0.0, (1.0, 1.0, 0.5)),
            Obstacle.box(-2.0, 2.0, (1.0, 1.0, 0.5), yaw=math.pi / 4),
            Obstacle.cylinder(2.0, 2.0, radius=0.3),
            Obstacle.sphere(2.0, -2.0, radius=0.4),
        ),
    )
    assert layout.distance(1.5, 0.0) == pytest.approx(1.0)
    assert layout.distance(0.0, 0.0) == pytest.approx(-0.5)
    assert layout.distance(-1.0, 2.0) == pytest.approx(1.0 - math.sqrt(0.5))
    assert layout.distance(2.0, 2.8) == pytest.approx(0.5)
    assert layout.distance(2.0, -2.9) == pytest.approx(0.5)
    assert layout.distance(3.8, 0.0) == pytest.approx(0.2)
    assert layout.distance(4.5, 0.0) == pytest.approx(-0.5)
    assert layout.distance(np.array([1.5, 3.8]), np.array([0.0, 0.0])) == pytest.approx([1.0, 0.2])
    assert layout.is_free(1.5, 0.0, radius=0.9)
    assert not layout.is_free(1.5, 0.0, radius=1.1)


def test_generation_is_deterministic_per_seed() -> None:
    spec = ArenaSpec(size_x=10.0, size_y=8.0, n_obstacles=10, moving=(MovingSpec(),))
    a = generate_layout(spec, np.random.default_rng(7))
    b = generate_layout(spec, np.random.default_rng(7))
    c = generate_layout(spec, np.random.default_rng(8))
    assert a == b
    assert a != c
    assert len(a.obstacles) == 10
    assert {o.shape for o in a.obstacles} <= {"box", "cylinder", "sphere"}


def _outline(o: Obstacle, n: int = 200) -> tuple[np.ndarray, np.ndarray]:
    """Points on the boundary of an obstacle's footprint."""
    t = np.linspace(0.0, 2.0 * np.pi, n, endpoint=False)
    if o.shape != "box":
        return o.x + o.half_x * np.cos(t), o.y + o.half_x * np.sin(t)
    c, s = np.cos(t), np.sin(t)
    scale = 1.0 / np.maximum(np.abs(c) / o.half_x, np.abs(s) / o.half_y)
    lx, ly = scale * c, scale * s
    cy, sy = math.cos(o.yaw), math.sin(o.yaw)
    return o.x + cy * lx - sy * ly, o.y + sy * lx + cy * ly


def test_obstacles_keep_the_minimum_clearance_from_each_other_and_the_walls() -> None:
    spec = ArenaSpec(size_x=8.0, size_y=8.0, n_obstacles=10, min_clearance=0.6)
    for seed in range(3):
        layout = generate_layout(spec, np.random.default_rng(seed))
        for i, obstacle in enumerate(layout.obstacles):
            others = Layout(8.0, 8.0, layout.obstacles[:i] + layout.obstacles[i + 1 :])
            gaps = others.distance(*_outline(obstacle))
            assert gaps.min() >= 0.6 - 1e-9


def test_density_sets_the_obstacle_count() -> None:
    spec = ArenaSpec(size_x=10.0, size_y=10.0, density=0.05, min_clearance=0.3)
    assert len(generate_layout(spec, np.random.default_rng(0)).obstacles) == 5


def test_narrow_passage_leaves_exactly_one_gap_of_the_requested_width() -> None:
    spec = ArenaSpec(size_x=6.0, size_y=6.0, n_obstacles=0, n_passages=1, passage_width=0.8)
    layout = generate_layout(spec, np.random.default_rng(1))
    ys = np.linspace(-3.0, 3.0, 6001)
    free = np.asarray(layout.distance(np.zeros_like(ys), ys)) > 0.0
    assert free.sum() * 0.001 == pytest.approx(0.8, abs=0.01)
    assert np.count_nonzero(np.diff(free.astype(int)) == 1) == 1


def test_impossible_spec_fails_with_a_message() -> None:
    spec = ArenaSpec(size_x=3.0, size_y=3.0, n_obstacles=50, max_tries=50)
    with pytest.raises(RuntimeError, match="could not place"):
        generate_layout(spec, np.random.default_rng(0))


@pytest.mark.parametrize(
    ("change", "name"),
    [
        ({"shapes": ("cone",)}, "shapes"),
        ({"size_range": (1.0, 0.5)}, "size_range"),
        ({"n_obstacles": -1}, "n_obstacles"),
    ],
)
def test_bad_spec_fails_fast_naming_the_field(change: dict, name: str) -> None:
    with pytest.raises(ValueError, match=name):
        dataclasses.replace(ArenaSpec(), **change)


def test_sampled_starts_and_goals_are_free_and_apart(world: World) -> None:
    spec = ArenaSpec(size_x=6.0, size_y=6.0, n_obstacles=8, moving=(MovingSpec(),))
    arena = Arena(world, generate_layout(spec, np.random.default_rng(2)))
    rng = np.random.default_rng(5)
    for _ in range(30):
        start, goal = arena.sample_start_goal(rng, 0.3, min_distance=2.0, max_distance=4.0)
        assert arena.is_free(*start, radius=0.3)
        assert arena.is_free(*goal, radius=0.3)
        assert 2.0 <= math.dist(start, goal) <= 4.0


def test_moving_obstacle_moves_at_its_speed_and_ping_pongs(world: World) -> None:
    mover = MovingObstacle(Obstacle.cylinder(0.0, 0.0, 0.2), ((-1.0, 0.0), (1.0, 0.0)), 0.5)
    arena = Arena(world, Layout(6.0, 6.0, moving=(mover,)))
    for _ in range(10):
        world.step()
    assert arena.moving_positions()[0] == pytest.approx((-0.5, 0.0))
    pos = world.client.getBasePositionAndOrientation(arena.moving_ids[0])[0]
    assert pos[:2] == pytest.approx((-0.5, 0.0))
    assert arena.distance(-0.5, 1.0) == pytest.approx(0.8)
    for _ in range(50):
        world.step()
    assert arena.moving_positions()[0] == pytest.approx((0.0, 0.0))
    arena.reset()
    assert arena.moving_positions()[0] == pytest.approx((-1.0, 0.0))


def test_nearest_kind_names_the_wall_a_static_or_a_moving_obstacle(world: World) -> None:
    from roughnav.envs.object_search import nearest_kind

    mover = MovingObstacle(Obstacle.cylinder(0.0, 0.0, 0.2), ((-1.0, 1.0), (1.0, 1.0)), 0.5)
    layout = Layout(6.0, 6.0, (Obstacle.box(1.5, -1.5, (1.0, 1.0, 0.5)),), moving=(mover,))
    arena = Arena(world, layout)
    assert nearest_kind(arena, 2.9, 0.0) == "wall"  # 0.1 m from the edge
    assert nearest_kind(arena, 1.5, -0.8) == "static"  # 0.2 m above the box, 1.5 m from an edge
    assert nearest_kind(arena, -1.0, 1.3) == "moving"  # 0.1 m from the cylinder at (-1, 1)
    assert nearest_kind(arena, -2.95, -2.0) == "wall"
    for _ in range(20):  # 2 s at 0.5 m/s: the cylinder now stands at (0, 1)
        world.step()
    assert nearest_kind(arena, -2.0, 1.3) == "wall"  # 1.0 m from the edge, 1.82 m from it
    assert nearest_kind(arena, 0.0, 1.3) == "moving"


def test_loop_path_goes_round_and_closes() -> None:
    square = ((0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0))
    mover = MovingObstacle(Obstacle.sphere(0.0, 0.0, 0.1), square, 1.0, mode="loop")
    assert mover.length == pytest.approx(4.0)
    assert mover.position(1.5) == pytest.approx((1.0, 0.5))
    assert mover.position(3.5) == pytest.approx((0.0, 0.5))
    assert mover.position(4.25) == pytest.approx((0.25, 0.0))


def test_generated_moving_paths_keep_clear_of_static_obstacles() -> None:
    spec = ArenaSpec(n_obstacles=6, min_clearance=0.4, moving=(MovingSpec(size=0.4),) * 2)
    layout = generate_layout(spec, np.random.default_rng(4))
    static = dataclasses.replace(layout, moving=())
    for mover in layout.moving:
        for t in np.linspace(0.0, 2.0 * mover.length / mover.speed, 200):
            assert static.distance(*mover.position(t)) >= 0.2 + 0.4 - 1e-6


def test_occupancy_grid_marks_obstacles_and_inflates() -> None:
    layout = Layout(4.0, 4.0, (Obstacle.box(1.0, 1.0, (0.5, 0.5, 0.5)),))
    grid = layout.occupancy_grid(resolution=0.1)
    assert grid.occupied.shape == (40, 40)
    col, row = int((1.0 + 2.0) / 0.1), int((1.0 + 2.0) / 0.1)
    assert grid.occupied[row, col]
    assert not grid.occupied[5, 35]
    inflated = layout.occupancy_grid(resolution=0.1, inflation=0.3)
    assert inflated.occupied.sum() > grid.occupied.sum()
    assert inflated.occupied[0].all()


def test_named_four_corner_layout_builds_walls_and_four_cubes(world: World) -> None:
    layout = named_layout("four_corners_4x4")
    assert (layout.size_x, layout.size_y) == (4.0, 4.0)
    assert sorted((o.x, o.y) for o in layout.obstacles) == [(-1, -1), (-1, 1), (1, -1), (1, 1)]
    before = world.client.getNumBodies()
    arena = Arena(world, layout)
    assert len(arena.wall_ids) == 4
    assert world.client.getNumBodies() == before + 8
    arena.remove()
    assert world.client.getNumBodies() == before
    with pytest.raises(ValueError, match="empty_4x4"):
        named_layout("five_corners")


def test_a_cylinder_meets_rays_and_robots_on_its_surface_from_ground_to_top(world: World) -> None:
    """A cylinder collides as a capsule whose straight part is the cylinder: a ray at any
    height from the ground to the top stops on the cylinder's surface, and the caps are out
    of the way (below the ground, above the top)."""
    arena = Arena(world, Layout(6.0, 6.0, (Obstacle.cylinder(1.0, 0.0, radius=0.3, height=0.8),)))
    body = arena.obstacle_ids[0]
    c = world.client
    heights = (0.01, 0.2, 0.4, 0.79)
    hits = c.rayTestBatch([(-2.0, 0.0, z) for z in heights], [(4.0, 0.0, z) for z in heights])
    for z, hit in zip(heights, hits, strict=True):
        assert hit[0] == body
        assert hit[3][0] == pytest.approx(0.7, abs=1e-4)  # 1.0 - radius
        assert hit[3][2] == pytest.approx(z)
    # off the axis the ray meets the round side: x = 1 - sqrt(r^2 - y^2)
    hit = c.rayTest((-2.0, 0.2, 0.4), (4.0, 0.2, 0.4))[0]
    assert hit[3][0] == pytest.approx(1.0 - math.sqrt(0.3**2 - 0.2**2), abs=1e-4)
    (lo, hi) = c.getAABB(body)
    assert lo[2] <= 0.0 and hi[2] >= 0.8  # the caps below the ground and above the top
