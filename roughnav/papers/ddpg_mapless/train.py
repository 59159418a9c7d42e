"""Training: one DDPG run per (variant, seed), through the stages of its curriculum.

:func:`run_specs` names the runs (the two-stage curriculum and the from-scratch ablation, with
equal total steps); :func:`train` is the trainer a worker process calls for each.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import pandas as pd

import roughnav  # noqa: F401  (registers the envs)
from roughnav.agents.ddpg import LeanDDPG
from roughnav.agents.noise import DecayingGaussianNoise
from roughnav.agents.training import EpisodeLogger, actor_critic_kwargs, finish_run
from roughnav.devices import resolve_device
from roughnav.experiment import Progress, RunSpec
from roughnav.papers.ddpg_mapless.config import VARIANTS, DdpgMaplessConfig, DdpgMaplessParams

ENV_ID = "roughnav/MaplessNav-v0"
TRAINER = f"{__name__}:train"
COLUMNS = ("timestep", "stage", "return", "length", "goals", "collision")
"""The columns of a run's episode log (``episodes.csv``)."""


def run_params(config: DdpgMaplessConfig, stages: tuple[tuple[str, int], ...]) -> DdpgMaplessParams:
    """The parameters of a run of ``config`` through ``stages`` ((world, steps) in order)."""
    return DdpgMaplessParams(
        total_steps=config.steps_stage_a + config.steps_stage_b,
        stages=stages,
        net_arch=config.net_arch,
        learning_rate=config.learning_rate,
        gamma=config.gamma,
        tau=config.tau,
        batch_size=config.batch_size,
        train_freq=config.train_freq,
        min_speed=config.robot_min_speed,
        buffer_size=config.buffer_size,
        learning_starts=config.learning_starts,
        noise_sigma_start=config.noise_sigma_start,
        noise_sigma_end=config.noise_sigma_end,
        noise_hold_fraction=config.noise_hold_fraction,
        arrive_distance=config.arrive_distance,
        device=config.device,
    )


def run_specs(config: DdpgMaplessConfig, root: Path) -> list[RunSpec]:
    """One training run per (variant, seed): the curriculum and the from-scratch ablation."""
    total = config.steps_stage_a + config.steps_stage_b
    b = config.stage_b_world
    stages = {
        "curriculum": (("a", config.steps_stage_a), (b, config.steps_stage_b)),
        "scratch": ((b, total),),
    }
    return [
        RunSpec(variant, seed, run_params(config, stages[variant]), root, TRAINER)
        for variant in VARIANTS
        for seed in config.seeds
    ]


def make_env(world: str, p: DdpgMaplessParams) -> gym.Env:
    """The training env of a stage: ``world`` with the run's target radius and speed floor."""
    return gym.make(ENV_ID, world=world, arrive_distance=p.arrive_distance,
                    min_speed=p.min_speed)  # fmt: skip


def make_noise(p: DdpgMaplessParams, seed: int) -> DecayingGaussianNoise:
    """The exploration noise: held, then decayed geometrically over the whole run."""
    total = p.total_steps
    return DecayingGaussianNoise(
        2,
        p.noise_sigma_start,
        p.noise_sigma_end,
        hold_steps=int(p.noise_hold_fraction * total),
        end_steps=total,
        seed=seed,
    )


def make_agent(
    env: gym.Env, p: DdpgMaplessParams, noise: DecayingGaussianNoise, seed: int
) -> LeanDDPG:
    """The DDPG learner of a run (SB3's DDPG, number for number; only faster)."""
    return LeanDDPG(
        "MlpPolicy",
        env,
        learning_rate=p.learning_rate,
        buffer_size=p.buffer_size,
        learning_starts=p.learning_starts,
        batch_size=p.batch_size,
        train_freq=p.train_freq,
        tau=p.tau,
        gamma=p.gamma,
        action_noise=noise,
        policy_kwargs=actor_critic_kwargs(p.net_arch),
        seed=seed,
        device=resolve_device(p.device),
    )


def episode_columns(info: Mapping[str, Any]) -> dict[str, Any]:
    """The paper's columns of a finished training episode: targets reached, collision."""
    return {"goals": info["goals_reached"], "collision": bool(info["collision"])}


def final_goals(episodes: pd.DataFrame) -> dict[str, float]:
    """The run summary's targets per episode over its last 20 episodes."""
    last = episodes.tail(20)
    return {"final_goals_per_episode": float(np.mean(last["goals"])) if len(last) else 0.0}


def train(spec: RunSpec, out_dir: Path, progress: Progress) -> dict[str, Any]:
    """Train DDPG through ``spec.params.stages``; save the model and the episode log."""
    p = spec.params
    if not isinstance(p, DdpgMaplessParams):
        raise TypeError(f"{TRAINER} needs DdpgMaplessParams, got {type(p).__name__}")
    noise = make_noise(p, spec.seed)
    rows: list[dict[str, Any]] = []
    model = None
    for stage, (world, steps) in enumerate(p.stages):
        env = make_env(world, p)
        if model is None:
            model = make_agent(env, p, noise, spec.seed)
        else:
            model.set_env(env)  # discards the last observation: the new env is reset first
            model.env.seed(spec.seed + 1000 * stage)  # ... with a seed, so runs repeat exactly
        log = EpisodeLogger(progress, row=episode_columns, first_column=("stage", world))
        log.reported = model.num_timesteps
        model.learn(int(steps), callback=log, reset_num_timesteps=False)
        log.flush()
        rows.extend(log.rows)
        env.close()
    assert model is not None
    _, summary = finish_run(model, out_dir, rows, COLUMNS, final_goals)
    return summary
