"""DQN with its TD errors logged, and Double DQN, as small stable-baselines3 subclasses.

stable-baselines3's :class:`~stable_baselines3.DQN` bootstraps from the target network's own
maximum, ``y = r + gamma (1 - done) max_a' Q_target(s', a')``. Double DQN (van Hasselt et al.,
AAAI 2016; Lee & Yusuf eq. 3 and Algorithm 1 line 18) lets the online network choose the next
action and the target network value it, ``y = r + gamma (1 - done) Q_target(s',
argmax_a' Q(s', a'))``. Both classes here share one ``train`` that differs from SB3's only in
that choice (:meth:`TdLoggingDQN.next_state_values`) and in keeping the mean absolute TD error
of every gradient step (the paper's Figs. 13 and 16 plot the TD error).

:class:`DuelingDQNPolicy` is SB3's DQN policy with Stable Baselines 2's dueling head (Wang et
al., ICML 2016), SB2's default, which the paper kept: Q(s, a) = V(s) + A(s, a) - mean_a' A(s,
a'), the value and the advantage each from its own stack of the hidden layers, as SB2 builds
them.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import torch as th
import torch.nn.functional as F
from stable_baselines3 import DQN
from stable_baselines3.common.torch_layers import create_mlp
from stable_baselines3.dqn.policies import DQNPolicy, QNetwork

from roughnav.agents.lean import LeanDQNMixin


class DuelingQNetwork(QNetwork):
    """SB3's Q-network with SB2's dueling head: ``q_net`` (SB3's MLP, the hidden layers then
    one output per action) is the advantage stream, ``value_net`` (the same hidden layers, its
    own weights, then one output) the value stream, and Q = V + A - mean(A) over the actions.
    """

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        value = create_mlp(self.features_dim, 1, self.net_arch, self.activation_fn)
        self.value_net = th.nn.Sequential(*value)

    def forward(self, obs: th.Tensor) -> th.Tensor:  # type: ignore[override]
        """Q-values, shape (batch, actions): V(s) + A(s, a) - mean_a' A(s, a')."""
        features = self.extract_features(obs, self.features_extractor)
        advantages = self.q_net(features)
        return self.value_net(features) + advantages - advantages.mean(dim=1, keepdim=True)


class DuelingDQNPolicy(DQNPolicy):
    """SB3's DQN policy (online and target networks) with :class:`DuelingQNetwork`s; pass it as
    the policy of :class:`TdLoggingDQN` or :class:`DoubleDQN`."""

    def make_q_net(self) -> QNetwork:
        net_args = self._update_features_extractor(self.net_args, features_extractor=None)
        return DuelingQNetwork(**net_args).to(self.device)


class TdLoggingDQN(LeanDQNMixin, DQN):
    """SB3's DQN, recording ``|y - Q(s, a)|`` averaged over each batch in ``td_errors``;
    ε-greedy actions without ``predict`` (:class:`~roughnav.agents.lean.LeanDQNMixin`: the
    same numbers, less time)."""

    td_errors: list[float]

    def __init__(self, *args: Any, reward_scale: float = 1.0, **kwargs: Any) -> None:
        """SB3's DQN arguments, and ``reward_scale``: the factor the targets apply to the
        stored rewards (so the Q-values are in scaled units; the logged TD errors are divided
        back into reward units). 1 leaves SB3's numbers unchanged."""
        if not reward_scale > 0:
            raise ValueError(f"reward_scale must be > 0, got {reward_scale!r}")
        self.reward_scale = float(reward_scale)
        super().__init__(*args, **kwargs)

    def _setup_model(self) -> None:
        super()._setup_model()
        self.td_errors = []

    def _excluded_save_params(self) -> list[str]:
        return [*super()._excluded_save_params(), "td_errors"]

    def next_state_values(self, next_observations: th.Tensor) -> th.Tensor:
        """max_a' Q_target(s', a'), shape (batch, 1): the DQN bootstrap."""
        return self.q_net_target(next_observations).max(dim=1, keepdim=True).values

    def td_targets(
        self, rewards: th.Tensor, dones: th.Tensor, next_observations: th.Tensor, discounts: float
    ) -> th.Tensor:
        """y = r + gamma (1 - done) V(s'), shape (batch, 1), with V from
        :meth:`next_state_values`."""
        with th.no_grad():
            scaled = rewards if self.reward_scale == 1.0 else rewards * self.reward_scale
            return scaled + (1 - dones) * discounts * self.next_state_values(next_observations)

    def train(self, gradient_steps: int, batch_size: int = 100) -> None:
        self.policy.set_training_mode(True)
        self._update_learning_rate(self.policy.optimizer)
        losses = []
        for _ in range(gradient_steps):
            data = self.replay_buffer.sample(batch_size, env=self._vec_normalize_env)  # type: ignore[union-attr]
            discounts = data.discounts if data.discounts is not None else self.gamma
            target = self.td_targets(data.rewards, data.dones, data.next_observations, discounts)
            current = th.gather(self.q_net(data.observations), dim=1, index=data.actions.long())
            loss = F.smooth_l1_loss(current, target)
            losses.append(loss.item())
            td = float((target - current).abs().mean().item())
            self.td_errors.append(td / self.reward_scale)
            self.policy.optimizer.zero_grad()
            loss.backward()
            th.nn.utils.clip_grad_norm_(self.policy.parameters(), self.max_grad_norm)
            self.policy.optimizer.step()
        self._n_updates += gradient_steps
        self.logger.record("train/n_updates", self._n_updates, exclude="tensorboard")
        self.logger.record("train/loss", np.mean(losses))


class DoubleDQN(TdLoggingDQN):
    """Double DQN: the online network selects the next action, the target network values it."""

    def next_state_values(self, next_observations: th.Tensor) -> th.Tensor:
        """Q_target(s', argmax_a' Q(s', a')), shape (batch, 1)."""
        best = self.q_net(next_observations).argmax(dim=1, keepdim=True)
        return th.gather(self.q_net_target(next_observations), dim=1, index=best)
