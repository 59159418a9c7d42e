"""a3c_rough_terrain's runs and their trainer: the paper's network trained by A3C
(:mod:`roughnav.agents.a3c`) on freshly generated 100 m² terrains, one per episode.

A run's recorded sources are what this module imports: it imports neither the evaluation
nor the analysis nor the figures, so editing those does not retrain an agent.
"""

from __future__ import annotations

import functools
import math
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
import torch

from roughnav.agents.a3c import A3CPolicy, A3CSettings
from roughnav.agents.a3c import train as a3c_train
from roughnav.envs.base import GoalTask, PhysicsSpec
from roughnav.envs.terrain_a3c import TerrainA3CEnv
from roughnav.experiment import EPISODES_FILE, Progress, RunSpec
from roughnav.papers.a3c_rough_terrain.config import (
    CONTROL_PERIOD,
    MAX_STEPS,
    STUCK_SECONDS,
    TRAIN_SIZE_M,
    A3cRoughTerrainConfig,
    A3cRoughTerrainParams,
)
from roughnav.papers.a3c_rough_terrain.network import TerrainA3CNet
from roughnav.sim.sensors import DepthCamera
from roughnav.sim.terrain import TerrainSpec

TRAINER = "roughnav.papers.a3c_rough_terrain.train:train"
POLICY_FILE = "policy.pt"
"""A run's trained network (:class:`~roughnav.agents.a3c.A3CPolicy`'s file)."""
ARTIFACTS = (POLICY_FILE, EPISODES_FILE)
VARIANT = "a3c"
NETWORK = "roughnav.papers.a3c_rough_terrain.network:TerrainA3CNet"
GOAL_DISTANCE = (3.0, 8.0)
"""Start-to-goal distances (m), at every terrain size (unstated in the paper; ours)."""


def run_specs(config: A3cRoughTerrainConfig, root: Path) -> list[RunSpec]:
    """One run per seed; it occupies its ``workers`` processes."""
    params = run_params(config)
    return [
        RunSpec(
            VARIANT,
            seed,
            params,
            root,
            TRAINER,
            artifacts=ARTIFACTS,
            workers=max(1, config.workers),
        )
        for seed in config.seeds
    ]


def run_params(config: A3cRoughTerrainConfig) -> A3cRoughTerrainParams:
    """The parameters of a training run under ``config``."""
    low, high = config.train_traversability
    return A3cRoughTerrainParams(
        total_steps=config.total_steps,
        workers=config.workers,
        depth_size=config.depth_size,
        elevation_cells=config.elevation_cells,
        lstm_size=config.lstm_size,
        train_conv=config.train_conv,
        bearing_encoding=config.bearing_encoding,
        orientation_skip=config.orientation_skip,
        t_max=config.t_max,
        gamma=config.gamma,
        entropy_coef=config.entropy_coef,
        gae_lambda=config.gae_lambda,
        value_coef=config.value_coef,
        learning_rate=config.learning_rate,
        rms_alpha=config.rms_alpha,
        rms_eps=config.rms_eps,
        max_grad_norm=config.max_grad_norm,
        train_traversability=(low, high),
        stuck_rule=config.stuck_rule,
        physics_hz=config.physics_hz,
    )


def make_env(
    *,
    size_m: float = TRAIN_SIZE_M,
    traversability: float | tuple[float, float] = (0.7, 0.9),
    depth_size: int = 84,
    elevation_cells: int = 84,
    physics_hz: float = 240.0,
    stuck_rule: str = "slip",
) -> TerrainA3CEnv:
    """The paper's env on a ``size_m`` square terrain, a new one every episode, its
    traversable fraction ``traversability`` (or drawn from a (low, high) range); the
    control period is :data:`CONTROL_PERIOD` whatever the physics rate."""
    substeps = round(physics_hz * CONTROL_PERIOD)
    if not math.isclose(substeps / physics_hz, CONTROL_PERIOD):
        raise ValueError(f"physics_hz: {physics_hz:g} does not divide {CONTROL_PERIOD} s evenly")
    fixed = not isinstance(traversability, tuple)
    camera = functools.partial(
        DepthCamera, width=depth_size, height=depth_size, far=8.0, mount=(0.3, 0.0, 0.5), pitch=0.25
    )
    return TerrainA3CEnv(
        terrain=TerrainSpec(size_x=size_m, size_y=size_m, resolution=0.1),
        traversability=float(traversability) if fixed else float(np.mean(traversability)),
        traversability_range=None if fixed else tuple(traversability),
        depth=camera,
        elevation_cells=elevation_cells,
        physics=PhysicsSpec(physics_hz=physics_hz, substeps=substeps),
        task=GoalTask(
            goal_radius=0.5,
            min_goal_distance=GOAL_DISTANCE[0],
            max_goal_distance=GOAL_DISTANCE[1],
            stuck_steps=round(STUCK_SECONDS / CONTROL_PERIOD),
        ),
        max_steps=MAX_STEPS,
        stuck_rule=stuck_rule,
    )


def network_kwargs(p: A3cRoughTerrainParams) -> dict[str, Any]:
    """The arguments of :class:`TerrainA3CNet` for a run (saved with the policy)."""
    return {
        "depth_size": p.depth_size,
        "elevation_size": p.elevation_cells,
        "lstm_size": p.lstm_size,
        "train_conv": p.train_conv,
        "bearing_encoding": p.bearing_encoding,
        "orientation_skip": p.orientation_skip,
    }


def _training_env(p: A3cRoughTerrainParams, rank: int) -> TerrainA3CEnv:
    return make_env(
        traversability=p.train_traversability,
        depth_size=p.depth_size,
        elevation_cells=p.elevation_cells,
        physics_hz=p.physics_hz,
        stuck_rule=p.stuck_rule,
    )


def _network(kwargs: dict[str, Any]) -> TerrainA3CNet:
    return TerrainA3CNet(**kwargs)


def settings(p: A3cRoughTerrainParams) -> A3CSettings:
    """The learner's settings of a run."""
    return A3CSettings(
        gamma=p.gamma,
        t_max=p.t_max,
        entropy_coef=p.entropy_coef,
        gae_lambda=p.gae_lambda,
        value_coef=p.value_coef,
        learning_rate=p.learning_rate,
        rms_alpha=p.rms_alpha,
        rms_eps=p.rms_eps,
        max_grad_norm=p.max_grad_norm,
    )


EPISODE_COLUMNS = (
    "timestep",
    "worker",
    "episode",
    "return",
    "length",
    "outcome",
    "traversability",
    "distance",
)


def outcome(row: dict[str, Any]) -> str:
    """``success``, ``off_terrain``, ``flip``, ``stuck`` or ``timeout``: how an episode
    ended (its info)."""
    if row.get("is_success"):
        return "success"
    if row.get("off_terrain"):
        return "off_terrain"
    if row.get("flipped"):
        return "flip"
    if row.get("stuck"):
        return "stuck"
    return "timeout"


def train(spec: RunSpec, out_dir: Path, progress: Progress) -> dict[str, Any]:
    """Train the network by A3C with ``workers`` processes (one, in this process, when the
    config asks for 1: no process is worth starting for one worker); save the policy and the
    episode log (every worker's episodes, in step order)."""
    p = spec.params
    assert isinstance(p, A3cRoughTerrainParams), f"{spec.trainer}: params are {type(p).__name__}"
    torch.set_num_threads(1)
    kwargs = network_kwargs(p)
    result = a3c_train(
        functools.partial(_training_env, p),
        functools.partial(_network, kwargs),
        p.total_steps,
        settings=settings(p),
        workers=0 if p.workers == 1 else p.workers,
        seed=spec.seed,
        progress=progress,
    )
    A3CPolicy(result.model, NETWORK, kwargs).save(out_dir / POLICY_FILE)
    rows = [{**r, "outcome": outcome(r)} for r in result.episodes]
    episodes = pd.DataFrame(rows).reindex(columns=list(EPISODE_COLUMNS))
    episodes.to_csv(out_dir / EPISODES_FILE, index=False)
    last = episodes.tail(200)
    return {
        "episodes": len(episodes),
        "device": "cpu",
        "workers": p.workers,
        "steps": result.steps,
        "steps_per_second": result.steps / result.wall_seconds,
        "updates_per_worker": result.updates,
        "seconds_per_worker": result.seconds,
        "final_success_rate": float((last["outcome"] == "success").mean()) if len(last) else 0.0,
    }


def measure_throughput(
    params: A3cRoughTerrainParams, workers: tuple[int, ...], steps: int, seed: int = 12_345
) -> list[dict[str, Any]]:
    """Env steps per second of a short A3C run (``steps`` steps, untrained network) at each
    worker count: in all, per worker, and the shares of env, acting and learning time."""
    torch.set_num_threads(1)
    kwargs = network_kwargs(params)
    rows = []
    for n in workers:
        result = a3c_train(
            functools.partial(_training_env, params),
            functools.partial(_network, kwargs),
            steps,
            settings=settings(params),
            workers=n,
            seed=seed,
        )
        env_s = sum(s["env_s"] for s in result.seconds)
        act_s = sum(s["act_s"] for s in result.seconds)
        learn_s = sum(s["learn_s"] for s in result.seconds)
        busy = env_s + act_s + learn_s
        rows.append(
            {
                "workers": n,
                "steps": result.steps,
                "wall_s": result.wall_seconds,
                "steps_per_s": result.steps / result.wall_seconds,
                "steps_per_s_per_worker": result.steps / result.wall_seconds / n,
                "env_share": env_s / busy,
                "acting_share": act_s / busy,
                "learner_share": learn_s / busy,
            }
        )
    return rows
