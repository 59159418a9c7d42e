"""Tests of roughnav.sim.terrain against geometry with known answers and against PyBullet."""

from __future__ import annotations

import math
from collections.abc import Iterator

import numpy as np
import pybullet
import pytest
from pybullet_utils.bullet_client import BulletClient
from scipy import ndimage

from roughnav.sim.terrain import (
    DEFAULT_CLASS_SHARES,
    Heightfield,
    TerrainClass,
    TerrainSpec,
    class_shares,
    elevation_map,
    elevation_map_array,
    generate_class_map,
    generate_classed_terrain,
    generate_terrain,
    generate_with_traversability,
    local_roughness,
    nominal_roughness,
    raymarch_depth,
    raymarch_depth_array,
    traversability_map,
    traversable_fraction,
)

SPEC_128 = TerrainSpec(size_x=12.7, size_y=12.7, resolution=0.1)
"""A 128 x 128 terrain: big enough to be rough terrain, small enough for fast tests."""

MAX_SLOPE_DEG = 25.0
MAX_STEP_M = 0.15

LOOK_DOWN = np.column_stack([[0.0, 0.0, -1.0], [0.0, 1.0, 0.0], [1.0, 0.0, 0.0]])
"""Camera axes (forward, left, up as columns): looking straight down, image top towards +x."""


@pytest.fixture
def client() -> Iterator[BulletClient]:
    """A headless PyBullet client, disconnected after the test."""
    c = BulletClient(connection_mode=pybullet.DIRECT)
    yield c
    c.disconnect()


def camera_axes(yaw: float, pitch: float) -> np.ndarray:
    """Camera forward/left/up columns for a heading ``yaw`` and a downward ``pitch`` (rad)."""
    cy, sy, cp, sp = math.cos(yaw), math.sin(yaw), math.cos(pitch), math.sin(pitch)
    forward = np.array([cy * cp, sy * cp, -sp])
    left = np.array([-sy, cy, 0.0])
    return np.column_stack([forward, left, np.cross(forward, left)])


def bump_field(x: float, y: float, height: float = 0.5) -> Heightfield:
    """A level 6 m x 6 m field (0.1 m grid) with one single-sample spike at ``(x, y)``."""
    hf = Heightfield.flat(6.0, 6.0, 0.1)
    heights = hf.heights.copy()
    i = round((x - hf.origin[0]) / hf.resolution)
    j = round((y - hf.origin[1]) / hf.resolution)
    heights[j, i] = height
    return Heightfield(heights, hf.resolution, hf.origin)


# ---------------------------------------------------------------------------------------------
# Spec, generation, heightfield geometry
# ---------------------------------------------------------------------------------------------


def test_spec_rejects_bad_values_naming_the_parameter() -> None:
    with pytest.raises(ValueError, match="resolution"):
        TerrainSpec(resolution=0.0)
    with pytest.raises(ValueError, match="n_hills"):
        TerrainSpec(n_hills=-1)
    with pytest.raises(ValueError, match="relief"):
        TerrainSpec(relief=-0.1)


def test_generation_is_deterministic_and_seed_dependent() -> None:
    a = generate_terrain(SPEC_128, np.random.default_rng(3))
    b = generate_terrain(SPEC_128, np.random.default_rng(3))
    c = generate_terrain(SPEC_128, np.random.default_rng(4))
    assert a.heights.dtype == np.float32
    assert a.shape == (128, 128)
    np.testing.assert_array_equal(a.heights, b.heights)
    assert not np.array_equal(a.heights, c.heights)
    assert not a.heights.flags.writeable
    x_min, x_max, y_min, y_max = a.extent
    assert x_min == pytest.approx(-6.35) and x_max == pytest.approx(6.35)
    assert y_min == pytest.approx(-6.35) and y_max == pytest.approx(6.35)


def test_terrain_has_hills_valleys_and_sharp_rubble() -> None:
    hf = generate_terrain(SPEC_128, np.random.default_rng(0))
    smooth = generate_terrain(
        TerrainSpec(size_x=12.7, size_y=12.7, rubble_density=0.0), np.random.default_rng(0)
    )
    assert hf.heights.max() > 0.3 and hf.heights.min() < -0.3
    # Same draws apart from the rubble, which sits on top of the ground in a few sharp piles.
    rubble = hf.heights - smooth.heights
    assert rubble.min() >= 0.0 and rubble.max() <= SPEC_128.rubble_height + 1e-6
    assert 0.005 < np.mean(rubble > 0.02) < 0.2
    assert np.abs(np.diff(rubble, axis=1)).max() > 0.5 * SPEC_128.rubble_height


def test_height_at_is_bilinear_and_indexed_row_y_column_x() -> None:
    heights = np.arange(12, dtype=np.float32).reshape(3, 4)  # 3 rows (y) x 4 columns (x)
    hf = Heightfield(heights, 0.5, (1.0, 2.0))
    assert hf.height_at(1.0 + 3 * 0.5, 2.0 + 1 * 0.5) == pytest.approx(heights[1, 3])
    assert hf.height_at(1.25, 2.25) == pytest.approx(heights[:2, :2].mean())
    assert hf.height_at(-10.0, -10.0) == pytest.approx(heights[0, 0])  # edge value outside
    xs, ys = np.meshgrid(hf.xs, hf.ys)
    np.testing.assert_allclose(hf.height_at(xs, ys), heights)


def test_normal_and_slope_of_a_plane() -> None:
    hf = Heightfield.flat(4.0, 4.0, 0.1)
    xs, _ = np.meshgrid(hf.xs, hf.ys)
    ramp = Heightfield((0.5 * xs).astype(np.float32), hf.resolution, hf.origin)
    expected = np.array([-0.5, 0.0, 1.0]) / math.sqrt(1.25)
    np.testing.assert_allclose(ramp.normal_at(0.33, -0.7), expected, atol=1e-6)
    assert ramp.slope_at(0.33, -0.7) == pytest.approx(math.atan(0.5))
    np.testing.assert_allclose(hf.normal_at([0.0, 1.0], [0.0, 1.0]), [[0, 0, 1], [0, 0, 1]])


def test_pybullet_body_matches_height_at(client: BulletClient) -> None:
    hf = generate_terrain(SPEC_128, np.random.default_rng(1))
    body = hf.add_to(client)
    rng = np.random.default_rng(0)
    # Grid samples (exact in PyBullet too) and random points on the rubble-free part.
    ij = rng.integers(1, 127, size=(40, 2))
    pts = np.column_stack([hf.xs[ij[:, 1]], hf.ys[ij[:, 0]]])
    free = traversability_map(hf, 20.0, 0.05, 0.3)
    inner = np.argwhere(free[1:-1, 1:-1]) + 1
    pick = inner[rng.choice(len(inner), 40, replace=False)]
    offsets = rng.uniform(0.0, hf.resolution, size=(40, 2))
    pts = np.vstack([pts, np.column_stack([hf.xs[pick[:, 1]], hf.ys[pick[:, 0]]]) + offsets])
    top = np.column_stack([pts, np.full(len(pts), 10.0)])
    bottom = np.column_stack([pts, np.full(len(pts), -10.0)])
    hits = client.rayTestBatch(top.tolist(), bottom.tolist())
    assert all(hit[0] == body for hit in hits)
    z_bullet = np.array([hit[3][2] for hit in hits])
    np.testing.assert_allclose(z_bullet, hf.height_at(pts[:, 0], pts[:, 1]), atol=0.01)


# ---------------------------------------------------------------------------------------------
# Traversability
# ---------------------------------------------------------------------------------------------


def test_traversability_of_flat_ramp_and_step() -> None:
    flat = Heightfield.flat(4.0, 4.0, 0.1)
    assert traversability_map(flat, MAX_SLOPE_DEG, MAX_STEP_M).all()
    xs, _ = np.meshgrid(flat.xs, flat.ys)
    steep = Heightfield((np.tan(np.radians(35.0)) * xs).astype(np.float32), 0.1, flat.origin)
    assert traversable_fraction(steep, MAX_SLOPE_DEG, 10.0) == 0.0
    assert traversable_fraction(steep, 40.0, 10.0) == 1.0
    wall = Heightfield(np.where(xs > 0.05, 0.3, 0.0).astype(np.float32), 0.1, flat.origin)
    blocked = ~traversability_map(wall, 89.0, MAX_STEP_M, robot_footprint_m=0.5)
    # The 0.5 m window (5 samples) straddles the step between x = 0.0 and x = 0.1 for the
    # samples from x = -0.1 to x = 0.2.
    np.testing.assert_array_equal(blocked.any(axis=0), np.abs(flat.xs - 0.05) < 0.151)
    with pytest.raises(ValueError, match="max_slope_deg"):
        traversability_map(flat, 95.0, MAX_STEP_M)


def test_requested_traversability_is_hit_for_20_seeds() -> None:
    for seed in range(20):
        hf = generate_with_traversability(
            SPEC_128, 0.80, np.random.default_rng(seed), MAX_SLOPE_DEG, MAX_STEP_M
        )
        fraction = traversable_fraction(hf, MAX_SLOPE_DEG, MAX_STEP_M)
        assert 0.78 <= fraction <= 0.82, (seed, fraction)


@pytest.mark.parametrize("target", [0.70, 0.90])
def test_traversability_target_across_the_papers_range(target: float) -> None:
    hf = generate_with_traversability(
        SPEC_128, target, np.random.default_rng(7), MAX_SLOPE_DEG, MAX_STEP_M
    )
    assert traversable_fraction(hf, MAX_SLOPE_DEG, MAX_STEP_M) == pytest.approx(target, abs=0.02)


def test_traversability_target_is_validated() -> None:
    with pytest.raises(ValueError, match="target_fraction"):
        generate_with_traversability(SPEC_128, 1.2, np.random.default_rng(0), 25.0, 0.15)


# ---------------------------------------------------------------------------------------------
# Terrain classes
# ---------------------------------------------------------------------------------------------


def test_class_map_has_requested_shares_in_patches() -> None:
    shares = {
        TerrainClass.SMOOTH: 0.4,
        TerrainClass.MEDIUM: 0.3,
        TerrainClass.ROUGH: 0.2,
        TerrainClass.OBSTACLE: 0.1,
    }
    class_map = generate_class_map((100, 120), 0.1, np.random.default_rng(0), shares)
    assert class_map.shape == (100, 120) and class_map.dtype == np.int8
    for c, share in class_shares(class_map).items():
        assert share == pytest.approx(shares[c], abs=1e-3)
    # Patches, not salt and pepper: most neighbours share a class.
    assert np.mean(class_map[:, 1:] == class_map[:, :-1]) > 0.9
    with pytest.raises(ValueError, match="shares"):
        generate_class_map((10, 10), 0.1, np.random.default_rng(0), {TerrainClass.SMOOTH: 1.0})


def test_classed_terrain_roughness_follows_classes() -> None:
    terrain = generate_classed_terrain(SPEC_128, np.random.default_rng(2))
    assert list(DEFAULT_CLASS_SHARES) == list(TerrainClass)
    for c, share in terrain.shares().items():
        assert share == pytest.approx(DEFAULT_CLASS_SHARES[c], abs=1e-3)
    nominal = [nominal_roughness(c) for c in TerrainClass]
    assert nominal == sorted(nominal)
    measured = local_roughness(terrain.heightfield)
    # Compare class interiors, where the blend across borders has faded out.
    per_class = []
    for c in (TerrainClass.SMOOTH, TerrainClass.MEDIUM, TerrainClass.ROUGH):
        interior = np.abs(terrain.roughness - nominal_roughness(c)) < 1e-3
        per_class.append(float(np.median(measured[interior & (terrain.class_map == c)])))
    assert per_class == sorted(per_class)
    assert per_class[2] == pytest.approx(nominal_roughness(TerrainClass.ROUGH), rel=0.35)
    obstacle = terrain.class_map == TerrainClass.OBSTACLE
    free = traversability_map(terrain.heightfield, MAX_SLOPE_DEG, MAX_STEP_M)
    edge = obstacle & ~ndimage.binary_erosion(obstacle, border_value=1)
    assert not free[edge].any()  # no way onto an obstacle
    assert free[obstacle].mean() < 0.05
    j, i = np.argwhere(obstacle)[0]
    hf = terrain.heightfield
    assert terrain.class_at(hf.xs[i], hf.ys[j]) is TerrainClass.OBSTACLE


# ---------------------------------------------------------------------------------------------
# Elevation map
# ---------------------------------------------------------------------------------------------


def test_flat_heightfield_gives_flat_elevation_map() -> None:
    hf = Heightfield.flat(8.0, 8.0, 0.1, height=0.7)
    emap = elevation_map(hf, 0.4, -1.3, 0.8, 4.0, 32)
    assert emap.shape == (32, 32) and emap.dtype == np.float32
    np.testing.assert_allclose(emap, 0.0, atol=1e-6)
    np.testing.assert_allclose(elevation_map(hf, 0.4, -1.3, 0.8, 4.0, 32, z_ref=0.0), 0.7)


def test_bump_lands_in_the_right_cell_when_rotated_90_degrees() -> None:
    hf = bump_field(0.0, 1.0)  # 1 m along world +y
    cells, size = 41, 4.1  # 0.1 m cells, robot at the centre cell (20, 20)
    facing_y = elevation_map(hf, 0.0, 0.0, math.pi / 2, size, cells)
    assert np.unravel_index(np.argmax(facing_y), facing_y.shape) == (10, 20)  # 1 m ahead
    assert facing_y.max() == pytest.approx(0.5, abs=1e-5)
    facing_x = elevation_map(hf, 0.0, 0.0, 0.0, size, cells)
    assert np.unravel_index(np.argmax(facing_x), facing_x.shape) == (20, 10)  # 1 m to the left
    x0, y0 = hf.origin
    np.testing.assert_array_equal(
        elevation_map_array(hf.heights, x0, y0, hf.resolution, 0.0, 0.0, 0.0, size, cells, 0.0),
        facing_x,
    )


# ---------------------------------------------------------------------------------------------
# Ray-marched depth
# ---------------------------------------------------------------------------------------------


def test_depth_looking_down_at_flat_ground_reads_camera_height() -> None:
    hf = Heightfield.flat(10.0, 10.0, 0.1, height=0.25)
    depth = raymarch_depth(hf, np.array([0.3, -0.2, 2.25]), LOOK_DOWN, 32, 24, 60.0, 0.05, 10.0)
    assert depth.shape == (24, 32) and depth.dtype == np.float32
    np.testing.assert_allclose(depth, 2.0, rtol=0.01)  # z-depth is the same for every pixel


def test_depth_looking_horizontally_sees_sky_above_and_ground_below() -> None:
    hf = Heightfield.flat(20.0, 20.0, 0.1)
    cam_height, fov, rows = 0.5, 60.0, 40
    depth = raymarch_depth(
        hf, np.array([0.0, 0.0, cam_height]), np.eye(3), 30, rows, fov, 0.05, 8.0
    )
    assert np.all(depth[: rows // 2] == 8.0)
    # Below the horizon, a pixel's ray descends tan(angle) per metre of depth.
    v = (2.0 * (np.arange(rows // 2, rows) + 0.5) / rows - 1.0) * math.tan(math.radians(fov / 2))
    expected = np.minimum(cam_height / v, 8.0)
    np.testing.assert_allclose(depth[rows // 2 :, 15], expected, rtol=0.01)


def test_depth_catches_a_ray_grazing_a_spike() -> None:
    hf = bump_field(1.0, 0.0)  # along the grid line y = 0 the spike is a tent of half-width 0.1
    pos = np.array([0.013, 0.0, 0.49])
    depth = raymarch_depth(hf, pos, np.eye(3), 1, 1, 1.0, 0.05, 5.0)  # the one ray is +x
    assert depth[0, 0] == pytest.approx(1.0 - 0.002 - 0.013, abs=1e-5)


def test_depth_agrees_with_pybullet_rays(client: BulletClient) -> None:
    hf = generate_terrain(SPEC_128, np.random.default_rng(5))
    hf.add_to(client)
    pos = np.array([-2.0, 0.5, hf.height_at(-2.0, 0.5) + 1.2])
    rot = camera_axes(yaw=0.3, pitch=math.radians(35.0))
    width, height, fov, near, far = 84, 84, 60.0, 0.05, 10.0
    depth = raymarch_depth(hf, pos, rot, width, height, fov, near, far)
    rows, cols = np.meshgrid(np.arange(4, height, 16), np.arange(4, width, 16), indexing="ij")
    tan_v = math.tan(math.radians(fov / 2))
    v = (1.0 - 2.0 * (rows.ravel() + 0.5) / height) * tan_v
    u = (2.0 * (cols.ravel() + 0.5) / width - 1.0) * tan_v
    dirs = rot[:, 0] - np.outer(u, rot[:, 1]) + np.outer(v, rot[:, 2])  # unit forward component
    hits = client.rayTestBatch((pos + near * dirs).tolist(), (pos + far * dirs).tolist())
    bullet = np.array([near + (far - near) * hit[2] if hit[0] >= 0 else far for hit in hits])
    assert np.mean(bullet < far) > 0.75  # the top row looks past `far`; both must say so
    np.testing.assert_allclose(depth[rows.ravel(), cols.ravel()], bullet, atol=0.03)


def test_array_backend_matches_wrapper_and_misses_read_far() -> None:
    hf = generate_terrain(SPEC_128, np.random.default_rng(6))
    pos = np.array([0.0, 0.0, 3.0])
    rot = camera_axes(yaw=1.0, pitch=math.radians(-10.0))  # looking up: only sky
    x0, y0 = hf.origin
    depth = raymarch_depth_array(
        hf.heights, x0, y0, hf.resolution, pos, rot, 16, 12, 40.0, 0.1, 6.0
    )
    assert np.all(depth == 6.0)
    np.testing.assert_array_equal(depth, raymarch_depth(hf, pos, rot, 16, 12, 40.0, 0.1, 6.0))
    with pytest.raises(ValueError, match="far"):
        raymarch_depth(hf, pos, rot, 16, 12, 40.0, 0.1, 0.1)
