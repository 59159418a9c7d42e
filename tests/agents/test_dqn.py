"""DQN and Double DQN: hand-computed bootstrap targets, a learning step, save/load."""

import gymnasium as gym
import numpy as np
import pytest
import torch as th

from roughnav.agents.dqn import DoubleDQN, DuelingDQNPolicy, DuelingQNetwork, TdLoggingDQN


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


def _set_linear(layer, weight, bias):
    with th.no_grad():
        layer.weight.copy_(th.tensor(weight, dtype=th.float32))
        layer.bias.copy_(th.tensor(bias, dtype=th.float32))


def test_dueling_q_is_value_plus_centred_advantage():
    # one hidden layer of 1 unit per stream, weights set by hand (CartPole: 4-d observations)
    env = gym.make("CartPole-v1")
    m = DoubleDQN(DuelingDQNPolicy, env, learning_starts=0, seed=0, device="cpu",
                  policy_kwargs={"net_arch": [1]})  # fmt: skip
    net = m.q_net
    assert isinstance(net, DuelingQNetwork) and isinstance(m.q_net_target, DuelingQNetwork)
    adv_hidden, _, adv_out = net.q_net
    val_hidden, _, val_out = net.value_net
    _set_linear(adv_hidden, [[1.0, 0.0, 0.0, 0.0]], [0.0])  # h_A = relu(x0)
    _set_linear(adv_out, [[1.0], [3.0]], [0.0, 1.0])  # A = (h_A, 3 h_A + 1)
    _set_linear(val_hidden, [[0.0, 1.0, 0.0, 0.0]], [0.0])  # h_V = relu(x1)
    _set_linear(val_out, [[2.0]], [0.5])  # V = 2 h_V + 0.5
    obs = th.tensor([[2.0, 1.0, 0.0, 0.0], [-1.0, 3.0, 0.0, 0.0]])
    # row 1: A = (2, 7), mean 4.5, V = 2.5 -> Q = (0, 5); row 2: A = (0, 1), mean 0.5, V = 6.5
    np.testing.assert_allclose(net(obs).detach().numpy(), [[0.0, 5.0], [6.0, 7.0]])
    # the advantages are centred: the mean of Q over the actions is V
    np.testing.assert_allclose(net(obs).mean(dim=1).detach().numpy(), [2.5, 6.5])
    # the optimiser holds both streams
    optimised = {id(p) for g in m.policy.optimizer.param_groups for p in g["params"]}
    assert {id(p) for p in net.value_net.parameters()} <= optimised


def test_dueling_learns_and_round_trips(tmp_path):
    m = DoubleDQN(
        DuelingDQNPolicy, gym.make("CartPole-v1"), learning_starts=50, train_freq=1,
        target_update_interval=20, seed=1, device="cpu",
    )  # fmt: skip
    value_before = [p.detach().clone() for p in m.q_net.value_net.parameters()]
    m.learn(200)
    moved = m.q_net.value_net.parameters()
    assert any(not th.equal(a, b) for a, b in zip(value_before, moved, strict=True))
    m.save(tmp_path / "m.zip")
    loaded = DoubleDQN.load(tmp_path / "m.zip", device="cpu")
    assert isinstance(loaded.q_net, DuelingQNetwork)
    obs = np.random.default_rng(0).normal(size=(8, 4)).astype(np.float32)
    np.testing.assert_array_equal(m.predict(obs, deterministic=True)[0],
                                  loaded.predict(obs, deterministic=True)[0])  # fmt: skip
    with th.no_grad():
        np.testing.assert_allclose(m.q_net(th.as_tensor(obs)).numpy(),
                                   loaded.q_net(th.as_tensor(obs)).numpy())  # fmt: skip
