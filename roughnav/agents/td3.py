"""TD3 with the training statistics Júnior et al. plot (Figs. 6–8), as an SB3 subclass.

stable-baselines3's :class:`~stable_baselines3.TD3` already is the algorithm of the paper
(Fujimoto et al. 2018: clipped double Q, eq. 6; delayed policy updates; target policy
smoothing; the critic loss of eq. 9 summed over the twin critics, the actor loss of eq. 8).
:class:`QStatTD3` differs only in recording, for every call of ``train`` (one per episode when
``train_freq=(1, "episode")`` and ``gradient_steps=-1``, as in Cimurs' code), what Cimurs'
``train`` writes to TensorBoard: the mean and the maximum of the TD targets y over the
call's batches (``q_avg``, ``q_max``: Cimurs' ``av_Q`` and ``max_Q``) and the mean critic loss
(``loss``: Cimurs' ``av_loss``). With ``n_steps`` > 1 (SB3's ``NStepReplayBuffer``) a target
sums the next k ≤ n rewards, y = Σ_{i<k} γ^i r_i + γ^k (1 − done) min Q', k stopping early at
an episode's end.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import torch as th
import torch.nn.functional as F
from stable_baselines3 import TD3
from stable_baselines3.common.utils import polyak_update


class NearObstacleExploration:
    """Cimurs' ``random_near_obstacle`` rule: when an obstacle is close ahead, now and then
    replace the policy for a while by one random turn rate at full reverse.

    With probability ``probability`` per step, when the smallest of the observation's
    ``front`` entries (normalised ranges) times ``scale`` is below ``distance`` and no random
    spell is running, a spell of ``steps`` (uniform in [low, high)) steps starts with the
    action (−1, u), u ~ U(−1, 1): reverse at full speed while turning. Cimurs' values: 0.15,
    0.6 m (0.25 m beyond his 0.35 m collision distance), 8-15 steps, the front lasers.
    Draws from its own seeded generator.
    """

    def __init__(
        self,
        front: slice,
        scale: float,
        distance: float,
        probability: float = 0.15,
        steps: tuple[int, int] = (8, 15),
        seed: int = 0,
    ) -> None:
        self.front, self.scale, self.distance = front, scale, distance
        self.probability, self.steps = probability, steps
        self.remaining = 0
        self.action = np.zeros(2, dtype=np.float32)
        self._rng = np.random.default_rng(seed)

    def __call__(self, obs: np.ndarray) -> np.ndarray | None:
        """The action to take instead of the policy's for observation ``obs``, or None."""
        near = float(np.min(obs[self.front])) * self.scale < self.distance
        if self.remaining < 1 and near and self._rng.random() < self.probability:
            self.remaining = int(self._rng.integers(*self.steps))
            self.action = np.array([-1.0, self._rng.uniform(-1.0, 1.0)], dtype=np.float32)
        if self.remaining > 0:
            self.remaining -= 1
            return self.action.copy()
        return None


class QStatTD3(TD3):
    """SB3's TD3, keeping one row of Q statistics per ``train`` call in ``q_stats``.

    Each row: ``updates`` (gradient steps so far), ``gradient_steps`` (in this call),
    ``q_avg`` (mean of the batch-mean targets), ``q_max`` (largest target seen in the call)
    and ``loss`` (mean critic loss). ``q_stats`` is not saved with the model. With
    ``near_obstacle`` set (a :class:`NearObstacleExploration`), its spells replace the noisy
    policy's actions while collecting experience (one env).
    """

    q_stats: list[dict[str, float]]
    near_obstacle: NearObstacleExploration | None = None
    gradient_ratio: float = 1.0
    """Gradient steps per environment step: a ``train`` call asked for n steps (the episode's
    length) runs ``max(1, round(gradient_ratio * n))``. Cimurs: 1."""

    def _setup_model(self) -> None:
        super()._setup_model()
        self.q_stats = []

    def _excluded_save_params(self) -> list[str]:
        return [*super()._excluded_save_params(), "q_stats", "near_obstacle"]

    def _sample_action(
        self, learning_starts: int, action_noise: Any = None, n_envs: int = 1
    ) -> tuple[np.ndarray, np.ndarray]:
        action, buffer_action = super()._sample_action(learning_starts, action_noise, n_envs)
        if self.near_obstacle is not None and self._last_obs is not None:
            override = self.near_obstacle(np.asarray(self._last_obs)[0])
            if override is not None:  # the action space is [-1, 1]: scaled = unscaled
                buffer_action = override[None].copy()
                action = self.policy.unscale_action(buffer_action)
        return action, buffer_action

    def train(self, gradient_steps: int, batch_size: int = 100) -> None:
        if gradient_steps > 0 and self.gradient_ratio != 1.0:
            gradient_steps = max(1, round(self.gradient_ratio * gradient_steps))
        self.policy.set_training_mode(True)
        self._update_learning_rate([self.actor.optimizer, self.critic.optimizer])
        actor_losses, critic_losses, q_means = [], [], []
        q_max = -np.inf
        for _ in range(gradient_steps):
            self._n_updates += 1
            data = self.replay_buffer.sample(batch_size, env=self._vec_normalize_env)  # type: ignore[union-attr]
            discounts = data.discounts if data.discounts is not None else self.gamma
            with th.no_grad():
                noise = data.actions.clone().data.normal_(0, self.target_policy_noise)
                noise = noise.clamp(-self.target_noise_clip, self.target_noise_clip)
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
            if self._n_updates % self.policy_delay == 0:
                actor_loss = -self.critic.q1_forward(
                    data.observations, self.actor(data.observations)
                ).mean()
                actor_losses.append(actor_loss.item())
                self.actor.optimizer.zero_grad()
                actor_loss.backward()
                self.actor.optimizer.step()
                polyak_update(self.critic.parameters(), self.critic_target.parameters(), self.tau)
                polyak_update(self.actor.parameters(), self.actor_target.parameters(), self.tau)
                polyak_update(
                    self.critic_batch_norm_stats, self.critic_batch_norm_stats_target, 1.0
                )
                polyak_update(self.actor_batch_norm_stats, self.actor_batch_norm_stats_target, 1.0)
        if gradient_steps > 0:
            self.q_stats.append(
                {
                    "updates": self._n_updates,
                    "gradient_steps": gradient_steps,
                    "q_avg": float(np.mean(q_means)),
                    "q_max": q_max,
                    "loss": float(np.mean(critic_losses)),
                }
            )
        self.logger.record("train/n_updates", self._n_updates, exclude="tensorboard")
        if actor_losses:
            self.logger.record("train/actor_loss", np.mean(actor_losses))
        if critic_losses:
            self.logger.record("train/critic_loss", np.mean(critic_losses))
