"""DQN and Double DQN: hand-computed bootstrap targets, a learning step, save/load."""

import gymnasium as gym
import numpy as np
import pytest
import torch as th

from roughnav.agents.dqn import DoubleDQN, TdLoggingDQN


class Fixed(th.nn.Module):
    """A 'Q-network' returning fixed Q-values for a batch of two next states."""

    def __init__(self, values):
        super().__init__()
        self.values = th.tensor(values, dtype=th.float32)

    def forward(self, obs):
        return self.values[: len(obs)]


def model(cls):
    return cls("MlpPolicy", gym.make("CartPole-v1"), learning_starts=0, seed=0, device="cpu")


@pytest.fixture
def batch():
    online = [[1.0, 5.0], [4.0, 2.0]]  # the online net prefers action 1, then action 0
    target = [[10.0, 0.0], [3.0, 7.0]]  # the target net's own maxima: 10 and 7
    rewards = th.tensor([[1.0], [-2.0]])
    dones = th.tensor([[0.0], [1.0]])
    return online, target, rewards, dones, th.zeros(2, 4)


def test_dqn_target_is_reward_plus_discounted_target_max(batch):
    online, target, rewards, dones, next_obs = batch
    m = model(TdLoggingDQN)
    m.q_net, m.q_net_target = Fixed(online), Fixed(target)
    y = m.td_targets(rewards, dones, next_obs, 0.9)
    # y = r + gamma (1 - done) max_a' Q_target(s', a'): 1 + 0.9 * 10, and -2 (terminal)
    np.testing.assert_allclose(y.numpy(), [[10.0], [-2.0]])


def test_double_dqn_target_uses_online_argmax_and_target_value(batch):
    online, target, rewards, dones, next_obs = batch
    m = model(DoubleDQN)
    m.q_net, m.q_net_target = Fixed(online), Fixed(target)
    # online argmax: action 1 in s'_1 -> target value 0.0; s'_2 is terminal
    np.testing.assert_allclose(m.next_state_values(next_obs).numpy(), [[0.0], [3.0]])
    y = m.td_targets(rewards, dones, next_obs, 0.9)
    np.testing.assert_allclose(y.numpy(), [[1.0], [-2.0]])
    dones_live = th.zeros(2, 1)
    np.testing.assert_allclose(
        m.td_targets(rewards, dones_live, next_obs, 0.5).numpy(), [[1.0], [-0.5]]
    )


@pytest.mark.parametrize("cls", [TdLoggingDQN, DoubleDQN])
def test_learning_records_td_errors_and_round_trips(cls, tmp_path):
    m = cls(
        "MlpPolicy", gym.make("CartPole-v1"), learning_starts=50, train_freq=1,
        target_update_interval=20, seed=1, device="cpu",
    )  # fmt: skip
    before = [p.detach().clone() for p in m.q_net.parameters()]
    m.learn(200)
    assert len(m.td_errors) == 150 and all(np.isfinite(m.td_errors))
    assert any(not th.equal(a, b) for a, b in zip(before, m.q_net.parameters(), strict=True))
    m.save(tmp_path / "m.zip")
    loaded = cls.load(tmp_path / "m.zip", device="cpu")
    assert type(loaded) is cls
    obs = np.random.default_rng(0).normal(size=(8, 4)).astype(np.float32)
    a, _ = m.predict(obs, deterministic=True)
    b, _ = loaded.predict(obs, deterministic=True)
    np.testing.assert_array_equal(a, b)
