"""The lean SB3 algorithms train number for number like SB3's own, without ``predict``."""

import gymnasium as gym
import numpy as np
import pytest
import torch as th
from stable_baselines3 import DDPG, DQN, TD3

import roughnav  # noqa: F401  (registers the envs)
from roughnav.agents.ddpg import LeanDDPG
from roughnav.agents.dqn import TdLoggingDQN
from roughnav.agents.lean import require_modeless, skip_mode_switches, soft_update
from roughnav.agents.noise import DecayingGaussianNoise
from roughnav.agents.td3 import QStatTD3

STEPS = 1200


def _no_predict(*args, **kwargs):
    raise AssertionError("a lean algorithm called predict while training")


def _train(cls, steps=STEPS):
    if issubclass(cls, DQN):
        env = gym.make("roughnav/ObjectSearch-v0")
        model = cls("MlpPolicy", env, learning_starts=300, batch_size=32, train_freq=4,
                    exploration_fraction=0.5, target_update_interval=200,
                    policy_kwargs={"net_arch": [16, 16]}, seed=0, device="cpu")  # fmt: skip
    else:
        env = gym.make("roughnav/MaplessNav-v0", world="b_random", min_speed=0.05)
        noise = DecayingGaussianNoise(2, 0.5, 0.1, hold_steps=300, end_steps=steps, seed=0)
        model = cls("MlpPolicy", env, learning_starts=300, batch_size=32, train_freq=4,
                    policy_kwargs={"net_arch": [16, 16]}, action_noise=noise, seed=0,
                    device="cpu")  # fmt: skip
    if cls in (LeanDDPG, QStatTD3, TdLoggingDQN):
        model.predict = _no_predict
    np.random.seed(0)  # noqa: NPY002 - DQN's epsilon draws come from NumPy's global generator
    model.learn(steps)
    env.close()
    return model


@pytest.mark.parametrize(
    ("sb3", "lean"), [(DDPG, LeanDDPG), (TD3, QStatTD3), (DQN, TdLoggingDQN)], ids=str
)
def test_lean_algorithm_trains_exactly_like_sb3s(sb3, lean):
    ours, theirs = _train(lean), _train(sb3)
    n = theirs.replay_buffer.pos
    assert n == ours.replay_buffer.pos == STEPS
    # the actions after the warm-up come from the networks: the same, bit for bit
    np.testing.assert_array_equal(theirs.replay_buffer.actions[:n], ours.replay_buffer.actions[:n])
    np.testing.assert_array_equal(
        theirs.replay_buffer.observations[:n], ours.replay_buffer.observations[:n]
    )
    # ... and so are the weights after 225 updates, targets included
    assert ours._n_updates == theirs._n_updates > 200
    for a, b in zip(theirs.policy.state_dict().values(), ours.policy.state_dict().values(),
                    strict=True):  # fmt: skip
        assert th.equal(a, b)
    actions = ours.replay_buffer.actions[300:n].reshape(n - 300, -1)
    assert not np.all(actions == actions[0])  # it acted, and not always the same way


def test_lean_td3_reloads_and_acts_as_saved(tmp_path):
    model = _train(QStatTD3, steps=400)
    assert model.q_stats and model.q_stats[-1]["updates"] == model._n_updates
    del model.predict  # the test's guard, not to be saved
    model.save(tmp_path / "m.zip")
    loaded = QStatTD3.load(tmp_path / "m.zip", device="cpu")
    assert loaded.q_stats == []  # not saved with the model
    obs = np.linspace(0.0, 1.0, model.observation_space.shape[0], dtype=np.float32)
    np.testing.assert_array_equal(loaded.predict(obs, deterministic=True)[0],
                                  model.policy.predict(obs, deterministic=True)[0])  # fmt: skip
    # the targets it soft-updates are the loaded model's own tensors
    before = [t.clone() for t in loaded.actor_target.parameters()]
    loaded.soft_update_targets()
    after = list(loaded.actor_target.parameters())
    assert loaded.tau > 0 and any(not th.equal(a, b) for a, b in zip(before, after, strict=True))


def test_soft_update_is_polyak_by_hand():
    params, targets = [th.tensor([1.0, 3.0]), th.tensor([[2.0]])], [th.zeros(2), th.ones(1, 1)]
    soft_update(params, targets, 0.25)  # 0.75 target + 0.25 param
    assert targets[0].tolist() == [0.25, 0.75] and targets[1].tolist() == [[1.25]]
    soft_update([], [], 0.5)  # nothing to update


def test_mode_switches_are_recorded_without_walking_the_modules():
    from stable_baselines3.td3.policies import TD3Policy

    box = gym.spaces.Box(-1.0, 1.0, (3,))
    policy = TD3Policy(box, gym.spaces.Box(-1.0, 1.0, (2,)), lambda _: 1e-3, net_arch=[4])
    calls = []
    original = policy.actor.set_training_mode
    policy.actor.set_training_mode = lambda mode: calls.append(mode) or original(mode)
    skip_mode_switches(policy)
    for mode in (True, True, False, False, True):
        policy.set_training_mode(mode)
    assert calls == [] and policy.training and policy.critic.training
    policy.set_training_mode(False)
    assert not policy.training and calls == []


def test_modal_networks_and_other_observations_are_refused():
    box = gym.spaces.Box(-1.0, 1.0, (3,))
    with pytest.raises(ValueError, match="batch norm or dropout"):
        require_modeless(th.nn.Sequential(th.nn.Linear(3, 3), th.nn.Dropout(0.1)), box, "X")
    with pytest.raises(ValueError, match="Box observation"):
        require_modeless(th.nn.Linear(3, 3), gym.spaces.Discrete(3), "X")
    require_modeless(th.nn.Sequential(th.nn.Linear(3, 3), th.nn.ReLU()), box, "X")
