"""The off-road env: gymnasium's checker, determinism, its rewards and labels, waypoints."""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

from roughnav.envs.offroad import (
    ENV_ID,
    STALL_M,
    STALL_STEPS,
    START_CLEARANCE,
    WAYPOINT_MARGIN,
    OffRoadNavEnv,
    SteeringOnly,
)
from roughnav.sim.terrain import TerrainClass


@pytest.fixture(scope="module")
def env():
    e = OffRoadNavEnv(image_size=(64, 36), physics_hz=120.0)
    yield e
    e.close()


def test_the_env_passes_gymnasiums_checker():
    e = OffRoadNavEnv(physics_hz=120.0)
    check_env(e, skip_render_check=True)
    e.close()


def test_it_is_registered_when_its_module_is_imported():
    e = gym.make(ENV_ID, physics_hz=120.0)
    assert e.spec.max_episode_steps == 300
    assert isinstance(e.unwrapped, OffRoadNavEnv)
    e.close()


def test_same_seed_same_rollout(env):
    def rollout():
        obs, _ = env.reset(seed=11)
        out = [obs["image"].copy()]
        for k in range(6):
            obs, r, *_, info = env.step([math.sin(k)])
            out.append((r, info["rms"], info["x"], info["y"]))
        return out

    a, b = rollout(), rollout()
    assert np.array_equal(a[0], b[0]) and a[1:] == b[1:]


def test_reward_terms_sum_and_follow_the_measured_class(env):
    env.reset(seed=3)
    for _ in range(8):
        _, reward, terminated, _, info = env.step([0.0])
        assert reward == pytest.approx(info["reward_terrain"] + info["reward_waypoint"])
        assert info["reward_terrain"] == -info["label"]
        assert 0 <= info["label"] <= 3 and 0 <= info["true_class"] <= 3
        assert info["label"] == 3 or not info["collision"]
        if terminated:
            break


def test_a_buggy_that_cannot_move_stalls_as_an_obstacle_after_the_stall_steps(env):
    env.reset(seed=3)
    robot = env.robot
    # a base of mass 0 is static in PyBullet: the buggy stays where it was put, its IMU
    # reads zero
    robot.world.client.changeDynamics(robot.body_id, -1, mass=0.0)
    start = robot.state()
    for k in range(1, STALL_STEPS + 1):
        _, reward, terminated, _, info = env.step([0.0])
        assert terminated == (k == STALL_STEPS) and info["stuck"] == (k == STALL_STEPS)
    assert math.hypot(info["x"] - start.x, info["y"] - start.y) < STALL_M
    assert info["label"] == 3 and reward == -3.0 and not info["collision"]


@pytest.mark.parametrize("seed", [3, 950_002])  # 950,002 starts at rest in a rough patch
def test_a_driving_buggy_does_not_stall(env, seed):
    env.reset(seed=seed)
    for _ in range(3 * STALL_STEPS):
        *_, terminated, _, info = env.step([0.0])
        assert not info["stuck"]
        if terminated:
            break


def test_the_frame_stack_shifts_newest_last(env):
    obs, _ = env.reset(seed=5)
    assert all(np.array_equal(obs["image"][0], f) for f in obs["image"])  # first frame repeated
    nxt, *_ = env.step([1.0])
    assert np.array_equal(nxt["image"][-2], obs["image"][-1])
    assert obs["image"].shape == (4, 36, 64) and obs["image"].dtype == np.float32


def test_the_goal_is_seen_in_the_body_frame_and_clipped(env):
    env.reset(seed=7)
    state = env.robot.state()
    ahead = (state.x + 1.5 * math.cos(state.yaw), state.y + 1.5 * math.sin(state.yaw))
    env.goal = ahead
    assert env.goal_vector(state) == pytest.approx([0.5, 0.0], abs=1e-5)  # 1.5 m / 3 m
    left = (state.x - 9.0 * math.sin(state.yaw), state.y + 9.0 * math.cos(state.yaw))
    env.goal = left
    assert env.goal_vector(state) == pytest.approx([0.0, 1.0], abs=1e-5)  # clipped to length 1


def test_waypoints_are_drawn_inside_the_terrain_off_obstacles(env):
    env.reset(seed=9)
    rng = np.random.default_rng(0)
    inner = 0.5 * env.size_m - WAYPOINT_MARGIN
    for _ in range(200):
        gx, gy = env._sample_goal(rng, 0.0, 0.0)
        assert max(abs(gx), abs(gy)) < inner + 1e-9
        assert env.terrain.class_at(gx, gy) != 3


def test_starts_are_clear_of_obstacles_and_as_far_inside_the_edge_as_waypoints(env):
    for seed in range(6):
        env.reset(seed=seed)
        s, terrain = env.robot.state(), env.terrain
        assert max(abs(s.x), abs(s.y)) < 0.5 * env.size_m - WAYPOINT_MARGIN
        obstacles = terrain.class_map == TerrainClass.OBSTACLE
        jj, ii = np.nonzero(obstacles)
        hf = terrain.heightfield
        nearest = np.hypot(hf.xs[ii] - s.x, hf.ys[jj] - s.y).min()
        assert nearest >= START_CLEARANCE - 0.11  # the start is a cell centre; 0.1 m cells


def test_steering_only_holds_the_throttle_and_clips():
    m = SteeringOnly(0.5)
    assert m.command([2.0]).tolist() == [0.5, 1.0]
    assert m.normalise([-0.3]).tolist() == pytest.approx([-0.3])
    with pytest.raises(ValueError, match="throttle"):
        SteeringOnly(0.0)


def test_bad_arguments_are_refused():
    with pytest.raises(ValueError, match="physics_hz"):
        OffRoadNavEnv(physics_hz=100.0)
    with pytest.raises(ValueError, match="size_m"):
        OffRoadNavEnv(size_m=4.0)


def test_the_bench_floor_times_the_physics_and_the_cameras_ray_march():
    from roughnav.envs.timing import floor_calls

    env = gym.make("roughnav/OffRoadNav-v0", image_size=(32, 18)).unwrapped
    env.reset(seed=4)
    calls = floor_calls(env)
    assert sorted(calls) == ["depth_frame", "physics"]
    depth = calls["depth_frame"]()
    assert depth.shape == (18, 32) and np.all((depth > 0) & (depth <= env.camera.depth.far))
    env.close()
