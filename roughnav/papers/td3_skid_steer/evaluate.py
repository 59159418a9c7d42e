"""td3_skid_steer's test episodes: saved agents as policies, the episode loop with its
per-episode measurements, every run's test episodes (:func:`evaluate_episodes`, one row per
episode, what the verdicts' two-level CIs resample) and their per-seed table
(:func:`per_seed_metrics`), and ``roughnav evaluate td3_skid_steer``.
"""

from __future__ import annotations

import math
import warnings
from pathlib import Path
from typing import Any, Self

import numpy as np
import pandas as pd

from roughnav import paths
from roughnav.agents.policy import Policy, SB3Policy
from roughnav.agents.td3 import QStatTD3
from roughnav.config import ParameterError
from roughnav.envs.skid_steer import (
    CONTROL_DT,
    GOAL_RADIUS,
    V_MAX,
    WORLD_LAYOUT_SEEDS,
    WORLD_SPECS,
)
from roughnav.evaluation import saved_runs
from roughnav.experiment import EVAL_SEED_OFFSET, MODEL_FILE, RunSpec, load_params, parallel_map
from roughnav.papers.td3_skid_steer.config import (
    NEAR_GOAL,
    PAPER_ID,
    WORLDS,
    Td3SkidSteerConfig,
    Td3SkidSteerParams,
    variant_name,
)
from roughnav.papers.td3_skid_steer.train import make_env
from roughnav.sim.arenas import Layout, generate_layout


def load_model(path: Path) -> QStatTD3:
    """A saved agent, on the CPU. SB3 warns, loading one trained with n-step returns, that
    ``n_steps`` is ignored beside the saved ``NStepReplayBuffer`` class: the buffer is set up
    from that class and its saved n and γ, so the warning is silenced here."""
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message="`n_steps=", category=UserWarning)
        return QStatTD3.load(path, device="cpu")


class Td3Policy(SB3Policy):
    """A saved TD3 agent as a :class:`~roughnav.agents.policy.Policy`: its deterministic
    actor (``predict(obs, deterministic=True)``)."""

    algorithm = QStatTD3

    @classmethod
    def load(cls, path: Path) -> Self:
        return cls(load_model(path))


def world_layout(world: str) -> Layout:
    """Environment ``world``'s fixed layout (its spec drawn with its layout seed), as the env
    builds it."""
    return generate_layout(WORLD_SPECS[world], np.random.default_rng(WORLD_LAYOUT_SEEDS[world]))


def run_episodes(
    policy: Policy,
    world: str,
    robot: str,
    n_episodes: int,
    seed: int,
    physics_hz: float = 120.0,
    goal_sigma: tuple[float, float] = (1.5, 3.5),
) -> pd.DataFrame:
    """``n_episodes`` test episodes (goals at the curriculum's final σ); one row per episode.

    Columns: ``outcome`` (success / collision / timeout), ``steps``, ``time_s``, ``path_m``,
    ``start_distance_m``, ``near_goal_s`` (time within :data:`NEAR_GOAL` of the goal before
    the episode ended), ``near_goal_excess_s`` (the same less the time a straight drive at
    v_max spends there, for successes), ``min_clearance_m``. Trajectories (x, y), poses
    (x, y, z, yaw; an array an episode) and goals are in ``attrs``.
    """
    env = make_env(world, robot, physics_hz=physics_hz, goal_sigma=goal_sigma)
    rows, trajectories, goals, poses = [], [], [], []
    try:
        for k in range(n_episodes):
            obs, info = env.reset(seed=seed * 100_003 + k)
            policy.reset()
            u = env.unwrapped
            s = u.robot.state()
            goal = tuple(u.goal)
            points, path, near, clearance = [(s.x, s.y)], 0.0, 0, math.inf
            posed = [(s.x, s.y, s.z, s.yaw)]
            steps, outcome = 0, "timeout"
            while True:
                obs, _, terminated, truncated, info = env.step(policy.act(obs))
                steps += 1
                s2 = u.robot.state()
                path += math.hypot(s2.x - s.x, s2.y - s.y)
                s = s2
                points.append((s.x, s.y))
                posed.append((s.x, s.y, s.z, s.yaw))
                near += int(info["distance"] < NEAR_GOAL)
                clearance = min(clearance, info["clearance"])
                if info["is_success"]:
                    outcome = "success"
                if info["collision"]:
                    outcome = "collision"
                if terminated or truncated:
                    break
            start_d = math.hypot(goal[0] - points[0][0], goal[1] - points[0][1])
            straight = max(min(NEAR_GOAL, start_d) - GOAL_RADIUS, 0.0) / V_MAX
            rows.append(
                {
                    "episode": k,
                    "outcome": outcome,
                    "steps": steps,
                    "time_s": steps * CONTROL_DT,
                    "path_m": path,
                    "start_distance_m": start_d,
                    "near_goal_s": near * CONTROL_DT,
                    "near_goal_excess_s": near * CONTROL_DT - straight
                    if outcome == "success"
                    else float("nan"),
                    "min_clearance_m": clearance,
                }
            )
            trajectories.append(points)
            poses.append(np.array(posed))
            goals.append(goal)
    finally:
        env.close()
    table = pd.DataFrame(rows)
    table.attrs["trajectories"] = trajectories
    table.attrs["goals"] = goals
    table.attrs["poses"] = poses
    return table


def episode_metrics(episodes: pd.DataFrame) -> dict[str, float]:
    """Outcome rates; mean time, path length and near-goal time over the successes."""
    ok = episodes[episodes["outcome"] == "success"]

    def mean(col: str) -> float:
        return float(ok[col].mean()) if len(ok) else float("nan")

    return {
        "success": float((episodes["outcome"] == "success").mean()),
        "collision": float((episodes["outcome"] == "collision").mean()),
        "timeout": float((episodes["outcome"] == "timeout").mean()),
        "time_s": mean("time_s"),
        "path_m": mean("path_m"),
        "near_goal_s": mean("near_goal_s"),
        "near_goal_excess_s": mean("near_goal_excess_s"),
        "episodes": len(episodes),
    }


def evaluate_agent(
    model_path: Path, world: str, n_episodes: int, seed: int, robot: str = "husky",
    physics_hz: float = 120.0, goal_sigma: tuple[float, float] = (1.5, 3.5),
) -> dict[str, float]:  # fmt: skip
    """Metrics of a saved agent driving ``robot`` in ``world`` over fresh episodes."""
    table = run_episodes(Td3Policy.load(model_path), world, robot, n_episodes, seed,
                         physics_hz, goal_sigma)  # fmt: skip
    return episode_metrics(table)


def evaluate_cli(
    profile: str, env: str, episodes: int, seed: int, agent: str | None = None
) -> dict[str, Any]:
    """``roughnav evaluate td3_skid_steer``: every saved seed of ``agent`` (default husky_B,
    the model the paper tests everywhere) in environment ``env``."""
    variant = agent or "husky_B"
    allowed = [variant_name(w, "husky") for w in WORLDS] + ["diffdrive_B"]
    runs = saved_runs(PAPER_ID, profile, variant, allowed, env, WORLDS, paths.RESULTS_DIR)
    robot = variant.split("_")[0]
    per_seed = {}
    for run in runs:  # at the physics rate and goal spread the agent was trained with
        try:
            trained = load_params(run, Td3SkidSteerParams)
        except FileNotFoundError as err:
            raise ParameterError("profile", str(err)) from err
        assert isinstance(trained, Td3SkidSteerParams)
        per_seed[run.name] = evaluate_agent(run / MODEL_FILE, env, episodes, seed, robot,
                                            trained.physics_hz, trained.goal_sigma)  # fmt: skip
    return {"paper": PAPER_ID, "profile": profile, "env": env, "agent": variant,
            "episodes_per_seed": episodes, "seed": seed, "per_seed": per_seed}  # fmt: skip


PAUSE_EXCESS_S = 1.0
"""A successful test episode pauses near the goal when it spends more than this (s) within
1 m of the goal beyond a straight drive's time there (the pauses_near_goal rule)."""
RUN_KEYS = ("variant", "seed", "world")
"""The columns that name a test run in :func:`evaluate_episodes` and :func:`per_seed_metrics`."""


def _evaluate_task(task: tuple[Any, ...]) -> pd.DataFrame:
    variant, seed, robot, world, path, n, eval_seed, hz, sigma = task
    table = run_episodes(Td3Policy.load(path), world, robot, n, eval_seed, hz, sigma)
    table.attrs.clear()  # the trajectories stay in the worker: only the rows come back
    return table.assign(variant=variant, seed=seed, world=world)[[*RUN_KEYS, *table.columns]]


def evaluate_episodes(config: Td3SkidSteerConfig, specs: list[RunSpec]) -> pd.DataFrame:
    """Every test episode of every run, one row each: ``variant``, ``seed``, ``world`` and the
    columns of :func:`run_episodes`, over ``config.eval_episodes`` episodes per agent and world.

    Every Husky agent is tested in all three environments (the paper tests the one trained
    in B); other robots in B only. Evaluation seeds are disjoint from training seeds
    (:data:`~roughnav.experiment.EVAL_SEED_OFFSET` + seed) and shared across agents, so all
    agents face the same starts and goals.
    """
    tasks = []
    for spec in specs:
        assert isinstance(spec.params, Td3SkidSteerParams)
        robot = spec.params.robot
        worlds = WORLDS if robot == "husky" else ("B",)
        for world in worlds:
            tasks.append((spec.variant, spec.seed, robot, world, spec.run_dir / MODEL_FILE,
                          config.eval_episodes, EVAL_SEED_OFFSET + spec.seed, config.physics_hz,
                          (config.goal_sigma_start, config.goal_sigma_end)))  # fmt: skip
    return pd.concat(parallel_map(_evaluate_task, tasks, desc="testing"), ignore_index=True)


def per_seed_metrics(episodes: pd.DataFrame) -> pd.DataFrame:
    """Per (variant, seed, world) of :func:`evaluate_episodes`' table, in its order: the
    metrics of :func:`episode_metrics` over that run's episodes."""
    return pd.DataFrame(
        [
            {**dict(zip(RUN_KEYS, key, strict=True)), **episode_metrics(group)}
            for key, group in episodes.groupby(list(RUN_KEYS), sort=False)
        ]
    )


def episode_outcomes(episodes: pd.DataFrame) -> pd.DataFrame:
    """The test episodes with 0/1 columns ``success``, ``collision`` and ``timeout`` from
    ``outcome``, and ``paused``: on a success 1 when its ``near_goal_excess_s`` exceeds
    :data:`PAUSE_EXCESS_S`, else 0; NaN on the other episodes."""
    out = episodes.copy()
    for outcome in ("success", "collision", "timeout"):
        out[outcome] = (out["outcome"] == outcome).astype(float)
    paused = (out["near_goal_excess_s"] > PAUSE_EXCESS_S).astype(float)
    out["paused"] = paused.where(out["outcome"] == "success")
    return out


def claim_inputs_per_seed(outcomes: pd.DataFrame) -> pd.DataFrame:
    """Per (variant, seed, world) of :func:`episode_outcomes`: test episodes, the success,
    collision and time-out rates, the successes and the share of them that pause."""
    g = outcomes.groupby(["variant", "seed", "world"], sort=False)
    return g.agg(
        episodes=("outcome", "size"),
        success=("success", "mean"),
        collision=("collision", "mean"),
        timeout=("timeout", "mean"),
        successes=("success", "sum"),
        pause_share=("paused", "mean"),
    ).reset_index()


def evaluate_runs(config: Td3SkidSteerConfig, specs: list[RunSpec]) -> pd.DataFrame:
    """Per (variant, seed, world): test metrics over ``config.eval_episodes`` episodes (the
    per-seed table of :func:`evaluate_episodes`)."""
    return per_seed_metrics(evaluate_episodes(config, specs))


def sample_trajectories(
    model_path: Path,
    n: int,
    seed: int,
    physics_hz: float = 120.0,
    goal_sigma: tuple[float, float] = (1.5, 3.5),
) -> dict[str, pd.DataFrame]:
    """``n`` test episodes of one agent in each environment, with their trajectories."""
    policy = Td3Policy.load(model_path)
    return {w: run_episodes(policy, w, "husky", n, seed, physics_hz, goal_sigma) for w in WORLDS}
