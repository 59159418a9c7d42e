"""Pickle and deepcopy re-create every registered env from its public constructor arguments."""

import copy
import functools
import pathlib
import pickle

import gymnasium as gym
import numpy as np
import pytest

import roughnav
from roughnav.envs.object_search import CAMERA_MOUNT, SearchReading
from roughnav.sim.arenas import ArenaSpec, Layout, Obstacle
from roughnav.sim.robots import IcrKinematicModel
from roughnav.sim.sensors import DepthCamera, GeometricDetector, Lidar2D

NON_DEFAULT = {
    "roughnav/FlatLidarNav-v0": {
        "lidar": functools.partial(Lidar2D, n_beams=16, max_range=3.0),
        "layout_seed": 7,
        "start_clearance": 0.3,
    },
    "roughnav/HuskyLidarNav-v0": {
        "arena": ArenaSpec(size_x=8.0, size_y=8.0, n_obstacles=4),
        "distance_scale": 6.0,
    },
    "roughnav/MaplessNav-v0": {"world": "unseen2", "arrive_distance": 0.25, "min_speed": 0.1},
    "roughnav/ObjectSearch-v0": {
        "layout": Layout(6.0, 6.0, obstacles=(Obstacle.box(1.5, 1.5, (0.6, 0.6, 0.5)),)),
        "detector": functools.partial(GeometricDetector, mount=CAMERA_MOUNT, noise_std=0.1),
        "reading": SearchReading("target", "box", True, 0.2, "robotis4"),
    },
    "roughnav/SkidSteerNav-v0": {
        "world": "C",
        "robot": "icr",
        "goal_sigma": (1.0, 2.0),
        "curriculum_episodes": 5,
        "icr_model": IcrKinematicModel(track_width=0.6, chi=0.6),
    },
    "roughnav/RoughTerrainNav-v0": {
        "traversability": 0.75,
        "elevation_cells": 32,
        "depth": functools.partial(DepthCamera, width=32, height=24, far=6.0, pitch=0.2),
        "new_terrain_each_episode": False,
    },
    "roughnav/TerrainA3C-v0": {
        "traversability_range": (0.75, 0.85),
        "elevation_cells": 24,
        "depth": functools.partial(DepthCamera, width=24, height=24, far=6.0),
        "max_steps": 50,
        "forward_speed": 0.4,
    },
    "roughnav/OffRoadNav-v0": {"image_size": (32, 18), "frames": 2, "throttle": 0.4},
}


def flat(obs):
    if isinstance(obs, dict):
        return np.concatenate([np.ravel(obs[k]) for k in sorted(obs)])
    return np.ravel(obs)


def rollout(env, seed=9, steps=5):
    obs, info = env.reset(seed=seed)
    env.action_space.seed(seed)
    out = [(flat(obs), info)]
    for _ in range(steps):
        obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
        out.append((flat(obs), reward, terminated, truncated, info))
    return out


def test_every_registered_env_has_non_default_kwargs_here():
    assert sorted(NON_DEFAULT) == sorted(roughnav.ENV_IDS)


@pytest.mark.parametrize("env_id", roughnav.ENV_IDS)
@pytest.mark.parametrize("how", ["pickle", "deepcopy"])
def test_round_trip_reproduces_the_env_made_with_non_default_kwargs(env_id, how):
    # EzPickle re-makes the env from its constructor arguments (not its episode state: e.g.
    # a curriculum's episode count or a terrain kept across resets), so copy an unused env
    env = gym.make(env_id, **NON_DEFAULT[env_id]).unwrapped
    clone = pickle.loads(pickle.dumps(env)) if how == "pickle" else copy.deepcopy(env)
    assert type(clone) is type(env)
    assert clone.world.client_id != env.world.client_id
    assert clone.observation_space == env.observation_space
    assert clone.action_space == env.action_space
    expected, got = rollout(env), rollout(clone)
    np.testing.assert_equal(got, expected)
    # the non-default arguments made a difference, so the clone really has them
    default = gym.make(env_id).unwrapped
    first = rollout(default, steps=0)[0][0]
    assert first.shape != got[0][0].shape or not np.array_equal(first, got[0][0])
    for e in (env, clone, default):
        e.close()


def test_no_env_writes_ezpickles_private_state():
    sources = pathlib.Path(roughnav.envs.__file__).parent.glob("*.py")
    offenders = [p.name for p in sources if "_ezpickle_" in p.read_text()]
    assert not offenders, offenders
