"""World: physics rate and control period, coexisting clients, close(), render helpers."""

from __future__ import annotations

import multiprocessing

import numpy as np
import pybullet
import pytest

from roughnav.sim.world import World


def _falling_sphere(world: World) -> int:
    c = world.client
    shape = c.createCollisionShape(pybullet.GEOM_SPHERE, radius=0.1)
    return c.createMultiBody(baseMass=1.0, baseCollisionShapeIndex=shape, basePosition=(0, 0, 10))


def _fall_for_one_second(substeps: int) -> tuple[float, float]:
    with World(physics_hz=100.0, substeps=substeps) as world:
        body = _falling_sphere(world)
        for _ in range(100 // substeps):
            world.step()
        return world.time, world.client.getBasePositionAndOrientation(body)[0][2]


def test_control_period_is_substeps_physics_steps() -> None:
    world = World(physics_hz=100.0, substeps=5)
    assert world.physics_dt == pytest.approx(0.01)
    assert world.control_dt == pytest.approx(0.05)
    world.close()
    t1, z1 = _fall_for_one_second(1)
    t5, z5 = _fall_for_one_second(5)
    assert t1 == pytest.approx(1.0)
    assert t5 == pytest.approx(1.0)
    assert z5 == z1
    assert 5.0 < z1 < 5.5  # 10 m - g t^2 / 2 = 5.1 m, less PyBullet's default linear damping


def test_step_callbacks_run_once_per_control_step_with_control_dt() -> None:
    with World(physics_hz=240.0, substeps=24) as world:
        calls: list[float] = []
        world.add_step_callback(calls.append)
        world.step()
        world.step()
        world.remove_step_callback(calls.append)
        world.step()
        assert calls == [pytest.approx(0.1)] * 2


def test_clear_empties_the_world_and_keeps_its_physics() -> None:
    with World(physics_hz=100.0, substeps=5) as world:
        calls: list[float] = []
        world.add_step_callback(calls.append)
        world.add_ground()
        _falling_sphere(world)
        world.clear()
        assert world.client.getNumBodies() == 0
        world.step()
        assert calls == []
        body = _falling_sphere(world)
        for _ in range(20):
            world.step()
        # the same fall as a fresh world's: gravity and the time step survive the clear
        assert world.client.getBasePositionAndOrientation(body)[0][2] == _fall_for_one_second(5)[1]


def test_two_worlds_coexist_and_close_releases_the_client() -> None:
    a, b = World(), World()
    try:
        assert a.client_id != b.client_id
        a.add_ground()
        assert a.client.getNumBodies() == 1
        assert b.client.getNumBodies() == 0
        a.close()
        assert a.closed
        assert not pybullet.getConnectionInfo(physicsClientId=a.client_id)["isConnected"]
        assert pybullet.getConnectionInfo(physicsClientId=b.client_id)["isConnected"]
        a.close()
        b.step()
    finally:
        a.close()
        b.close()


def _child(queue: multiprocessing.Queue) -> None:
    with World(physics_hz=100.0, substeps=10) as world:
        body = _falling_sphere(world)
        world.step()
        queue.put(world.client.getBasePositionAndOrientation(body)[0][2])


def test_world_in_a_subprocess_is_independent_of_the_parent() -> None:
    with World() as parent:
        parent.add_ground()
        context = multiprocessing.get_context("fork")
        queue = context.Queue()
        process = context.Process(target=_child, args=(queue,))
        process.start()
        z = queue.get(timeout=30)
        process.join(timeout=30)
        assert process.exitcode == 0
        assert z < 10.0
        assert parent.client.getNumBodies() == 1


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"render_mode": "window"}, "render_mode"),
        ({"substeps": 0}, "substeps"),
        ({"physics_hz": 0.0}, "physics_hz"),
        ({"solver_iterations": 0}, "solver_iterations"),
    ],
)
def test_bad_arguments_fail_fast_naming_the_parameter(kwargs: dict, name: str) -> None:
    with pytest.raises(ValueError, match=name):
        World(**kwargs)


def _red_box(world: World, x: float, y: float) -> None:
    c = world.client
    half = (0.5, 0.5, 0.5)
    c.createMultiBody(
        baseMass=0.0,
        baseCollisionShapeIndex=c.createCollisionShape(pybullet.GEOM_BOX, halfExtents=half),
        baseVisualShapeIndex=c.createVisualShape(
            pybullet.GEOM_BOX, halfExtents=half, rgbaColor=(1, 0, 0, 1)
        ),
        basePosition=(x, y, 0.5),
    )


def _red_pixels(image: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    r, g, b = (image[:, :, k].astype(int) for k in range(3))
    return np.nonzero((r > 120) & (g < 60) & (b < 60))


def test_top_down_view_has_x_to_the_right_and_y_up() -> None:
    with World() as world:
        world.add_ground()
        _red_box(world, 3.0, 0.0)
        image = world.rgb_top_down(extent=10.0, width=100, height=100)
        assert image.shape == (100, 100, 3)
        assert image.dtype == np.uint8
        rows, cols = _red_pixels(image)
        assert len(cols) > 0
        assert cols.mean() == pytest.approx(80.0, abs=3.0)
        assert rows.mean() == pytest.approx(50.0, abs=3.0)
        _red_box(world, 0.0, 3.0)
        rows, _ = _red_pixels(world.rgb_top_down(extent=10.0, width=100, height=100))
        assert rows.min() < 30


def test_chase_view_looks_along_the_heading() -> None:
    with World() as world:
        world.add_ground()
        _red_box(world, 0.0, 3.0)
        ahead = world.rgb_chase((0.0, 0.0, 0.3), yaw=np.pi / 2, width=64, height=48)
        behind = world.rgb_chase((0.0, 0.0, 0.3), yaw=-np.pi / 2, width=64, height=48)
        assert ahead.shape == (48, 64, 3)
        assert len(_red_pixels(ahead)[0]) > 50
        assert len(_red_pixels(behind)[0]) == 0
