"""The controllers of the paper: the planners over a terrain model, and the baselines.

* :class:`TerrainScorer` -- a :data:`~roughnav.agents.kshooting.Scorer` over a
  :class:`~roughnav.models.terrain.TerrainModel`: the expected class reward over the horizon
  (Sec. III-B), minus ``goal_weight`` times the predicted distance to the actions that reached
  the goal for a goal-conditioned model (Sec. III-E); every sequence of a step scored in one
  forward pass.
* :func:`planner` -- K-shooting MPC (:class:`~roughnav.agents.kshooting.KShootingMPC`) on it.
* :class:`RandomSteering` -- the paper's "random" row: uniform steering every step.
* :class:`GoalOnly` -- steers at the waypoint and ignores the terrain.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any, Self

import numpy as np
import torch

from roughnav.agents.kshooting import KShootingMPC, random_sequences
from roughnav.models.terrain import TerrainModel, expected_class

KEEP = 0.75
"""Random steering, driven and planned: each step keeps the previous steering with this
probability, else draws a new one uniformly (held about 4 steps, 1.3 s, on average). The paper
does not say how its random actions are drawn; independent uniform steering every 1/3 s
jitters in place, so that neither the data nor the candidates hold a turn (measured while
building the notebook: a terrain model fitted on such data scored 64 such candidates within
0.23 of each other, on a scale of 8)."""


class TerrainScorer:
    """``score(obs, sequences)``: for ``K`` steering sequences ``(K, H)``, minus the expected
    class summed over the horizon, minus ``goal_weight`` times the summed predicted distance
    (goal-conditioned models only). Higher is better."""

    def __init__(self, model: TerrainModel, goal_weight: float = 1.0) -> None:
        self.model = model.eval()
        self.goal_weight = float(goal_weight)

    @torch.no_grad()
    def __call__(self, obs: dict[str, np.ndarray], sequences: np.ndarray) -> np.ndarray:
        images = torch.as_tensor(obs["image"][None])
        goal = torch.as_tensor(obs["goal"][None]) if self.model.shape.goal else None
        logits, distance = self.model.predict(
            self.model.encode(images, goal), torch.as_tensor(sequences)
        )
        score = -expected_class(logits).sum(1)
        if distance is not None:
            score = score - self.goal_weight * distance.sum(1)
        return score.numpy()

    def save(self, path: Path) -> None:
        self.model.save(path)
        Path(f"{path}.weight").write_text(repr(self.goal_weight))

    @classmethod
    def load(cls, path: Path) -> Self:
        weight = Path(f"{path}.weight")
        return cls(TerrainModel.load(path), float(weight.read_text()) if weight.exists() else 1.0)


def planner(model: TerrainModel, k: int, goal_weight: float, seed: int) -> KShootingMPC:
    """K-shooting MPC over ``model``'s horizon, its candidates drawn with :data:`KEEP`."""
    return KShootingMPC(TerrainScorer(model, goal_weight), k, model.shape.horizon, seed, KEEP)


class RandomSteering:
    """Random steering from its own seeded generator: the previous steering kept with
    probability :data:`KEEP`, else a new one uniform in [-1, 1] (the planner's candidates,
    driven)."""

    def __init__(self, seed: int = 0) -> None:
        self.seed = int(seed)
        self.reset()

    def reset(self) -> None:
        self.rng = np.random.default_rng(self.seed)
        self.last: np.ndarray | None = None

    def act(self, obs: Any) -> np.ndarray:
        fresh = random_sequences(self.rng, 1, 1, 0.0)[0]
        if self.last is not None and self.rng.random() < KEEP:
            fresh = self.last
        self.last = fresh
        return fresh.copy()

    def save(self, path: Path) -> None:
        Path(path).write_text(repr(self.seed))

    @classmethod
    def load(cls, path: Path) -> Self:
        return cls(int(Path(path).read_text()))


class GoalOnly:
    """Steer at the waypoint: steering = bearing / full lock (``max_steer``, rad: the
    vehicle's, ``env.robot.max_steer``), clipped; the terrain unseen."""

    def __init__(self, max_steer: float) -> None:
        if not max_steer > 0.0:
            raise ValueError(f"max_steer: must be positive, got {max_steer!r}")
        self.max_steer = float(max_steer)

    def reset(self) -> None:
        """Memoryless."""

    def act(self, obs: dict[str, np.ndarray]) -> np.ndarray:
        gx, gy = (float(v) for v in obs["goal"])
        bearing = math.atan2(gy, gx)
        return np.array([np.clip(bearing / self.max_steer, -1.0, 1.0)], dtype=np.float32)

    def save(self, path: Path) -> None:
        Path(path).write_text(repr(self.max_steer))

    @classmethod
    def load(cls, path: Path) -> Self:
        return cls(float(Path(path).read_text()))
