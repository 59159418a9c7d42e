"""DDPG with a shorter road from the observation to the exploratory action.

SB3's off-policy loop asks :meth:`~stable_baselines3.common.base_class.BaseAlgorithm.predict`
for every exploratory action. ``predict`` is built for users: it checks the observation,
switches every module of the policy to eval mode (``train()`` switches them back before each
update) and converts shapes. For a small actor that bookkeeping costs more than the actor
itself, and it is paid at every env step. :class:`LeanDDPG` computes the same action with the
actor directly. The result is the same number for number (a test checks it against SB3's
DDPG) because the actor it accepts has no batch norm or dropout, the only layers a mode switch
changes, and a ``Box`` observation. Only the time changes.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import torch as th
from gymnasium import spaces
from stable_baselines3 import DDPG
from stable_baselines3.common.noise import ActionNoise


class LeanDDPG(DDPG):
    """SB3's DDPG, with exploratory actions taken from the actor without ``predict``.

    DDPG takes only a ``Box`` action space (SB3 refuses any other); LeanDDPG also needs a
    ``Box`` observation and an actor without batch norm or dropout, and refuses others.
    """

    def _setup_model(self) -> None:
        super()._setup_model()
        if not isinstance(self.observation_space, spaces.Box):
            raise ValueError(f"LeanDDPG needs a Box observation, got {self.observation_space}")
        modal = (th.nn.modules.batchnorm._BatchNorm, th.nn.Dropout)
        if any(isinstance(m, modal) for m in self.actor.modules()):
            raise ValueError("LeanDDPG needs an actor without batch norm or dropout: its "
                             "exploratory actions skip predict's switch to eval mode")  # fmt: skip

    def _sample_action(
        self,
        learning_starts: int,
        action_noise: ActionNoise | None = None,
        n_envs: int = 1,
    ) -> tuple[np.ndarray, np.ndarray]:
        if self.num_timesteps < learning_starts:  # warm-up: uniform random actions, as SB3
            return super()._sample_action(learning_starts, action_noise, n_envs)
        assert self._last_obs is not None, "self._last_obs was not set"
        obs: Any = self._last_obs
        with th.no_grad():
            actor_out = self.actor(th.as_tensor(obs, device=self.device).float())
        actions = actor_out.cpu().numpy().reshape((-1, *self.action_space.shape))
        if self.policy.squash_output:  # what predict returns: a tanh actor's rescaled output
            unscaled = self.policy.unscale_action(actions)
        else:
            unscaled = np.clip(actions, self.action_space.low, self.action_space.high)
        # from here on exactly SB3's _sample_action for a Box space
        scaled = self.policy.scale_action(unscaled)
        if action_noise is not None:
            scaled = np.clip(scaled + action_noise(), -1, 1)
        return self.policy.unscale_action(scaled), scaled
