"""SB3's off-policy algorithms with less bookkeeping per step: the same numbers, less time.

stable-baselines3 is written for users, and three of its conveniences are paid at every
environment step or gradient step of a training run:

* the off-policy loop asks :meth:`~stable_baselines3.common.base_class.BaseAlgorithm.predict`
  for every exploratory action; ``predict`` checks the observation, converts shapes and
  switches every module of the policy to eval mode, and ``train`` switches them all back before
  each update (``Module.train`` walks the module tree and sets an attribute on each module);
* the soft target update walks ``parameters()`` of the actor and the critics after every
  delayed update and updates one tensor at a time.

For the small networks the papers use, that bookkeeping costs as much as the networks
themselves. The mixins here take the action from the network directly, skip the mode
switches, and update the targets with the tensors listed once and ``torch._foreach``
kernels. The arithmetic is unchanged: ``tests/agents/test_lean.py`` trains each algorithm
beside SB3's own and finds the same replay buffer and the same weights, bit for bit.

This holds because the networks they accept have no batch norm and no dropout, the only layers
whose output depends on the mode, and take a ``Box`` observation; they refuse others.
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import Any

import numpy as np
import torch as th
import torch.nn.functional as F
from gymnasium import spaces
from stable_baselines3.common.noise import ActionNoise
from stable_baselines3.common.policies import BasePolicy

MODAL_LAYERS = (th.nn.modules.batchnorm._BatchNorm, th.nn.Dropout)
"""The layers whose output depends on the train/eval mode."""


def require_modeless(network: th.nn.Module, observation_space: spaces.Space, who: str) -> None:
    """Refuse a network with batch norm or dropout, or an observation that is not a ``Box``:
    a lean algorithm skips mode switches and ``predict``'s conversions."""
    if not isinstance(observation_space, spaces.Box):
        raise ValueError(f"{who} needs a Box observation, got {observation_space}")
    if any(isinstance(m, MODAL_LAYERS) for m in network.modules()):
        raise ValueError(
            f"{who} needs networks without batch norm or dropout: it skips the switches "
            "between train and eval mode, which would change their output"
        )


def skip_mode_switches(policy: BasePolicy) -> None:
    """Make ``policy.set_training_mode`` record the mode on the policy (``policy.training``)
    without walking its modules.

    SB3 sets eval mode before collecting experience and train mode before each update, so a
    run with an update every few steps walks the module tree twice per few steps. For a
    modeless network (:func:`require_modeless`) the mode changes nothing but the time; the
    modules keep the mode they were built in (train).
    """

    def set_training_mode(mode: bool) -> None:
        policy.training = mode

    policy.set_training_mode = set_training_mode  # type: ignore[method-assign]


def soft_update(params: list[th.Tensor], targets: list[th.Tensor], tau: float) -> None:
    """SB3's ``polyak_update`` (target ← (1 − τ) target + τ param, in place) on tensors listed
    once, in two ``torch._foreach`` kernels instead of two per tensor."""
    if not targets:
        return
    with th.no_grad():
        th._foreach_mul_(targets, 1.0 - tau)
        th._foreach_add_(targets, params, alpha=tau)


def tensors(parameters: Iterable[th.Tensor]) -> list[th.Tensor]:
    """The tensors of ``parameters`` (an iterator of parameters or buffers), listed once."""
    return [p.data for p in parameters]


class LeanActorCritic:
    """A mixin for SB3's TD3 and DDPG (put it first among the bases): exploratory actions from
    the actor without ``predict``, no mode switches, and SB3's TD3 update with the
    targets soft-updated by :func:`soft_update`. DDPG and TD3 take only a ``Box`` action space.

    The update also keeps one row of Q statistics per ``train`` call in ``q_stats`` (what
    Cimurs' TD3 writes to TensorBoard; not saved with the model): ``updates`` (gradient steps
    so far), ``gradient_steps`` (in this call), ``q_avg`` (mean of the batch-mean TD targets),
    ``q_max`` (largest target seen in the call) and ``loss`` (mean critic loss).
    """

    q_stats: list[dict[str, float]]
    gradient_ratio: float = 1.0
    """Gradient steps per environment step: a ``train`` call asked for n steps (the episode's
    length when training after each episode) runs ``max(1, round(gradient_ratio * n))``."""

    # set by the algorithm (TD3 or DDPG) this is mixed into
    actor: Any
    critic: Any
    actor_target: Any
    critic_target: Any
    actor_batch_norm_stats: list[th.Tensor]
    actor_batch_norm_stats_target: list[th.Tensor]
    critic_batch_norm_stats: list[th.Tensor]
    critic_batch_norm_stats_target: list[th.Tensor]
    policy: Any
    tau: float

    def _setup_model(self) -> None:
        super()._setup_model()  # type: ignore[misc]
        who = type(self).__name__
        require_modeless(self.actor, self.observation_space, who)  # type: ignore[attr-defined]
        require_modeless(self.critic, self.observation_space, who)  # type: ignore[attr-defined]
        skip_mode_switches(self.policy)
        self.q_stats = []
        self._target_pairs = [
            (tensors(self.critic.parameters()), tensors(self.critic_target.parameters())),
            (tensors(self.actor.parameters()), tensors(self.actor_target.parameters())),
        ]

    def _excluded_save_params(self) -> list[str]:
        return [*super()._excluded_save_params(), "q_stats", "_target_pairs"]  # type: ignore[misc]

    def soft_update_targets(self) -> None:
        """SB3's soft update of both targets (τ) after a delayed actor update. There are no
        batch-norm statistics to copy (:func:`require_modeless`)."""
        for params, targets in self._target_pairs:
            soft_update(params, targets, self.tau)

    def train(self, gradient_steps: int, batch_size: int = 100) -> None:
        """SB3's ``TD3.train`` (DDPG's too: one critic, no target noise, no delay), step for
        step, with :meth:`soft_update_targets` and a row of ``q_stats``. With ``n_steps`` > 1
        (SB3's ``NStepReplayBuffer``) a target sums the next k <= n rewards,
        y = sum_{i<k} g^i r_i + g^k (1 - done) min Q', k stopping early at an episode's end."""
        if gradient_steps > 0 and self.gradient_ratio != 1.0:
            gradient_steps = max(1, round(self.gradient_ratio * gradient_steps))
        self.policy.set_training_mode(True)
        self._update_learning_rate([self.actor.optimizer, self.critic.optimizer])  # type: ignore[attr-defined]
        actor_losses, critic_losses, q_means = [], [], []
        q_max = -np.inf
        for _ in range(gradient_steps):
            self._n_updates += 1  # type: ignore[attr-defined]
            data = self.replay_buffer.sample(batch_size, env=self._vec_normalize_env)  # type: ignore[attr-defined]
            discounts = data.discounts if data.discounts is not None else self.gamma  # type: ignore[attr-defined]
            with th.no_grad():
                noise = data.actions.clone().data.normal_(0, self.target_policy_noise)  # type: ignore[attr-defined]
                noise = noise.clamp(-self.target_noise_clip, self.target_noise_clip)  # type: ignore[attr-defined]
                next_actions = (self.actor_target(data.next_observations) + noise).clamp(-1, 1)
                next_q = th.cat(self.critic_target(data.next_observations, next_actions), dim=1)
                next_q, _ = th.min(next_q, dim=1, keepdim=True)
                target = data.rewards + (1 - data.dones) * discounts * next_q
            q_means.append(float(target.mean()))
            q_max = max(q_max, float(target.max()))
            current = self.critic(data.observations, data.actions)
            critic_loss = sum(F.mse_loss(q, target) for q in current)
            assert isinstance(critic_loss, th.Tensor)
            critic_losses.append(critic_loss.item())
            self.critic.optimizer.zero_grad()
            critic_loss.backward()
            self.critic.optimizer.step()
            if self._n_updates % self.policy_delay == 0:  # type: ignore[attr-defined]
                actor_loss = -self.critic.q1_forward(
                    data.observations, self.actor(data.observations)
                ).mean()
                actor_losses.append(actor_loss.item())
                self.actor.optimizer.zero_grad()
                actor_loss.backward()
                self.actor.optimizer.step()
                self.soft_update_targets()
        if gradient_steps > 0:
            self.q_stats.append(
                {
                    "updates": self._n_updates,  # type: ignore[attr-defined]
                    "gradient_steps": gradient_steps,
                    "q_avg": float(np.mean(q_means)),
                    "q_max": q_max,
                    "loss": float(np.mean(critic_losses)),
                }
            )
        logger = self.logger  # type: ignore[attr-defined]
        logger.record("train/n_updates", self._n_updates, exclude="tensorboard")  # type: ignore[attr-defined]
        if actor_losses:
            logger.record("train/actor_loss", np.mean(actor_losses))
        if critic_losses:
            logger.record("train/critic_loss", np.mean(critic_losses))

    def _sample_action(
        self,
        learning_starts: int,
        action_noise: ActionNoise | None = None,
        n_envs: int = 1,
    ) -> tuple[np.ndarray, np.ndarray]:
        if self.num_timesteps < learning_starts:  # type: ignore[attr-defined]
            # warm-up: uniform random actions, as SB3
            return super()._sample_action(learning_starts, action_noise, n_envs)  # type: ignore[misc]
        obs: Any = self._last_obs  # type: ignore[attr-defined]
        assert obs is not None, "self._last_obs was not set"
        with th.no_grad():
            actor_out = self.actor(th.as_tensor(obs, device=self.policy.device).float())
        space = self.action_space  # type: ignore[attr-defined]
        actions = actor_out.cpu().numpy().reshape((-1, *space.shape))
        if self.policy.squash_output:  # what predict returns: a tanh actor's rescaled output
            unscaled = self.policy.unscale_action(actions)
        else:
            unscaled = np.clip(actions, space.low, space.high)
        # from here on exactly SB3's _sample_action for a Box space
        scaled = self.policy.scale_action(unscaled)
        if action_noise is not None:
            scaled = np.clip(scaled + action_noise(), -1, 1)
        return self.policy.unscale_action(scaled), scaled


class LeanDQNMixin:
    """A mixin for SB3's DQN (put it first among the bases): ε-greedy actions from the Q
    network without ``predict`` (the same draws from NumPy's global generator, in the same
    order, as ``DQN.predict``), and no mode switches."""

    policy: Any
    exploration_rate: float

    def _setup_model(self) -> None:
        super()._setup_model()  # type: ignore[misc]
        require_modeless(self.policy, self.observation_space, type(self).__name__)  # type: ignore[attr-defined]
        skip_mode_switches(self.policy)

    def _sample_action(
        self,
        learning_starts: int,
        action_noise: ActionNoise | None = None,
        n_envs: int = 1,
    ) -> tuple[np.ndarray, np.ndarray]:
        if self.num_timesteps < learning_starts:  # type: ignore[attr-defined]
            return super()._sample_action(learning_starts, action_noise, n_envs)  # type: ignore[misc]
        obs: Any = self._last_obs  # type: ignore[attr-defined]
        assert obs is not None, "self._last_obs was not set"
        space = self.action_space  # type: ignore[attr-defined]
        # DQN.predict's draw from NumPy's global generator, then its samples
        if np.random.rand() < self.exploration_rate:  # noqa: NPY002
            action = np.array([space.sample() for _ in range(obs.shape[0])])
        else:
            with th.no_grad():
                greedy = self.policy.q_net._predict(th.as_tensor(obs, device=self.policy.device))
            action = greedy.cpu().numpy().reshape((-1, *space.shape))
        return action, action
