"""The one interface every evaluation drives: :class:`Policy`.

A policy maps an observation to an action and may carry state across the steps of an episode
(an LSTM's hidden state, a planner's warm start): evaluation calls :meth:`Policy.reset` at the
start of every episode and :meth:`Policy.act` at every step. SB3 models (:class:`SB3Policy`),
a recurrent actor-critic and a model-predictive planner all satisfy it, so a paper's episode
loop drives any learner the same way.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any, Protocol, Self, runtime_checkable

import numpy as np
import torch as th
from stable_baselines3.common.base_class import BaseAlgorithm


@runtime_checkable
class Policy(Protocol):
    """What evaluation needs of a learner: reset its episode state, act, save and load."""

    def reset(self) -> None:
        """Start a new episode: clear recurrent state (a no-op for memoryless policies)."""

    def act(self, obs: Any) -> Any:
        """The action for observation ``obs`` (deterministic: evaluation, not exploration)."""

    def save(self, path: Path) -> None:
        """Write the policy to ``path``."""

    @classmethod
    def load(cls, path: Path) -> Self:
        """The policy saved at ``path``, on the CPU."""


class SB3Policy:
    """A stable-baselines3 model as a :class:`Policy`: its deterministic ``predict``.

    Args:
        model: the trained model.
        act_fn: how an observation becomes an action, if not ``model.predict(obs,
            deterministic=True)`` (e.g. argmax of the Q-network without ``predict``'s
            preprocessing, or the actor with a speed floor).
    """

    algorithm: type[BaseAlgorithm] = BaseAlgorithm

    def __init__(self, model: BaseAlgorithm, act_fn: Callable[[Any], Any] | None = None) -> None:
        self.model = model
        self._act = act_fn

    def reset(self) -> None:
        """Memoryless: nothing to reset."""

    def act(self, obs: Any) -> Any:
        if self._act is not None:
            return self._act(obs)
        action, _ = self.model.predict(obs, deterministic=True)
        return action

    def save(self, path: Path) -> None:
        self.model.save(path)

    @classmethod
    def load(cls, path: Path) -> Self:
        return cls(cls.algorithm.load(path, device="cpu"))


def greedy_q_action(model: BaseAlgorithm) -> Callable[[np.ndarray], int]:
    """argmax_a Q(s, a) of a DQN-family model as a plain function (no exploration)."""
    q_net = model.q_net  # type: ignore[attr-defined]
    q_net.set_training_mode(False)

    def act(obs: np.ndarray) -> int:
        with th.no_grad():
            q = q_net(th.as_tensor(obs, dtype=th.float32).unsqueeze(0))
        return int(q.argmax(dim=1).item())

    return act


class FunctionPolicy:
    """A plain memoryless function of the observation as a :class:`Policy` (scripted
    baselines and oracles); it cannot be saved, since it is code, not weights."""

    def __init__(self, fn: Callable[[Any], Any]) -> None:
        self.fn = fn

    def reset(self) -> None:
        """Memoryless: nothing to reset."""

    def act(self, obs: Any) -> Any:
        return self.fn(obs)

    def save(self, path: Path) -> None:
        raise TypeError("a FunctionPolicy is code, not weights: there is nothing to save")

    @classmethod
    def load(cls, path: Path) -> Self:
        raise TypeError("a FunctionPolicy is code, not weights: there is nothing to load")
