"""The A3C paper's preset: eq. 4 by hand, the four primitives, and its terminal states."""

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

from roughnav.envs.terrain_a3c import ClosestApproachReward, TerrainA3CEnv, primitives
from roughnav.sim.terrain import TerrainSpec

R = ClosestApproachReward()
KW = {"dt": 0.05, "start_distance": 5.0, "elapsed": 10.0}


def test_eq_4_by_hand():
    # closer than ever: mu (d_min - d) / dt = 0.05 * 0.1 / 0.05 = 0.1
    assert R.terms(distance=2.9, closest=3.0, reached=False, failed=False, **KW)["approach"] == (
        pytest.approx(0.1)
    )
    # not closer than the closest so far (though closer than the last step): 0
    assert sum(R.terms(distance=3.1, closest=3.0, reached=False, failed=False, **KW).values()) == 0
    # the goal: 0.5 + r_v, r_v = 5 m / 10 s
    assert R.terms(distance=0.4, closest=0.6, reached=True, failed=False, **KW) == {
        "approach": 0.0, "goal": 1.0, "failure": 0.0,
    }  # fmt: skip
    assert R.terms(distance=2.0, closest=1.0, reached=False, failed=True, **KW)["failure"] == -0.5


def test_the_primitives_are_forward_backward_left_right():
    table = primitives(0.6, 0.8)
    assert table.space == gym.spaces.Discrete(4)
    assert [table.command(a).tolist() for a in range(4)] == [
        [0.6, 0.0], [-0.6, 0.0], [0.0, 0.8], [0.0, -0.8],
    ]  # fmt: skip


def small_env(**kwargs):
    spec = TerrainSpec(size_x=6.4, size_y=6.4, resolution=0.1)
    kwargs.setdefault("traversability_range", None)  # a fixed 90 %
    return TerrainA3CEnv(terrain=spec, traversability=0.9, **kwargs)


def test_the_env_passes_gymnasiums_checker():
    env = small_env()
    check_env(env, skip_render_check=True)
    env.close()


def test_a_time_out_is_a_terminal_state_worth_minus_a_half():
    env = small_env(max_steps=5, stuck_steps=0)
    env.reset(seed=3)
    for _ in range(5):
        _, reward, terminated, truncated, info = env.step(2)  # turn in place: never arrives
        assert not truncated
        assert sum(info[k] for k in info if k.startswith("reward_")) == pytest.approx(reward)
    assert terminated and info["timeout"] and reward == -0.5
    env.close()


def test_the_approach_term_pays_only_new_closest_distances():
    env = small_env(stuck_steps=0)
    _, info = env.reset(seed=4)
    closest, paid = info["distance"], []
    rng = np.random.default_rng(0)
    for _ in range(60):
        _, reward, terminated, _, info = env.step(int(rng.integers(4)))
        if terminated:
            break
        if info["distance"] < closest:
            dt = env.world.control_dt
            assert reward == pytest.approx(0.05 * (closest - info["distance"]) / dt)
            paid.append(reward)
            closest = info["distance"]
        else:
            assert reward == 0.0
    assert paid, "a random walk of 60 steps never got closer than its start"
    env.close()


def test_the_registered_preset_is_the_papers_setup():
    env = gym.make("roughnav/TerrainA3C-v0")
    inner = env.unwrapped
    assert env.spec.max_episode_steps == inner.max_steps == 600  # n_m
    assert (inner.terrain_spec.size_x, inner.terrain_spec.size_y) == (10.0, 10.0)  # 100 m²
    assert inner.traversability_range == (0.7, 0.9)
    assert inner.world.control_dt == pytest.approx(0.2)
    assert inner.task.stuck_steps * inner.world.control_dt == pytest.approx(5.0)
    assert inner.task.goal_radius == 0.5 and env.action_space == gym.spaces.Discrete(4)
    env.reset(seed=1)
    assert 0.7 <= inner.traversability <= 0.9
    env.close()


def _state(x, y=0.0):
    from roughnav.sim.robots import RobotState

    return RobotState(x, y, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0))


def _stuck_after(env, moves, commanded):
    """Feed the stuck rule a path (x after each step) and the commanded travel per step (m);
    the step at which it says stuck, or None."""
    env._last_xy, env._recent = (0.0, 0.0), [(0.0, 0.0)]
    env._slip.clear()
    for i, (x, c) in enumerate(zip(moves, commanded, strict=True)):
        env._commanded = c
        if env._is_stuck(_state(x)):
            return i + 1
    return None


def test_slip_says_stuck_when_the_wheels_turn_and_the_robot_does_not_move():
    env = small_env()  # stuck_steps 25: 5 s at 0.2 s a step
    assert env.stuck_rule == "slip" and env.task.stuck_steps == 25
    env.reset(seed=0)
    n = 25
    # asked for 0.12 m a step (3 m in all), moved 5 mm a step: stuck once the window is full
    assert _stuck_after(env, [0.005 * (i + 1) for i in range(40)], [0.12] * 40) == n
    # turning in place: nothing asked of the wheels' travel, nothing travelled: never stuck
    assert _stuck_after(env, [0.0] * 40, [0.0] * 40) is None
    # dithering forward and back 7 cm a step: it travels, so it is not stuck ...
    dither = [0.07 * (i % 2) for i in range(40)]
    assert _stuck_after(env, dither, [0.12] * 40) is None
    # ... though it ends where it started, which the displacement rule calls stuck
    old = small_env(stuck_rule="displacement")
    old.reset(seed=0)
    assert _stuck_after(old, dither, [0.12] * 40) is not None
    assert _stuck_after(old, [0.0] * 40, [0.0] * 40) == n  # turning in place, too
    # under 1 m asked for in the window (7 drive steps of 0.12 m): never stuck by slip
    few = [0.12 if i % 4 == 0 else 0.0 for i in range(40)]
    assert _stuck_after(env, [0.0] * 40, few) is None
    env.close()
    old.close()
    with pytest.raises(ValueError, match="stuck_rule"):
        small_env(stuck_rule="never")


def test_leaving_the_terrain_is_a_terminal_state_worth_minus_a_half():
    env = small_env(stuck_steps=0)
    env.reset(seed=5)
    x_max = env.heightfield.extent[1]
    terms, terminated, info = env._outcome(_state(x_max + 0.1), 0, np.array([0.6, 0.0]))
    assert terminated and info["off_terrain"] and terms["failure"] == -0.5
    assert not info["timeout"]
    env.reset(seed=5)
    terms, terminated, info = env._outcome(_state(x_max - 1.0), 0, np.array([0.6, 0.0]))
    assert not info["off_terrain"]
    env.close()


def test_driving_straight_off_the_edge_ends_off_the_terrain_not_flipped():
    env = small_env(stuck_steps=0)
    env.reset(seed=2)
    for _ in range(200):  # 0.12 m a step: the 6.4 m terrain's edge is at most ~9 m away
        _, reward, terminated, _, info = env.step(0)
        if terminated:
            break
    assert terminated and info["off_terrain"] and not info["flipped"] and reward == -0.5
    env.close()
