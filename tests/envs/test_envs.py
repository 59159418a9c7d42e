"""Every registered env: checkers, determinism, spaces, reward terms, pickling, headless runs."""

import math
import pickle
import subprocess
import sys
import warnings

import gymnasium as gym
import numpy as np
import psutil
import pybullet
import pytest
from gymnasium.utils.env_checker import check_env as gym_check_env
from stable_baselines3.common.env_checker import check_env as sb3_check_env

import roughnav
from roughnav.envs.base import GoalTask
from roughnav.envs.flat import FlatNavEnv
from roughnav.envs.rewards import ProgressReward, StepContext
from roughnav.sim.arenas import ArenaSpec

ENV_IDS = roughnav.ENV_IDS

# Warnings the checkers may raise that are understood and accepted, with the reason.
ALLOWED_WARNINGS = (
    # The rough-terrain depth image and elevation map are metric float32 arrays normalised to
    # [0, 1] / [-1, 1] on purpose (8-bit depth would quantise 8 m to 3 cm steps); SB3 warns
    # because its NatureCNN expects uint8 images, but these go to the papers' own extractors.
    "observation depth is an image but its `dtype` is (float32)",
    "observation elevation is an image but its `dtype` is (float32)",
    "observation space depth is an image but the upper and lower bounds are not in [0, 255]",
    "observation space elevation is an image but the upper and lower bounds are not in [0, 255]",
    # The off-road camera frames are grey levels in [0, 1] for the hindsight paper's terrain
    # model (roughnav.models), not for SB3's NatureCNN.
    "observation image is an image but its `dtype` is (float32)",
    "observation space image is an image but the upper and lower bounds are not in [0, 255]",
)


def rollout(env, seed, steps=200):
    obs, _ = env.reset(seed=seed)
    env.action_space.seed(seed)
    observations, rewards = [obs], []
    for _ in range(steps):
        obs, reward, terminated, truncated, _ = env.step(env.action_space.sample())
        observations.append(obs)
        rewards.append(reward)
        if terminated or truncated:
            obs, _ = env.reset()
            observations.append(obs)
    return observations, rewards


def flat(obs):
    if isinstance(obs, dict):
        return np.concatenate([np.ravel(obs[k]) for k in sorted(obs)])
    return np.ravel(obs)


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_checkers_pass_without_unexpected_warnings(env_id):
    env = gym.make(env_id)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        gym_check_env(env.unwrapped, skip_render_check=True)
        sb3_check_env(env.unwrapped, warn=True)
    env.close()
    unexpected = [
        str(w.message) for w in caught if not any(a in str(w.message) for a in ALLOWED_WARNINGS)
    ]
    assert not unexpected, unexpected


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_same_seed_gives_the_same_rollout(env_id):
    a, b = gym.make(env_id), gym.make(env_id)
    obs_a, rew_a = rollout(a, seed=11)
    obs_b, rew_b = rollout(b, seed=11)
    obs_c, _ = rollout(a, seed=12, steps=5)
    a.close()
    b.close()
    assert rew_a == rew_b
    assert len(obs_a) == len(obs_b)
    for x, y in zip(obs_a, obs_b, strict=True):
        np.testing.assert_array_equal(flat(x), flat(y))
    assert not np.array_equal(flat(obs_a[0]), flat(obs_c[0]))


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_observations_stay_in_space_and_terms_sum_to_reward(env_id):
    env = gym.make(env_id)
    obs, _ = env.reset(seed=3)
    env.action_space.seed(3)
    assert env.observation_space.contains(obs)
    for _ in range(200):
        obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
        assert env.observation_space.contains(obs)
        terms = {k: v for k, v in info.items() if k.startswith("reward_")}
        assert terms and math.isclose(sum(terms.values()), reward, abs_tol=1e-9)
        for key in ("is_success", "collision", "distance"):
            assert key in info
        if terminated or truncated:
            obs, _ = env.reset()
    env.close()


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_pickle_round_trip_and_close(env_id):
    env = gym.make(env_id)
    env.reset(seed=0)
    clone = pickle.loads(pickle.dumps(env.unwrapped))
    obs, _ = clone.reset(seed=5)
    ref, _ = env.unwrapped.reset(seed=5)
    np.testing.assert_array_equal(flat(obs), flat(ref))
    client = env.unwrapped.world.client_id
    env.close()
    clone.close()
    assert not pybullet.isConnected(physicsClientId=client)


def test_registration_is_idempotent():
    assert roughnav.register_envs() == ENV_IDS
    assert all(env_id in gym.registry for env_id in ENV_IDS)


def test_envs_run_headless_without_a_display():
    code = (
        "import gymnasium as gym, roughnav\n"
        "for i in roughnav.ENV_IDS:\n"
        "    e = gym.make(i, render_mode='rgb_array')\n"
        "    e.reset(seed=0); e.step(e.action_space.sample())\n"
        "    frame = e.render(); assert frame.ndim == 3 and frame.shape[2] == 3, frame.shape\n"
        "    assert frame.std() > 0; e.close()\n"
        "print('ok')\n"
    )
    env = {"PATH": "/usr/bin:/bin"}
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env)
    assert proc.returncode == 0, proc.stderr
    assert "ok" in proc.stdout


def test_bad_render_mode_is_rejected():
    with pytest.raises(ValueError, match="render_mode: 'nope' not allowed"):
        FlatNavEnv(render_mode="nope")


# -- task behaviour with known answers ----------------------------------------------------------


def empty_env(**task):
    spec = ArenaSpec(size_x=4.0, size_y=4.0, n_obstacles=0)
    return FlatNavEnv(arena=spec, task=GoalTask(**task))


def test_driving_into_a_wall_is_a_terminal_collision():
    env = empty_env(collision_margin=0.02, min_goal_distance=0.5)
    env.reset(seed=0)
    env.robot.reset(1.5, 0.0, 0.0)  # facing the +x wall 0.5 m away
    env.goal = np.array([-1.5, 1.5])
    for _ in range(30):
        _, reward, terminated, _, info = env.step(np.array([1.0, 0.0]))  # full speed ahead
        if terminated:
            break
    assert terminated and info["collision"] and not info["is_success"]
    assert reward == -100.0 and info["reward_collision"] == -100.0
    env.close()


def test_reaching_the_goal_terminates_with_the_goal_reward():
    env = empty_env(goal_radius=0.3, min_goal_distance=0.5)
    env.reset(seed=0)
    env.robot.reset(-1.0, 0.0, 0.0)
    env.set_goal((0.0, 0.0))
    for _ in range(40):
        _, reward, terminated, _, info = env.step(np.array([1.0, 0.0]))
        if terminated:
            break
    assert terminated and info["is_success"] and reward == 100.0
    assert info["distance"] < 0.3
    env.close()


def test_continue_after_goal_draws_a_new_goal():
    env = empty_env(goal_radius=0.3, min_goal_distance=0.5, continue_after_goal=True)
    env.reset(seed=0)
    env.robot.reset(-1.0, 0.0, 0.0)
    env.set_goal((0.0, 0.0))
    for _ in range(40):
        _, _, terminated, _, info = env.step(np.array([1.0, 0.0]))
        if info["is_success"]:
            break
    assert info["is_success"] and not terminated and info["goals_reached"] == 1
    assert not np.allclose(env.goal, [0.0, 0.0]) and info["distance"] >= 0.5
    env.close()


def test_observation_layout_of_the_flat_env():
    env = gym.make("roughnav/FlatLidarNav-v0").unwrapped
    obs, _ = env.reset(seed=1)
    n = env.lidar.n_beams
    assert obs.shape == (n + 4,)
    state = env.robot.state()
    distance = math.hypot(env.goal[0] - state.x, env.goal[1] - state.y)
    bearing = math.atan2(env.goal[1] - state.y, env.goal[0] - state.x) - state.yaw
    bearing = math.atan2(math.sin(bearing), math.cos(bearing))
    assert obs[n] == pytest.approx(distance / env.distance_scale, abs=1e-6)
    assert obs[n + 1] == pytest.approx(bearing / math.pi, abs=1e-6)
    np.testing.assert_array_equal(obs[n + 2 :], [0.0, 0.0])
    obs, *_ = env.step(np.array([0.5, -0.25]))
    np.testing.assert_allclose(obs[n + 2 :], [0.5, -0.25])
    env.close()


def test_flipped_rough_terrain_vehicle_terminates():
    env = gym.make("roughnav/RoughTerrainNav-v0").unwrapped
    env.reset(seed=0)
    s = env.robot.state()
    env.world.client.resetBasePositionAndOrientation(
        env.robot.body_id,
        (s.x, s.y, s.z + 0.3),
        pybullet.getQuaternionFromEuler((math.pi / 2, 0, 0)),
    )
    _, _, terminated, _, info = env.step(np.zeros(2))
    assert terminated and info["flipped"]
    env.close()


def test_new_terrain_each_episode_keeps_memory_bounded():
    # PyBullet keeps a removed heightfield's data: a world that swapped terrains by removing
    # the body grew by several MB per reset (6 MB here, 180 MB over the loop below)
    env = gym.make("roughnav/RoughTerrainNav-v0").unwrapped
    env.reset(seed=0)
    before = psutil.Process().memory_info().rss
    for seed in range(1, 31):
        env.reset(seed=seed)
        assert env.world.client.getNumBodies() == 2  # the terrain and the robot
    grown = psutil.Process().memory_info().rss - before
    env.step(np.zeros(2))
    env.close()
    assert grown < 60e6, f"{grown / 1e6:.0f} MB over 30 new terrains"


def test_progress_reward_hand_computed():
    reward = ProgressReward(goal=100.0, collision=-100.0, progress_gain=10.0, time_cost=0.05)
    base = dict(heading_error=0.0, min_range=1.0, clearance=1.0, flipped=False, v=0.2,
                omega=0.0, v_max=0.5, omega_max=1.0, dt=0.1)  # fmt: skip
    moving = reward(StepContext(distance=1.9, prev_distance=2.0, reached=False, collided=False,
                                **base))  # fmt: skip
    assert moving == pytest.approx({"goal": 0.0, "collision": 0.0, "progress": 1.0, "time": -0.05})
    reached = reward(StepContext(distance=0.2, prev_distance=0.3, reached=True, collided=False,
                                 **base))  # fmt: skip
    assert sum(reached.values()) == 100.0
    crashed = reward(StepContext(distance=1.0, prev_distance=1.0, reached=False, collided=True,
                                 **base))  # fmt: skip
    assert sum(crashed.values()) == -100.0


def test_set_goal_resets_progress_and_returns_the_matching_observation():
    env = empty_env(min_goal_distance=0.5)
    env.reset(seed=0)
    env.robot.reset(-1.0, 0.0, 0.0)
    obs = env.set_goal((1.0, 0.0))
    n = env.lidar.n_beams
    assert obs[n] == pytest.approx(2.0 / env.distance_scale)
    assert obs[n + 1] == pytest.approx(0.0)
    _, _, _, _, info = env.step(np.array([1.0, 0.0]))  # full speed ahead for one step
    moved = 2.0 - info["distance"]
    assert moved > 0 and info["reward_progress"] == pytest.approx(10.0 * moved)
    env.close()
