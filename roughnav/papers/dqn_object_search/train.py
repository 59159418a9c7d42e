"""Training of dqn_object_search: one run per (agent, seed) on the search env.

Each run trains :class:`~roughnav.agents.dqn.TdLoggingDQN` (``dqn``) or
:class:`~roughnav.agents.dqn.DoubleDQN` (``ddqn``) with Table 2's values for ``total_steps``
and saves the model and one row per training episode (return, cans reached, collision,
detections, mean |TD error| of its gradient steps, epsilon).
"""

from __future__ import annotations

import functools
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import pandas as pd

import roughnav  # noqa: F401  (registers the envs)
from roughnav.agents.dqn import DoubleDQN, DuelingDQNPolicy, TdLoggingDQN
from roughnav.agents.training import EpisodeLogger, finish_run
from roughnav.config import ParameterError
from roughnav.devices import resolve_device
from roughnav.envs.object_search import CAMERA_MOUNT, AttemptLimit, SearchReading
from roughnav.experiment import Progress, RunSpec
from roughnav.papers.dqn_object_search.config import (
    AGENTS,
    DETECTORS,
    ENV_ID,
    DqnObjectSearchConfig,
    DqnParams,
)
from roughnav.sim.sensors import ColourDetector, GeometricDetector

EPISODE_COLUMNS = ("timestep", "return", "length", "goals", "collision", "detections",
                   "td_error", "epsilon")  # fmt: skip
"""The columns of a run's ``episodes.csv``."""


def run_specs(config: DqnObjectSearchConfig, root: Path) -> list[RunSpec]:
    """One training run per (agent, seed)."""
    return [
        RunSpec(agent, seed, DqnParams.of(config, agent), root, f"{__name__}:train")
        for agent in AGENTS
        for seed in config.seeds
    ]


def make_env(
    detector_noise: float,
    detector: str = "geometric",
    reading: SearchReading | None = None,
    solid: bool = True,
) -> gym.Env:
    """The search env under ``reading`` (default the registered one) with its time limit;
    ``detector`` geometric or pixel; ``solid=False`` the oracle's ghost robot."""
    if detector == "geometric":
        factory = functools.partial(GeometricDetector, mount=CAMERA_MOUNT, noise_std=detector_noise)
    elif detector == "pixel":
        factory = functools.partial(ColourDetector, mount=CAMERA_MOUNT)
    else:
        raise ValueError(f"detector: unknown {detector!r}; allowed: {', '.join(DETECTORS)}")
    reading = reading or SearchReading()
    env = gym.make(ENV_ID, detector=factory, reading=reading, solid=solid,
                   max_episode_steps=reading.max_episode_steps)  # fmt: skip
    return AttemptLimit(env) if reading.step_limit == "target" else env


def agent_class(agent: str) -> type[TdLoggingDQN]:
    """The learner of ``agent``: Double DQN for ``ddqn``, SB3's DQN target for ``dqn``."""
    if agent not in AGENTS:
        raise ParameterError("agent", f"unknown {agent!r}; allowed: {', '.join(AGENTS)}")
    return DoubleDQN if agent == "ddqn" else TdLoggingDQN


class SearchEpisodeLog(EpisodeLogger):
    """The episode log of the search: cans reached, collision, detections (goals assumed),
    the mean |TD error| of the gradient steps taken during the episode, and epsilon."""

    model: TdLoggingDQN

    def __init__(self, progress: Progress) -> None:
        super().__init__(progress, report_every=500)
        self.td_seen, self.detections = 0, 0

    def on_env_step(self, info: Mapping[str, Any]) -> None:
        self.detections += info["event"] == "assumed"

    def episode_row(self, info: Mapping[str, Any]) -> dict[str, Any]:
        td = self.model.td_errors[self.td_seen :]
        self.td_seen = len(self.model.td_errors)
        return {
            "goals": info["goals_reached"],
            "collision": bool(info["collision"]),
            "detections": self.detections,
            "td_error": float(np.mean(td)) if td else float("nan"),
            "epsilon": self.model.exploration_rate,
        }

    def end_episode(self) -> None:
        self.detections = 0


def _summary(episodes: pd.DataFrame) -> dict[str, float]:
    """The cans reached per episode over the last 100 training episodes."""
    last = episodes.tail(100)
    return {"final_goals_per_episode": float(last["goals"].mean()) if len(last) else 0.0}


def build_model(p: DqnParams, env: gym.Env, seed: int) -> TdLoggingDQN:
    """The learner of one run on ``env``: Table 2's values and the config's learner fields."""
    return agent_class(p.agent)(
        DuelingDQNPolicy if p.dueling else "MlpPolicy",
        env,
        learning_rate=p.learning_rate,
        # the buffer never holds more than the run's steps; a larger one changes nothing
        buffer_size=min(p.buffer_size, p.total_steps),
        # SB3 bootstraps a time-out unless told to store it as terminal (as SB2 did)
        replay_buffer_kwargs={"handle_timeout_termination": not p.timeouts_terminal},
        reward_scale=p.reward_scale,
        learning_starts=p.learning_starts,
        batch_size=p.batch_size,
        gamma=p.gamma,
        train_freq=p.train_freq,
        gradient_steps=1,
        target_update_interval=p.target_update_interval,
        exploration_fraction=p.exploration_fraction,
        exploration_initial_eps=p.exploration_initial_eps,
        exploration_final_eps=p.exploration_final_eps,
        # Adam fused into one kernel per update, as the actor-critics (agents.training)
        policy_kwargs={"net_arch": list(p.net_arch), "optimizer_kwargs": {"fused": True}},
        seed=seed,
        device=resolve_device(p.device),
    )


def train(spec: RunSpec, out_dir: Path, progress: Progress) -> dict[str, Any]:
    """Train one agent for ``total_steps``; save the model and the per-episode log."""
    p = spec.params
    if not isinstance(p, DqnParams):
        raise TypeError(f"{spec.key}: expected DqnParams, got {type(p).__name__}")
    env = make_env(p.detector_noise, reading=p.reading())
    model = build_model(p, env, spec.seed)
    log = SearchEpisodeLog(progress)
    model.learn(int(p.total_steps), callback=log)
    log.flush()
    env.close()
    _, summary = finish_run(model, out_dir, log.rows, EPISODE_COLUMNS, _summary)
    return summary
