"""Config of the runner's example notebook: a random policy rolled out on a toy env.

It is not a paper: it exists so that the whole path (papermill, results folder, run.json,
summary) is exercised end to end until the paper notebooks replace it.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, ClassVar

from roughnav.config import PaperConfig, param

if TYPE_CHECKING:
    import pandas as pd


@dataclass(frozen=True)
class ExampleRolloutConfig(PaperConfig):
    """A uniformly random policy on a gymnasium classic-control env."""

    env_id: str = param(
        "CartPole-v1",
        "gymnasium id of the env that is rolled out",
        "our choice: a toy env that needs nothing but gymnasium",
        choices=("CartPole-v1", "MountainCar-v0", "Acrobot-v1", "Pendulum-v1"),
    )
    episodes: int = param(200, "episodes rolled out per seed", "our choice", budget=True)

    PROFILES: ClassVar = {
        "smoke": {"episodes": 5, "seeds": (0,)},
        "quick": {"episodes": 50, "seeds": (0, 1, 2)},
        "paper": {},
    }
    HEADLINE: ClassVar[str] = "mean_return"


def rollout(config: ExampleRolloutConfig) -> pd.DataFrame:
    """Roll out a uniformly random policy; one row per (seed, episode) with return and length.

    The env and its action space are both seeded from the run's seed, so the same seed gives
    the same table.
    """
    import gymnasium as gym
    import pandas as pd

    rows = []
    for seed in config.seeds:
        env = gym.make(config.env_id)
        env.action_space.seed(seed)
        for episode in range(config.episodes):
            env.reset(seed=seed * 1_000_003 + episode)
            total, length, done = 0.0, 0, False
            while not done:
                _, reward, terminated, truncated, _ = env.step(env.action_space.sample())
                total += float(reward)
                length += 1
                done = terminated or truncated
            rows.append({"seed": seed, "episode": episode, "return": total, "length": length})
        env.close()
    return pd.DataFrame(rows)
