"""Timing an env's ``step()`` and the PyBullet primitives one step cannot avoid.

:func:`time_env_steps` is what ``make bench`` (:mod:`roughnav.bench`) reports per env, and what
a paper's analysis uses to compare physics rates; :func:`floor_calls` names each primitive of a
step (physics substeps, the lidar's ``rayTestBatch``, the detector's ray test, the depth frame,
the elevation-map read) as a no-argument callable timed alone on the same scene.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import Any

import gymnasium as gym
import numpy as np
import pybullet

from roughnav.envs import register_envs
from roughnav.sim.robots import RAY_MASK
from roughnav.sim.terrain import elevation_map


def _make(env_id: str, **env_kwargs: Any) -> Any:
    register_envs()
    return gym.make(env_id, **env_kwargs).unwrapped


def time_env_steps(
    env_id: str, steps: int, seed: int = 0, floor: bool = True, **env_kwargs: Any
) -> dict[str, Any]:
    """Steps/s of ``step()`` alone, the mean reset time, and (with ``floor``) the time of each
    primitive call, made once after every step on the state the step left. ``env_kwargs`` go
    to ``gym.make`` (a world, a robot, a physics rate).

    Seeded random actions; the clock covers ``step()`` only, so resets (a new arena or a new
    terrain) are reported apart. Timing the primitives along the same trajectory keeps env and
    floor comparable: a depth frame costs more looking at a hillside than at the sky.
    """
    env = _make(env_id, **env_kwargs)
    env.action_space.seed(seed)
    t = time.perf_counter()
    env.reset(seed=seed)
    reset_time, resets = time.perf_counter() - t, 1
    calls = floor_calls(env) if floor else {}
    prim_time = dict.fromkeys(calls, 0.0)
    actions = [env.action_space.sample() for _ in range(steps)]
    step_time = 0.0
    for action in actions:
        t = time.perf_counter()
        _, _, terminated, truncated, _ = env.step(action)
        step_time += time.perf_counter() - t
        for name, call in calls.items():
            t = time.perf_counter()
            call()
            prim_time[name] += time.perf_counter() - t
        if terminated or truncated:
            t = time.perf_counter()
            env.reset()
            reset_time += time.perf_counter() - t
            resets += 1
            calls = floor_calls(env) if floor else {}
    env.close()
    return {
        "steps_per_s": steps / step_time,
        "reset_ms": 1000.0 * reset_time / resets,
        "floor_us": {name: 1e6 * total / steps for name, total in prim_time.items()},
    }


def floor_calls(env: Any) -> dict[str, Callable[[], object]]:
    """The primitive calls one step of ``env`` makes, each as a no-argument callable."""
    world, robot = env.world, env.robot
    cid = world.client_id
    substeps = world.substeps

    def physics() -> None:
        for _ in range(substeps):
            pybullet.stepSimulation(physicsClientId=cid)

    calls: dict[str, Callable[[], object]] = {"physics": physics}
    lidar = getattr(env, "lidar", None)
    if lidar is not None:
        starts, ends = lidar.ray_table(robot)

        def rays() -> object:
            return pybullet.rayTestBatch(
                starts, ends, parentObjectUniqueId=robot.body_id, parentLinkIndex=-1,
                numThreads=1, collisionFilterMask=RAY_MASK, physicsClientId=cid,
            )  # fmt: skip

        calls["lidar_rays"] = rays
    detector, target = getattr(env, "detector", None), getattr(env, "target_id", None)
    if detector is not None and target is not None:  # one ray test towards the object

        def detect() -> object:
            return detector.detect(robot, target)

        calls["detector"] = detect
    camera = getattr(env, "camera", None)
    camera = getattr(camera, "depth", camera)  # a GroundCamera shades its DepthCamera's rays
    if camera is not None and camera.raymarch is not None:
        vfov = float(np.degrees(camera.vfov))

        def frame() -> object:
            eye, axes = camera.pose(robot)
            return camera.raymarch(
                eye, axes, camera.width, camera.height, vfov, camera.near, camera.far
            )

        calls["depth_frame"] = frame
    heightfield = getattr(env, "heightfield", None)
    if heightfield is not None:

        def elevation() -> object:
            s = robot.state()
            return elevation_map(
                heightfield, s.x, s.y, s.yaw, env.elevation_size_m, env.elevation_cells
            )

        calls["elevation_map"] = elevation
    return calls
