"""Off-road sensing: the roughness score and labels, the sampled world, the camera, the bump."""

from __future__ import annotations

import math

import numpy as np
import pybullet
import pytest

from roughnav.sim.offroad import (
    CLASS_ALBEDO,
    BumpSensor,
    GroundCamera,
    RoughnessLabeler,
    SampledWorld,
    rms_acceleration,
)
from roughnav.sim.robots import CarLike
from roughnav.sim.sensors import DepthCamera
from roughnav.sim.terrain import ClassedTerrain, Heightfield, TerrainClass, raymarch_depth


def test_rms_of_a_known_vertical_vibration_about_gravity():
    rng = np.random.default_rng(0)
    z = rng.choice([-1.0, 1.0], size=40)
    z -= z.mean()
    amplitude = 2.0
    samples = np.stack([rng.normal(0, 3, 40), rng.normal(0, 3, 40), 9.81 + amplitude * z], axis=1)
    want = amplitude * math.sqrt((z**2).mean())
    # the lateral and longitudinal axes (steering, throttle) are left out
    assert rms_acceleration(samples) == pytest.approx(want, rel=1e-9)
    # a constant reading (gravity on a tilted vehicle at rest) is no roughness at all
    assert rms_acceleration(np.tile([1.0, 2.0, 9.6], (20, 1))) == pytest.approx(0.0, abs=1e-12)


def test_rms_refuses_a_window_it_cannot_score():
    with pytest.raises(ValueError, match="samples"):
        rms_acceleration(np.zeros((1, 3)))
    with pytest.raises(ValueError, match="samples"):
        rms_acceleration(np.zeros((5, 2)))


def test_labels_cut_at_the_thresholds_and_a_bump_is_an_obstacle():
    lab = RoughnessLabeler((1.0, 2.0))
    assert [lab.label(x) for x in (0.0, 0.99, 1.0, 1.5, 2.0, 9.0)] == [0, 0, 1, 1, 2, 2]
    assert lab.label(0.1, bumped=True) == TerrainClass.OBSTACLE
    with pytest.raises(ValueError, match="thresholds"):
        RoughnessLabeler((2.0, 1.0))


def test_sampled_world_calls_its_hooks_every_window_and_keeps_time():
    world = SampledWorld(sample_every=4, physics_hz=240.0, substeps=80)
    calls = []
    world.add_sample_hook(lambda: calls.append(world.time))
    world.step()
    assert len(calls) == 20
    assert calls[0] == pytest.approx(4 / 240) and calls[-1] == pytest.approx(80 / 240)
    assert world.time == pytest.approx(world.control_dt)
    world.close()
    with pytest.raises(ValueError, match="multiple"):
        SampledWorld(sample_every=3, physics_hz=240.0, substeps=80)


def _flat_classed(cls: TerrainClass, size: float = 10.0) -> ClassedTerrain:
    hf = Heightfield.flat(size, size, 0.1)
    class_map = np.full(hf.shape, int(cls), dtype=np.int8)
    return ClassedTerrain(hf, class_map, np.zeros(hf.shape, np.float32))


def test_ground_camera_sees_the_class_albedo_below_and_sky_above(world):
    terrain = _flat_classed(TerrainClass.ROUGH)
    terrain.heightfield.add_to(world.client)
    car = CarLike(world)
    car.reset(0.0, 0.0, 0.0)
    depth = DepthCamera(
        width=16, height=12, hfov=math.radians(90), far=8.0, mount=(0.3, 0.0, 0.5), pitch=0.0
    )
    cam = GroundCamera(depth, texture=0.0)
    cam.attach(
        terrain, lambda *a: raymarch_depth(terrain.heightfield, *a), np.random.default_rng(0)
    )
    image = cam.observe(car)
    assert image.shape == (12, 16)
    # level camera: the top half looks above the horizon (sky, 1), the bottom half at flat
    # ground lit from straight above (albedo x 1)
    assert np.all(image[:6] == 1.0)
    assert np.allclose(image[-3:], CLASS_ALBEDO[TerrainClass.ROUGH], atol=1e-5)


def test_the_bump_sensor_fires_in_front_of_a_wall_and_not_in_the_open(world):
    Heightfield.flat(10.0, 10.0, 0.1).add_to(world.client)
    car = CarLike(world)
    car.reset(0.0, 0.0, 0.0)
    bump = BumpSensor()
    assert not bump.bumped(car)
    wall = world.client.createCollisionShape(pybullet.GEOM_BOX, halfExtents=[0.05, 1.0, 0.5])
    world.client.createMultiBody(0, wall, basePosition=[0.55, 0.0, 0.5])
    assert bump.bumped(car)
