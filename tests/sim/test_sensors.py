"""Sensors against geometry with known answers."""

from __future__ import annotations

import math

import numpy as np
import pybullet
import pytest

from roughnav.sim.robots import DiffDrive, Husky
from roughnav.sim.sensors import (
    DepthCamera,
    GeometricDetector,
    Imu,
    Lidar2D,
    ObjectDetector,
    Orientation,
    RgbCamera,
    sector_min,
    wrap_angle,
)
from roughnav.sim.world import World


def _box(
    world: World,
    center: tuple[float, float, float],
    half: tuple[float, float, float],
    rgba: tuple[float, float, float, float] = (0.8, 0.1, 0.1, 1.0),
) -> int:
    c = world.client
    return c.createMultiBody(
        baseMass=0.0,
        baseCollisionShapeIndex=c.createCollisionShape(pybullet.GEOM_BOX, halfExtents=half),
        baseVisualShapeIndex=c.createVisualShape(
            pybullet.GEOM_BOX, halfExtents=half, rgbaColor=rgba
        ),
        basePosition=center,
    )


def _wall_at_x(world: World, x: float) -> int:
    """A wall 10 m wide and 2 m high whose near face is the plane x = ``x``."""
    return _box(world, (x + 0.05, 0.0, 1.0), (0.05, 5.0, 1.0))


def test_lidar_beam_angles_for_full_circle_and_partial_fov() -> None:
    assert Lidar2D(n_beams=4).angles == pytest.approx([-math.pi, -math.pi / 2, 0.0, math.pi / 2])
    front = Lidar2D(n_beams=3, fov=math.pi)
    assert front.angles == pytest.approx([-math.pi / 2, 0.0, math.pi / 2])
    assert front.shape == (3,)
    assert front.low.tolist() == [pytest.approx(0.12)] * 3
    assert front.high.tolist() == [3.5] * 3


def test_lidar_reads_a_wall_at_two_metres_and_max_range_elsewhere(world: World) -> None:
    _wall_at_x(world, 2.0)
    robot = DiffDrive(world)
    robot.reset(0.0, 0.0, 0.0)
    lidar = Lidar2D(n_beams=24, max_range=5.0)
    ranges = lidar.observe(robot)
    assert ranges.dtype == np.float32
    assert ranges[12] == pytest.approx(2.0, abs=1e-3)
    assert ranges[13] == pytest.approx(2.0 / math.cos(math.pi / 12), abs=1e-3)
    assert ranges[:6].tolist() == [5.0] * 6


def test_lidar_noise_is_seeded_and_small(world: World) -> None:
    _wall_at_x(world, 2.0)
    robot = DiffDrive(world)
    robot.reset(0.0, 0.0, 0.0)
    scans = [
        Lidar2D(noise_std=0.01, max_range=5.0, rng=np.random.default_rng(9)).observe(robot)
        for _ in range(2)
    ]
    assert np.array_equal(scans[0], scans[1])
    assert scans[0][12] == pytest.approx(2.0, abs=0.05)
    assert scans[0][12] != pytest.approx(2.0, abs=1e-6)
    assert scans[0][0] == 5.0
    with pytest.raises(RuntimeError, match="rng"):
        Lidar2D(noise_std=0.01).observe(robot)


def test_lidar_turns_with_the_robot_and_clips_to_min_range(world: World) -> None:
    _box(world, (0.0, 1.55, 0.5), (5.0, 0.05, 0.5))
    robot = DiffDrive(world)
    robot.reset(0.0, 0.0, math.pi / 2)
    lidar = Lidar2D(n_beams=4, min_range=0.12, max_range=3.0)
    assert lidar.observe(robot)[2] == pytest.approx(1.5, abs=1e-3)
    robot.reset(0.0, 1.45, math.pi / 2)
    assert lidar.observe(robot)[2] == pytest.approx(0.12)


def test_lidar_does_not_see_its_own_robot(world: World) -> None:
    robot = DiffDrive(world)
    robot.reset(0.0, 0.0, 0.0)
    ahead = Lidar2D(n_beams=4, max_range=3.0, x_offset=robot.radius + 0.05, height=0.1)
    backward = ahead.observe(robot)[0]
    assert backward == 3.0
    other = DiffDrive(world)
    other.reset(-1.0, 0.0, 0.0)
    assert ahead.observe(robot)[0] == 3.0


def test_sector_min_reduces_by_minimum() -> None:
    scan = np.array([5.0, 1.0, 4.0, 3.0, 2.0, 6.0, 7.0, 0.5])
    assert sector_min(scan, 4).tolist() == [1.0, 3.0, 2.0, 0.5]
    assert sector_min(np.arange(360.0), 20).tolist() == list(np.arange(0.0, 360.0, 18.0))
    with pytest.raises(ValueError, match="n_sectors"):
        sector_min(scan, 9)


def test_depth_camera_reads_a_wall_at_a_known_distance(world: World) -> None:
    _wall_at_x(world, 3.0)
    robot = DiffDrive(world)
    robot.reset(0.0, 0.0, 0.0)
    camera = DepthCamera(width=84, height=84, mount=(0.0, 0.0, 0.4), far=10.0)
    depth = camera.observe(robot)
    assert depth.shape == (84, 84)
    assert depth.dtype == np.float32
    assert depth[42] == pytest.approx(np.full(84, 3.0), rel=0.02)
    assert depth[0].min() == pytest.approx(10.0)
    assert depth[-1].max() < 3.0
    behind = {"mount": (-0.3, 0.0, 0.1), "width": 16, "height": 16}
    assert DepthCamera(**behind).observe(robot)[4, 8] == pytest.approx(3.3, rel=0.02)
    own_body = DepthCamera(**behind, hide_robot=False).observe(robot)[4, 8]
    assert own_body == pytest.approx(0.3 - robot.radius, abs=0.02)


def test_depth_camera_passes_its_pose_to_a_raymarch_backend(world: World) -> None:
    calls: list[tuple] = []

    def backend(
        pos: np.ndarray,
        rot: np.ndarray,
        width: int,
        height: int,
        fov_deg: float,
        near: float,
        far: float,
    ) -> np.ndarray:
        calls.append((pos, rot, width, height, fov_deg, near, far))
        return np.full((height, width), 100.0)

    robot = DiffDrive(world)
    robot.reset(1.0, 2.0, math.pi / 2)
    camera = DepthCamera(
        width=8, height=4, hfov=math.radians(90.0), mount=(0.1, 0.0, 0.5), raymarch=backend
    )
    depth = camera.observe(robot)
    assert depth.shape == (4, 8)
    assert np.all(depth == camera.far)
    pos, rot, width, height, fov_deg, near, far = calls[0]
    assert pos == pytest.approx((1.0, 2.1, 0.5))
    assert rot[:, 0] == pytest.approx((0.0, 1.0, 0.0), abs=1e-9)
    assert rot[:, 1] == pytest.approx((-1.0, 0.0, 0.0), abs=1e-9)
    assert (width, height) == (8, 4)
    assert fov_deg == pytest.approx(math.degrees(2.0 * math.atan(0.5)))
    assert (near, far) == (camera.near, camera.far)


def test_rgb_camera_sees_a_red_wall(world: World) -> None:
    _wall_at_x(world, 2.0)
    robot = DiffDrive(world)
    robot.reset(0.0, 0.0, 0.0)
    image = RgbCamera(width=32, height=24).observe(robot)
    assert image.shape == (24, 32, 3)
    assert image.dtype == np.uint8
    r, g, b = (int(v) for v in image[12, 16])
    assert r > 2 * max(g, b)


def test_orientation_heading_to_goal_known_cases(world: World) -> None:
    robot = DiffDrive(world)
    sensor = Orientation()
    robot.reset(0.0, 0.0, 0.0)
    assert sensor.observe(robot, (0.0, 1.0)) == pytest.approx([0.0, 0.0, math.pi / 2])
    assert sensor.observe(robot, (-1.0, 0.0))[2] == pytest.approx(math.pi)
    robot.reset(0.0, 0.0, math.pi / 2)
    assert sensor.observe(robot, (1.0, 0.0))[2] == pytest.approx(-math.pi / 2)
    assert sensor.shape == (3,)


def test_wrap_angle_to_half_open_interval() -> None:
    assert wrap_angle(-math.pi) == pytest.approx(math.pi)
    assert wrap_angle(3.0 * math.pi) == pytest.approx(math.pi)
    assert wrap_angle(0.1 - 2.0 * math.pi) == pytest.approx(0.1)
    assert wrap_angle(-0.1) == pytest.approx(-0.1)


def test_imu_reads_plus_g_at_rest_and_holds_between_samples(world: World) -> None:
    robot = DiffDrive(world, v_max=0.5)
    robot.reset(0.0, 0.0, 0.0)
    imu = Imu(rate_hz=5.0)
    assert imu.observe(robot) == pytest.approx([0.0, 0.0, 9.81])
    robot.apply(0.2, 0.0)
    world.step()
    assert imu.observe(robot) == pytest.approx([0.0, 0.0, 9.81])
    world.step()
    assert imu.observe(robot) == pytest.approx([1.0, 0.0, 9.81])
    world.step()
    assert imu.observe(robot) == pytest.approx([1.0, 0.0, 9.81])
    world.step()
    assert imu.observe(robot) == pytest.approx([0.0, 0.0, 9.81])


def test_imu_on_a_settled_husky_reads_gravity(world: World) -> None:
    husky = Husky(world)
    husky.reset(0.0, 0.0, 0.0)
    imu = Imu(rate_hz=10.0)
    for _ in range(10):
        world.step()
        reading = imu.observe(husky)
    assert reading == pytest.approx([0.0, 0.0, 9.81], abs=0.2)


def test_detector_confidence_in_front_zero_behind_a_wall_or_outside_fov(world: World) -> None:
    target = _box(world, (2.0, 0.0, 0.3), (0.1, 0.1, 0.1))
    robot = DiffDrive(world)
    robot.reset(0.0, 0.0, 0.0)
    detector = GeometricDetector(mount=(0.0, 0.0, 0.3))
    assert isinstance(detector, ObjectDetector)
    seen = detector.detect(robot, target)
    assert seen.confidence == pytest.approx(1.0 - (1.5 / 4.5) ** 2)
    assert seen.position == pytest.approx((2.0, 0.0, 0.3 - robot.base_height))
    robot.reset(0.0, 0.0, math.radians(50.0))
    assert detector.detect(robot, target).confidence == 0.0
    robot.reset(0.0, 0.0, math.radians(40.0))
    off_axis = detector.detect(robot, target).confidence
    assert 0.0 < off_axis < seen.confidence
    robot.reset(0.0, 0.0, 0.0)
    _box(world, (1.0, 0.0, 0.5), (0.05, 1.0, 0.5))
    hidden = detector.detect(robot, target)
    assert (hidden.confidence, hidden.position) == (0.0, None)


def test_detector_range_limits(world: World) -> None:
    target = _box(world, (6.0, 0.0, 0.3), (0.1, 0.1, 0.1))
    robot = DiffDrive(world)
    robot.reset(0.0, 0.0, 0.0)
    detector = GeometricDetector(mount=(0.0, 0.0, 0.3))
    assert detector.detect(robot, target).confidence == 0.0
    robot.reset(5.7, 0.0, 0.0)
    assert detector.detect(robot, target).confidence == 0.0
    robot.reset(3.0, 0.0, 0.0)
    assert detector.detect(robot, target).confidence > 0.0
