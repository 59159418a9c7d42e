"""Randomised K-shooting model-predictive control (Manderson et al., Sec. III-B).

Every step :class:`KShootingMPC` draws ``K`` random sequences of ``H`` actions, scores them all
with one batched call of a scoring function (a learned model's predicted reward over the
horizon), applies the first action of the best, and plans again at the next step. The scorer
is any callable ``score(obs, sequences) -> scores``; the hindsight paper's comes from its
terrain model (:mod:`roughnav.models.terrain`), wired by the paper's package, so this planner
knows no model.
"""

from __future__ import annotations

import importlib
import json
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any, Self

import numpy as np

Scorer = Callable[[Any, np.ndarray], np.ndarray]
"""``score(obs, sequences (K, H) in [-1, 1]) -> (K,)``, higher is better."""


def random_sequences(rng: np.random.Generator, k: int, horizon: int, keep: float) -> np.ndarray:
    """``k`` random action sequences ``(k, horizon)`` float32 in [-1, 1]: the first action
    uniform, each later one the previous kept with probability ``keep``, else drawn anew
    (``keep`` 0: independent uniform actions; higher: longer held, piecewise-constant ones)."""
    _check_keep(keep)
    out = rng.uniform(-1.0, 1.0, (k, horizon)).astype(np.float32)
    held = rng.random((k, horizon)) < keep
    for i in range(1, horizon):
        out[:, i] = np.where(held[:, i], out[:, i - 1], out[:, i])
    return out


def _check_keep(keep: float) -> None:
    if not 0.0 <= keep < 1.0:
        raise ValueError(f"keep: must be in [0, 1), got {keep!r}")


class KShootingMPC:
    """A :class:`~roughnav.agents.policy.Policy` that plans by random shooting.

    Args:
        score: the scorer (see :data:`Scorer`).
        k: sequences drawn per step.
        horizon: actions per sequence.
        seed: the generator of the random sequences (reset by :meth:`reset`, so an episode's
            plans repeat for the same observations).
        keep: how the sequences are drawn (:func:`random_sequences`).

    After :meth:`act`, ``last_sequences`` ``(K, H)``, ``last_scores`` ``(K,)`` and
    ``last_plan_s`` (the wall time of the step's planning) describe the plan it chose from.
    """

    def __init__(
        self, score: Scorer, k: int, horizon: int, seed: int = 0, keep: float = 0.0
    ) -> None:
        if k < 1 or horizon < 1:
            raise ValueError(f"k and horizon: need >= 1, got {k!r}, {horizon!r}")
        _check_keep(keep)
        self.keep = float(keep)
        self.score = score
        self.k = int(k)
        self.horizon = int(horizon)
        self.seed = int(seed)
        self.rng = np.random.default_rng(self.seed)
        self.last_sequences = np.zeros((0, self.horizon), dtype=np.float32)
        self.last_scores = np.zeros(0)
        self.last_plan_s = 0.0

    def reset(self) -> None:
        self.rng = np.random.default_rng(self.seed)

    def act(self, obs: Any) -> np.ndarray:
        start = time.perf_counter()
        sequences = random_sequences(self.rng, self.k, self.horizon, self.keep)
        scores = np.asarray(self.score(obs, sequences), dtype=np.float64)
        if scores.shape != (self.k,):
            raise ValueError(f"score: returned shape {scores.shape}, need ({self.k},)")
        best = int(np.argmax(scores))
        self.last_sequences, self.last_scores = sequences, scores
        self.last_plan_s = time.perf_counter() - start
        return sequences[best, :1].copy()

    def save(self, path: Path) -> None:
        """The scorer to ``path`` (its own ``save``) and the planner's settings beside it
        (``<path>.mpc.json``, naming the scorer's class so that :meth:`load` rebuilds it)."""
        saver = getattr(self.score, "save", None)
        if saver is None:
            raise TypeError(f"{type(self.score).__name__} has no save(); it cannot be saved")
        saver(path)
        kind = type(self.score)
        settings = {
            "scorer": f"{kind.__module__}:{kind.__qualname__}",
            "k": self.k,
            "horizon": self.horizon,
            "seed": self.seed,
            "keep": self.keep,
        }
        _settings_path(path).write_text(json.dumps(settings, indent=1))

    @classmethod
    def load(cls, path: Path) -> Self:
        settings = json.loads(_settings_path(path).read_text())
        module, name = settings["scorer"].split(":")
        scorer = getattr(importlib.import_module(module), name).load(path)
        return cls(scorer, settings["k"], settings["horizon"], settings["seed"], settings["keep"])


def _settings_path(path: Path) -> Path:
    return Path(path).with_name(Path(path).name + ".mpc.json")
