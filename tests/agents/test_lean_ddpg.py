"""LeanDDPG: SB3's DDPG number for number, with exploratory actions taken from the actor."""

import gymnasium as gym
import numpy as np
import torch as th
from stable_baselines3 import DDPG

import roughnav  # noqa: F401  (registers the envs)
from roughnav.agents.ddpg import LeanDDPG
from roughnav.agents.noise import DecayingGaussianNoise


def _train(cls, steps=1200):
    env = gym.make("roughnav/MaplessNav-v0", world="b_random", min_speed=0.05)
    noise = DecayingGaussianNoise(2, 0.5, 0.1, hold_steps=300, end_steps=steps, seed=0)
    model = cls("MlpPolicy", env, learning_starts=300, batch_size=32, train_freq=4,
                policy_kwargs={"net_arch": [16, 16]}, action_noise=noise, seed=0,
                device="cpu")  # fmt: skip
    if cls is LeanDDPG:  # its exploratory actions must not come from predict

        def no_predict(*args, **kwargs):
            raise AssertionError("LeanDDPG called predict")

        model.predict = no_predict
    model.learn(steps)
    env.close()
    return model


def test_lean_ddpg_trains_exactly_like_sb3_ddpg():
    sb3, lean = _train(DDPG), _train(LeanDDPG)
    n = sb3.replay_buffer.pos
    assert n == lean.replay_buffer.pos == 1200
    # the exploratory actions after the warm-up come from the actor: the same, bit for bit
    np.testing.assert_array_equal(sb3.replay_buffer.actions[:n], lean.replay_buffer.actions[:n])
    np.testing.assert_array_equal(
        sb3.replay_buffer.observations[:n], lean.replay_buffer.observations[:n]
    )
    for a, b in zip(sb3.policy.parameters(), lean.policy.parameters(), strict=True):
        assert th.equal(a, b)
    assert not np.allclose(lean.replay_buffer.actions[300:n], lean.replay_buffer.actions[299])
