"""TD3 with the training statistics Júnior et al. plot (Figs. 6–8), as an SB3 subclass.

stable-baselines3's :class:`~stable_baselines3.TD3` already is the algorithm of the paper
(Fujimoto et al. 2018: clipped double Q, eq. 6; delayed policy updates; target policy
smoothing; the critic loss of eq. 9 summed over the twin critics, the actor loss of eq. 8).
:class:`QStatTD3` runs its update through :class:`~roughnav.agents.lean.LeanActorCritic` (the
same numbers, less bookkeeping), which records, for every call of ``train`` (one per episode
when ``train_freq=(1, "episode")`` and ``gradient_steps=-1``, as in Cimurs' code), what
Cimurs' ``train`` writes to TensorBoard: the mean and the maximum of the TD targets y over the
call's batches (``q_avg``, ``q_max``: Cimurs' ``av_Q`` and ``max_Q``) and the mean critic loss
(``loss``: Cimurs' ``av_loss``). With ``n_steps`` > 1 (SB3's ``NStepReplayBuffer``) a target
sums the next k ≤ n rewards, y = Σ_{i<k} γ^i r_i + γ^k (1 − done) min Q', k stopping early at
an episode's end.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from stable_baselines3 import TD3

from roughnav.agents.lean import LeanActorCritic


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


class QStatTD3(LeanActorCritic, TD3):
    """SB3's TD3 through :class:`~roughnav.agents.lean.LeanActorCritic`: the same update, with
    one row of Q statistics per ``train`` call in ``q_stats`` and ``gradient_ratio`` gradient
    steps per environment step. With ``near_obstacle`` set (a
    :class:`NearObstacleExploration`), its spells replace the noisy policy's actions while
    collecting experience (one env).
    """

    near_obstacle: NearObstacleExploration | None = None

    def _excluded_save_params(self) -> list[str]:
        return [*super()._excluded_save_params(), "near_obstacle"]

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
