"""Action maps: the affine map is the old hard-coded arithmetic, the table is the DQN's."""

import gymnasium as gym
import numpy as np
import pytest

import roughnav
from roughnav.envs.actions import ContinuousAffine, DiscreteTable
from roughnav.envs.base import NavEnv
from roughnav.envs.object_search import LINEAR_SPEED, YAW_RATES


def old_command(action, low, high):
    """The affine map NavEnv.step had before action maps, in Python floats."""
    a0 = min(max(float(action[0]), -1.0), 1.0)
    a1 = min(max(float(action[1]), -1.0), 1.0)
    lo0, lo1 = float(low[0]), float(low[1])
    span0, span1 = float(high[0] - low[0]), float(high[1] - low[1])
    u = (lo0 + 0.5 * (a0 + 1.0) * span0, lo1 + 0.5 * (a1 + 1.0) * span1)
    return u, np.array([a0, a1], dtype=np.float32)


@pytest.mark.parametrize(
    ("low", "high"),
    [((0.0, -0.5), (0.5, 0.5)), ((-1.2, -1.0), (1.2, 1.0)), ((0.1, -1.5), (0.5, 1.5))],
)
def test_continuous_affine_equals_the_old_map_bit_for_bit(low, high):
    low32, high32 = np.array(low, np.float32), np.array(high, np.float32)  # robots' dtype
    amap = ContinuousAffine(low32, high32)
    rng = np.random.default_rng(0)
    actions = [*rng.uniform(-1.5, 1.5, (200, 2)).astype(np.float32), [-1.0, 1.0], [2.0, -3.0]]
    for action in actions:
        u, prev = old_command(action, low32, high32)
        assert amap.command(action).tolist() == list(u)
        assert amap.normalise(action).tobytes() == prev.tobytes()
    assert amap.space == gym.spaces.Box(-1.0, 1.0, (2,), np.float32)
    assert amap.no_action().tolist() == [0.0, 0.0]


def test_an_unbound_affine_map_takes_the_robots_range_and_keeps_its_space():
    env = gym.make("roughnav/MaplessNav-v0", min_speed=0.1).unwrapped
    space = env.action_space
    with pytest.raises(RuntimeError, match="bind"):
        env.action_map.command([0.0, 0.0])
    env.reset(seed=0)
    assert env.action_map.space is space is env.action_space
    np.testing.assert_allclose(env.action_map.command([-1.0, 1.0]), [0.1, 0.5], rtol=1e-6)
    assert env.action_map.bind(env.robot) is env.action_map
    env.close()
    with pytest.raises(ValueError, match="2 numbers"):
        ContinuousAffine((0.0, 0.0), (1.0, 1.0)).command([0.5])
    with pytest.raises(ValueError, match="both or neither"):
        ContinuousAffine((0.0, 0.0))


def test_discrete_table_is_the_object_search_action_set():
    env = gym.make("roughnav/ObjectSearch-v0").unwrapped
    table = env.action_map
    assert isinstance(table, DiscreteTable) and env.action_space == gym.spaces.Discrete(5)
    for a, rate in enumerate(YAW_RATES):
        assert table.command(np.int64(a)).tolist() == [LINEAR_SPEED, rate]
        expected = np.array([1.0, rate / max(YAW_RATES)], dtype=np.float32)
        assert table.normalise(a).tobytes() == expected.tobytes()
    env.reset(seed=0)
    with pytest.raises(ValueError, match=r"action must be in 0\.\.4, got 5"):
        env.step(5)
    env.close()
    custom = DiscreteTable([(0.0, 1.0), (0.5, 0.0)], normalised=[(-1.0, 1.0), (1.0, 0.0)])
    assert custom.normalise(0).tolist() == [-1.0, 1.0] and custom.size == 2


@pytest.mark.parametrize("env_id", roughnav.ENV_IDS)
def test_no_env_overrides_step(env_id):
    env = gym.make(env_id).unwrapped
    assert type(env).step is NavEnv.step
    env.close()
