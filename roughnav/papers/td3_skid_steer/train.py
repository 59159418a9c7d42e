"""td3_skid_steer's runs and their trainer: TD3 trained as Cimurs does, the Q statistics of
every training iteration saved beside the model.

A run's recorded sources are what this module imports: it imports neither the evaluation
nor the analysis nor the figures, so editing those does not retrain an agent.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import pandas as pd

from roughnav.agents.noise import LinearDecayGaussianNoise
from roughnav.agents.td3 import NearObstacleExploration, QStatTD3
from roughnav.agents.training import EpisodeLogger, actor_critic_kwargs, finish_run
from roughnav.devices import resolve_device
from roughnav.envs.skid_steer import COLLISION_DISTANCE, MAX_RANGE
from roughnav.experiment import EPISODES_FILE, MODEL_FILE, Progress, RunSpec
from roughnav.papers.td3_skid_steer.config import (
    NEAR_GOAL,
    Q_STATS_FILE,
    Td3SkidSteerConfig,
    Td3SkidSteerParams,
    variant_name,
)

TRAINER = "roughnav.papers.td3_skid_steer.train:train"
ARTIFACTS = (MODEL_FILE, EPISODES_FILE, Q_STATS_FILE)
Q_STATS_COLUMNS = ("updates", "gradient_steps", "q_avg", "q_max", "loss")


def run_specs(config: Td3SkidSteerConfig, root: Path) -> list[RunSpec]:
    """One run per (environment, seed) with the Husky, and per (robot, seed) in B for the
    robot comparison; a Husky run in B serves both (same spec, trained once)."""
    runs = [(world, "husky") for world in config.train_worlds]
    if "B" in config.train_worlds:
        runs += [("B", robot) for robot in config.compare_robots if robot != "husky"]
    return [
        RunSpec(
            variant_name(world, robot),
            seed,
            run_params(config, world, robot),
            root,
            TRAINER,
            artifacts=ARTIFACTS,
        )
        for world, robot in runs
        for seed in config.seeds
    ]


def run_params(config: Td3SkidSteerConfig, world: str, robot: str) -> Td3SkidSteerParams:
    """The parameters of a run training ``robot`` in ``world`` under ``config``."""
    return Td3SkidSteerParams(
        total_steps=config.total_steps,
        net_arch=tuple(config.net_arch),
        learning_rate=config.learning_rate,
        gamma=config.gamma,
        tau=config.tau,
        policy_noise=config.policy_noise,
        noise_clip=config.noise_clip,
        policy_delay=config.policy_delay,
        batch_size=config.batch_size,
        gradient_ratio=config.gradient_ratio,
        n_steps=config.n_steps,
        buffer_size=config.buffer_size,
        learning_starts=config.learning_starts,
        random_near_obstacle=config.random_near_obstacle,
        expl_noise_start=config.expl_noise_start,
        expl_noise_end=config.expl_noise_end,
        expl_decay_steps=config.expl_decay_steps,
        goal_sigma=(config.goal_sigma_start, config.goal_sigma_end),
        curriculum_episodes=config.curriculum_episodes,
        physics_hz=config.physics_hz,
        device=config.device,
        world=world,
        robot=robot,
    )


def make_env(
    world: str,
    robot: str,
    *,
    curriculum_episodes: int = 0,
    goal_sigma: tuple[float, float] = (1.5, 3.5),
    physics_hz: float = 120.0,
) -> gym.Env:
    """The registered env with its 500-step limit."""
    return gym.make(
        "roughnav/SkidSteerNav-v0",
        world=world,
        robot=robot,
        goal_sigma=tuple(goal_sigma),
        curriculum_episodes=curriculum_episodes,
        physics_hz=physics_hz,
    )


class Td3EpisodeLog(EpisodeLogger):
    """The training log's columns: outcome, steps within :data:`NEAR_GOAL` of the goal, the
    curriculum's goal sigma and the exploration noise at the episode's end."""

    def __init__(self, progress: Progress, noise: LinearDecayGaussianNoise) -> None:
        super().__init__(progress)
        self.noise = noise
        self.near = 0

    def on_env_step(self, info: Mapping[str, Any]) -> None:
        self.near += int(info["distance"] < NEAR_GOAL)

    def episode_row(self, info: Mapping[str, Any]) -> dict[str, Any]:
        success = bool(info["is_success"])
        return {
            "success": success,
            "collision": bool(info["collision"]),
            "timeout": not success and not info["collision"],
            "near_goal_steps": self.near,
            "goal_sigma": info["goal_sigma"],
            "noise_sigma": self.noise.sigma,
        }

    def end_episode(self) -> None:
        self.near = 0


def train(spec: RunSpec, out_dir: Path, progress: Progress) -> dict[str, Any]:
    """Train TD3 as Cimurs does (gradient steps after each episode, as many as it had steps);
    save the model, the episode log and the Q statistics of every training iteration."""
    p = spec.params
    assert isinstance(p, Td3SkidSteerParams), f"{spec.trainer}: params are {type(p).__name__}"
    env = make_env(p.world, p.robot, curriculum_episodes=p.curriculum_episodes,
                   goal_sigma=p.goal_sigma, physics_hz=p.physics_hz)  # fmt: skip
    noise = LinearDecayGaussianNoise(2, p.expl_noise_start, p.expl_noise_end,
                                     p.expl_decay_steps, seed=spec.seed)  # fmt: skip
    model = QStatTD3(
        "MlpPolicy",
        env,
        learning_rate=p.learning_rate,
        buffer_size=p.buffer_size,
        learning_starts=p.learning_starts,
        batch_size=p.batch_size,
        tau=p.tau,
        gamma=p.gamma,
        n_steps=p.n_steps,
        train_freq=(1, "episode"),
        gradient_steps=-1,
        action_noise=noise,
        policy_delay=p.policy_delay,
        target_policy_noise=p.policy_noise,
        target_noise_clip=p.noise_clip,
        policy_kwargs=actor_critic_kwargs(p.net_arch),
        seed=spec.seed,
        device=resolve_device(p.device),
    )
    model.gradient_ratio = p.gradient_ratio
    if p.random_near_obstacle:  # sectors 7-12 span the front -54..+54 degrees
        model.near_obstacle = NearObstacleExploration(
            slice(7, 13), MAX_RANGE, COLLISION_DISTANCE + 0.25, seed=spec.seed + 7
        )
    log = Td3EpisodeLog(progress, noise)
    model.learn(p.total_steps, callback=log)
    log.flush()
    env.close()

    def final_success(episodes: pd.DataFrame) -> dict[str, float]:
        last = episodes.tail(50)
        return {"final_success_rate": float(np.mean(last["success"])) if len(last) else 0.0}

    _, summary = finish_run(model, out_dir, log.rows, summary=final_success)
    stats = pd.DataFrame(model.q_stats, columns=list(Q_STATS_COLUMNS))
    stats.to_csv(out_dir / Q_STATS_FILE, index=False)
    return summary
