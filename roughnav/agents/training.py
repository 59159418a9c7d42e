"""What every stable-baselines3 trainer of the book shares: the episode log and the run's end.

:class:`EpisodeLogger` collects one row per finished training episode and reports steps to the
run's progress counter; :func:`finish_run` saves the model and the log where the run's
artifacts go and returns the run's summary.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

import pandas as pd
from stable_baselines3.common.base_class import BaseAlgorithm
from stable_baselines3.common.callbacks import BaseCallback

from roughnav.paths import EPISODES_FILE, MODEL_FILE


class EpisodeLogger(BaseCallback):
    """One row per finished episode: ``timestep``, ``return``, ``length``, then the columns
    :meth:`episode_row` adds; every ``report_every`` steps the steps taken go to ``progress``.

    Subclass it (or pass ``row``) for a paper's columns; :meth:`on_env_step` sees every
    step's ``info`` to accumulate per-episode counts, :meth:`end_episode` clears them.

    Args:
        progress: the run's progress counter (``progress(n)`` adds n steps).
        row: ``row(info) -> dict`` of the extra columns of an episode that just ended.
        report_every: steps between progress reports.
        first_column: an optional ``(name, value)`` column put before ``return`` (a stage).
    """

    def __init__(
        self,
        progress: Callable[[int], None],
        row: Callable[[Mapping[str, Any]], dict[str, Any]] | None = None,
        report_every: int = 250,
        first_column: tuple[str, Any] | None = None,
    ) -> None:
        super().__init__()
        self.progress = progress
        self.row = row
        self.report_every = report_every
        self.first_column = first_column
        self.rows: list[dict[str, Any]] = []
        self.ret = 0.0
        self.reported = 0

    def on_env_step(self, info: Mapping[str, Any]) -> None:
        """Accumulate what an episode's row needs from one step (nothing by default)."""

    def episode_row(self, info: Mapping[str, Any]) -> dict[str, Any]:
        """The extra columns of the episode that just ended."""
        return self.row(info) if self.row is not None else {}

    def end_episode(self) -> None:
        """Clear what :meth:`on_env_step` accumulated."""

    def _on_step(self) -> bool:
        info, done = self.locals["infos"][0], self.locals["dones"][0]
        self.ret += float(self.locals["rewards"][0])
        self.on_env_step(info)
        if done:
            head: dict[str, Any] = {"timestep": self.num_timesteps}
            if self.first_column is not None:
                head[self.first_column[0]] = self.first_column[1]
            head["return"] = self.ret
            head["length"] = info["episode"]["l"] if "episode" in info else 0
            self.rows.append({**head, **self.episode_row(info)})
            self.ret = 0.0
            self.end_episode()
        if self.num_timesteps - self.reported >= self.report_every:
            self.flush()
        return True

    def flush(self) -> None:
        """Report the steps not yet reported (call after ``learn`` returns)."""
        self.progress(self.num_timesteps - self.reported)
        self.reported = self.num_timesteps


def actor_critic_kwargs(net_arch: Sequence[int]) -> dict[str, Any]:
    """SB3 ``policy_kwargs`` of an off-policy actor-critic (DDPG, TD3): the same hidden layers
    for the actor and for each critic, and Adam fused into one kernel per update (on this CPU a
    128-128 TD3 gradient step takes 2.2 ms so, 2.6-2.8 ms unfused)."""
    return {
        "net_arch": {"pi": list(net_arch), "qf": list(net_arch)},
        "optimizer_kwargs": {"fused": True},
    }


def finish_run(
    model: BaseAlgorithm,
    out_dir: Path,
    rows: Sequence[Mapping[str, Any]],
    columns: Sequence[str] | None = None,
    summary: Callable[[pd.DataFrame], Mapping[str, Any]] | None = None,
) -> tuple[pd.DataFrame, dict[str, Any]]:
    """Save ``model`` and the episode log (``rows`` in ``columns`` order) into ``out_dir``;
    return the log and the run's summary: episodes, device, and ``summary(log)``."""
    model.save(out_dir / MODEL_FILE)
    episodes = pd.DataFrame(list(rows), columns=list(columns) if columns is not None else None)
    episodes.to_csv(out_dir / EPISODES_FILE, index=False)
    extra = dict(summary(episodes)) if summary is not None else {}
    return episodes, {"episodes": len(episodes), "device": str(model.device), **extra}
