"""A3C with a recurrent policy: eq. 2's returns and eqs. 1-3's loss on hand-computed segments,
the shared optimiser, reproducible synchronous training, two real workers updating the shared
weights, the episode log's step counts, the policy's save/load round-trip, the segment's
re-evaluation, and learning a memory task (CartPole only drives the plumbing)."""

import math

import gymnasium as gym
import numpy as np
import pytest
import torch
from torch import nn

from roughnav.agents import a3c
from roughnav.agents.a3c import (
    A3CPolicy,
    A3CSettings,
    Segment,
    a3c_loss,
    gae_advantages,
    n_step_returns,
)


class TinyRecurrent(nn.Module):
    """An LSTM actor-critic for CartPole's 4 numbers and 2 actions."""

    def __init__(self, hidden: int = 32) -> None:
        super().__init__()
        self.hidden = hidden
        self.encoder = nn.Sequential(nn.Linear(4, hidden), nn.ReLU())
        self.lstm = nn.LSTMCell(hidden, hidden)
        self.actor = nn.Linear(hidden, 2)
        self.critic = nn.Linear(hidden, 1)

    def initial_state(self):
        return (torch.zeros(1, self.hidden), torch.zeros(1, self.hidden))

    def step(self, obs, state):
        x = self.encoder(torch.as_tensor(np.asarray(obs), dtype=torch.float32).unsqueeze(0))
        h, c = self.lstm(x, state)
        return self.actor(h)[0], self.critic(h)[0, 0], (h, c)


def make_model():
    return TinyRecurrent()


def make_env(rank):
    return gym.make("CartPole-v1", max_episode_steps=200)


class CueEnv(gym.Env):
    """A memory task only a recurrent policy solves: the first observation shows a cue (which
    of 2 actions pays), then ``delay`` blank steps, then a query step where the action is
    judged (+1 if it is the cued one, else 0). A memoryless policy earns 0.5 on average."""

    def __init__(self, delay: int = 3) -> None:
        self.delay = delay
        self.observation_space = gym.spaces.Box(-1.0, 1.0, (4,), np.float32)
        self.action_space = gym.spaces.Discrete(2)

    def _obs(self):
        obs = np.zeros(4, np.float32)
        if self.t == 0:
            obs[self.cue] = 1.0
        if self.t == self.delay + 1:
            obs[2] = 1.0  # the query
        return obs

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self.t, self.cue = 0, int(self.np_random.integers(2))
        return self._obs(), {}

    def step(self, action):
        self.t += 1
        if self.t <= self.delay + 1:
            return self._obs(), 0.0, False, False, {}
        return self._obs(), float(action == self.cue), True, False, {"correct": action == self.cue}


def make_cue_env(rank):
    return CueEnv()


def test_n_step_returns_are_eq_2_by_hand():
    # gamma 0.5: R2 = 2 + 0.5 * 10 = 7, R1 = 0 + 0.5 * 7 = 3.5, R0 = 1 + 0.5 * 3.5 = 2.75
    assert n_step_returns([1.0, 0.0, 2.0], 10.0, 0.5) == [2.75, 3.5, 7.0]
    assert n_step_returns([1.0, 1.0], 0.0, 0.9) == pytest.approx([1.9, 1.0])  # terminal: V = 0


def test_the_loss_and_its_gradients_are_eqs_1_to_3_by_hand():
    settings = A3CSettings(gamma=0.5, entropy_coef=0.1, value_coef=0.5)
    log_probs = torch.tensor([-0.5, -1.0], requires_grad=True)
    entropies = torch.tensor([0.6, 0.4], requires_grad=True)
    values = torch.tensor([1.0, 2.0], requires_grad=True)
    seg = Segment(list(log_probs), list(entropies), list(values), [1.0, 3.0], bootstrap=4.0)
    # returns: R1 = 3 + 0.5 * 4 = 5, R0 = 1 + 0.5 * 5 = 3.5; advantages A = R - V = 2.5, 3
    loss, parts = a3c_loss(seg, settings)
    policy = -(-0.5 * 2.5 + -1.0 * 3.0)  # 4.25
    value = 0.5 * (2.5**2 + 3.0**2)  # 7.625
    assert parts["policy_loss"] == pytest.approx(policy)
    assert parts["value_loss"] == pytest.approx(value)
    assert parts["entropy"] == pytest.approx(1.0)
    assert float(loss) == pytest.approx(policy - 0.1 * 1.0 + 0.5 * value)
    loss.backward()
    # eq. 1: the step along grad log pi is the advantage (held constant: no gradient into V)
    assert log_probs.grad.tolist() == pytest.approx([-2.5, -3.0])
    # eq. 3: the value step is A grad V (descent on c_v A^2 / 2)
    assert values.grad.tolist() == pytest.approx([-0.5 * 2.5, -0.5 * 3.0])
    assert entropies.grad.tolist() == pytest.approx([-0.1, -0.1])


def test_settings_out_of_range_are_refused():
    for bad in ({"t_max": 0}, {"gamma": 0.0}, {"learning_rate": math.nan}, {"rms_alpha": 1.0}):
        with pytest.raises(ValueError, match=next(iter(bad))):
            A3CSettings(**bad)


def test_the_shared_optimiser_keeps_its_statistics_in_shared_memory():
    model = make_model()
    model.share_memory()
    opt = a3c.SharedRMSprop(model.parameters(), lr=1e-3, alpha=0.99, eps=0.1).share_memory()
    for p in model.parameters():
        assert opt.state[p]["square_avg"].is_shared() and opt.state[p]["step"].is_shared()
    p = next(model.parameters())
    p.grad = torch.ones_like(p)
    before = p.detach().clone()
    opt.step()
    assert float(opt.state[p]["step"]) == 1.0
    # RMSprop: v = (1 - alpha) g^2 = 0.01, step = lr g / (sqrt(v) + eps) = 1e-3 / 0.2
    assert (before - p.detach()).flatten()[0].item() == pytest.approx(1e-3 / 0.2, rel=1e-4)


def _weights(model):
    return torch.cat([p.detach().flatten() for p in model.parameters()])


def test_synchronous_training_is_reproducible_for_a_seed():
    runs = [a3c.train(make_env, make_model, 300, workers=0, seed=s) for s in (3, 3, 4)]
    assert torch.equal(_weights(runs[0].model), _weights(runs[1].model))
    assert not torch.equal(_weights(runs[0].model), _weights(runs[2].model))
    assert runs[0].episodes == runs[1].episodes
    assert runs[0].steps >= 300 and sum(runs[0].updates) >= 300 // 60


def test_two_worker_processes_both_update_the_shared_weights():
    torch.manual_seed(0)
    start = _weights(make_model())
    seen = []
    result = a3c.train(make_env, make_model, 2_000, workers=2, seed=0, progress=seen.append)
    assert len(result.updates) == 2 and all(n > 5 for n in result.updates), result.updates
    assert {row["worker"] for row in result.episodes} == {0, 1}
    assert not torch.equal(start, _weights(result.model))
    assert sum(seen) == result.steps >= 2_000


def test_the_policy_round_trips_through_save_and_load(tmp_path):
    trained = a3c.train(make_env, make_model, 200, workers=0, seed=1).model
    policy = A3CPolicy(trained, f"{__name__}:make_model")
    policy.save(tmp_path / "model.pt")
    loaded = A3CPolicy.load(tmp_path / "model.pt")
    env = make_env(0)
    obs, _ = env.reset(seed=5)
    policy.reset()
    loaded.reset()
    for _ in range(50):
        action = policy.act(obs)
        assert loaded.act(obs) == action
        obs, _, terminated, truncated, _ = env.step(action)
        if terminated or truncated:
            break


def test_the_recurrent_policy_learns_to_remember_a_cue():
    settings = A3CSettings(t_max=10, learning_rate=1e-3, rms_eps=1e-5, entropy_coef=0.01)
    result = a3c.train(make_cue_env, make_model, 6_000, settings=settings, workers=0, seed=0)
    correct = [row["correct"] for row in result.episodes]
    assert np.mean(correct[:200]) < 0.65  # chance, at the start
    assert np.mean(correct[-200:]) > 0.9, np.mean(correct[-200:])


class FixedLength(gym.Env):
    """Every episode lasts exactly ``length`` steps; nothing to learn."""

    observation_space = gym.spaces.Box(-1.0, 1.0, (4,), np.float32)
    action_space = gym.spaces.Discrete(2)

    def __init__(self, length: int = 25) -> None:
        self.length = length

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self.t = 0
        return np.zeros(4, np.float32), {}

    def step(self, action):
        self.t += 1
        return np.zeros(4, np.float32), 0.0, self.t == self.length, False, {}


def make_fixed_env(rank):
    return FixedLength(25)


def test_the_episode_log_counts_each_step_once():
    # episodes of 25 steps over segments of 10: episode k ends at step 25 (k + 1), however
    # many segments it spans
    settings = A3CSettings(t_max=10)
    result = a3c.train(make_fixed_env, make_model, 200, settings=settings, workers=0, seed=0)
    assert [row["timestep"] for row in result.episodes] == [25 * (k + 1) for k in range(8)]
    assert all(row["length"] == 25 for row in result.episodes)


def test_re_evaluating_a_rollout_gives_the_numbers_it_acted_on():
    torch.manual_seed(0)
    model = make_model()
    rng = np.random.default_rng(0)
    observations = [rng.uniform(-1, 1, 4).astype(np.float32) for _ in range(6)]
    start = (torch.randn(1, 32), torch.randn(1, 32))
    rollout = a3c.Rollout(start, observations, [0, 1, 1, 0, 1, 0], [0.0] * 6, 0.0)
    seg = a3c.evaluate_rollout(model, rollout)
    state = start
    for t, obs in enumerate(observations):
        logits, value, state = model.step(obs, state)
        log_p = torch.log_softmax(logits, dim=-1)
        assert seg.log_probs[t].item() == pytest.approx(log_p[rollout.actions[t]].item())
        assert seg.values[t].item() == pytest.approx(value.item())
    assert seg.log_probs[0].requires_grad


def test_gae_advantages_by_hand_and_eq_2_at_lambda_one():
    # gamma 0.5, lambda 0.5, V = (1, 2), bootstrap 4, rewards (1, 3):
    # delta1 = 3 + 0.5 * 4 - 2 = 3, delta0 = 1 + 0.5 * 2 - 1 = 1; A1 = 3, A0 = 1 + 0.25 * 3
    assert gae_advantages([1.0, 3.0], [1.0, 2.0], 4.0, 0.5, 0.5) == [1.75, 3.0]
    assert gae_advantages([1.0, 3.0], [1.0, 2.0], 4.0, 0.5, 1.0) == [2.5, 3.0]  # R - V
    assert gae_advantages([1.0, 3.0], [1.0, 2.0], 4.0, 0.5, 0.0) == [1.0, 3.0]  # one step


def test_the_policy_step_takes_the_gae_advantage_and_the_value_step_eq_2():
    settings = A3CSettings(gamma=0.5, entropy_coef=0.0, value_coef=0.5, gae_lambda=0.5)
    log_probs = torch.tensor([-0.5, -1.0], requires_grad=True)
    values = torch.tensor([1.0, 2.0], requires_grad=True)
    seg = Segment(list(log_probs), [torch.tensor(0.0)] * 2, list(values), [1.0, 3.0], 4.0)
    loss, _ = a3c_loss(seg, settings)
    loss.backward()
    assert log_probs.grad.tolist() == pytest.approx([-1.75, -3.0])
    assert values.grad.tolist() == pytest.approx([-0.5 * 2.5, -0.5 * 3.0])  # R - V as before
    with pytest.raises(ValueError, match="gae_lambda"):
        A3CSettings(gae_lambda=1.5)


def test_the_loss_at_lambda_one_takes_eq_2s_advantage_the_gae_path_gives_the_same():
    log_probs = torch.tensor([-0.5, -1.0, -0.2], requires_grad=True)
    values = torch.tensor([1.0, 2.0, 0.5], requires_grad=True)
    seg = Segment(list(log_probs), [torch.tensor(0.0)] * 3, list(values), [1.0, 3.0, -1.0], 4.0)
    settings = A3CSettings(gamma=0.9, entropy_coef=0.0)
    returns = n_step_returns(seg.rewards, seg.bootstrap, settings.gamma)
    by_gae = gae_advantages(seg.rewards, values.tolist(), seg.bootstrap, settings.gamma, 1.0)
    assert by_gae == pytest.approx([r - v for r, v in zip(returns, values.tolist(), strict=True)])
    loss, _ = a3c_loss(seg, settings)
    loss.backward()
    assert (-log_probs.grad).tolist() == pytest.approx(by_gae)
