"""a3c_rough_terrain's test episodes: the trained agents and the two baselines as policies, the
episode loop with its per-episode measurements, every policy's test episodes over Table I's
six cells (:func:`evaluate_episodes`, one row per episode, what the verdicts' two-level CIs
resample), one recorded episode for the path figures and the replay, and
``roughnav evaluate a3c_rough_terrain``.
"""

from __future__ import annotations

import json
import math
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Self

import numpy as np
import pandas as pd
import torch

from roughnav import paths
from roughnav.agents.a3c import A3CPolicy
from roughnav.agents.policy import Policy
from roughnav.config import ParameterError
from roughnav.evaluation import saved_runs
from roughnav.experiment import RunSpec, load_params, parallel_map
from roughnav.papers.a3c_rough_terrain.config import (
    CONTROL_PERIOD,
    PAPER_ID,
    TEST_SEED,
    TEST_SIZES_M2,
    TEST_TRAVERSABILITIES,
    A3cRoughTerrainConfig,
    A3cRoughTerrainParams,
    condition_name,
)
from roughnav.papers.a3c_rough_terrain.train import POLICY_FILE, VARIANT, make_env, outcome

FORWARD, BACKWARD, LEFT, RIGHT = range(4)
OUTCOMES = ("success", "stuck", "flip", "off_terrain", "timeout")
VALIDATION_SEED = 800_000
"""Validation episode k of a cell resets with seed VALIDATION_SEED + k: terrains for choosing a
setting, disjoint from the test terrains (:data:`TEST_SEED` + k, k < 100,000) and from every
training seed (``seed * 1000 + rank`` with seed < 800 for the seeds validation trains)."""
CONDITIONS = tuple(condition_name(s, t) for s in TEST_SIZES_M2 for t in TEST_TRAVERSABILITIES)
"""Table I's cells, ``100_90`` ... ``400_80``: what ``roughnav evaluate --env`` accepts."""


TURN_TOLERANCE = 0.2
"""A goal bearing (rad) beyond which a turn in place has a right way: the heuristic's
tolerance."""


@dataclass
class HeuristicPolicy:
    """The straight-to-goal baseline: turn toward the goal's bearing (the orientation's third
    element) while it is off by more than ``tolerance`` rad, else drive forward. It sees no
    terrain, so what the agent does better is what it learned from the depth and the map."""

    tolerance: float = TURN_TOLERANCE

    def reset(self) -> None:
        """Memoryless."""

    def act(self, obs: dict[str, np.ndarray]) -> int:
        bearing = float(obs["orientation"][2]) * math.pi
        if bearing > self.tolerance:
            return LEFT
        if bearing < -self.tolerance:
            return RIGHT
        return FORWARD

    def save(self, path: Path) -> None:
        path.write_text(json.dumps({"tolerance": self.tolerance}))

    @classmethod
    def load(cls, path: Path) -> Self:
        return cls(**json.loads(path.read_text()))


class RandomPolicy:
    """The random baseline: each of the four primitives with probability 1/4, from its own
    generator, reset to ``seed`` every episode that :meth:`reseed` does not move on."""

    def __init__(self, seed: int = 0) -> None:
        self.seed = seed
        self.rng = np.random.default_rng(seed)

    def reseed(self, seed: int) -> None:
        self.rng = np.random.default_rng(seed)

    def reset(self) -> None:
        """Its stream carries on (see :meth:`reseed`)."""

    def act(self, obs: Any) -> int:
        return int(self.rng.integers(4))

    def save(self, path: Path) -> None:
        path.write_text(json.dumps({"seed": self.seed}))

    @classmethod
    def load(cls, path: Path) -> Self:
        return cls(**json.loads(path.read_text()))


def size_m(size_m2: float) -> float:
    """The side (m) of a square terrain of ``size_m2`` m²."""
    return math.sqrt(size_m2)


def run_episodes(
    policy: Policy,
    size_m2: int,
    traversability: float,
    n_episodes: int,
    *,
    depth_size: int,
    elevation_cells: int,
    physics_hz: float,
    stuck_rule: str = "slip",
    first: int = 0,
    record: bool = False,
    seed_base: int = TEST_SEED,
) -> pd.DataFrame:
    """Test episodes ``first`` .. ``first + n_episodes - 1`` of a Table I cell, episode k on the
    terrain, start and goal of seed ``seed_base`` + k (the same for every policy; pass
    :data:`VALIDATION_SEED` to choose a setting on terrains no test uses).

    Columns: ``episode``, ``outcome`` (:data:`OUTCOMES`), ``steps``, ``time_s``,
    ``start_distance_m``, ``final_distance_m``, ``path_m``, ``action_time_s`` (the policy's
    mean wall time per action), ``turns_toward`` and ``turns_away``: the turns in place
    it chose with the goal more than :data:`TURN_TOLERANCE` off its heading, toward the goal
    (left with the goal on the left) or away from it, and ``reverse_steps``: the steps it
    drove backward (a vehicle reversing to a goal behind it steers its rear at the goal, and
    those turns count as away); for a trained network, ``policy_entropy`` (nats; log 4 = 1.386
    is uniform) and ``likeliest_p``, the mean over the steps of its action distribution's
    entropy and of the probability of its likeliest action (NaN for the baselines). With
    ``record`` the poses, the terrain and the goal of every episode are in
    ``attrs["episodes"]``.
    """
    env = make_env(
        size_m=size_m(size_m2),
        traversability=traversability,
        depth_size=depth_size,
        elevation_cells=elevation_cells,
        physics_hz=physics_hz,
        stuck_rule=stuck_rule,
    )
    rows, recorded = [], []
    learned = isinstance(policy, A3CPolicy)
    try:
        for k in range(first, first + n_episodes):
            obs, info = env.reset(seed=seed_base + k)
            policy.reset()
            if isinstance(policy, RandomPolicy):
                policy.reseed(seed_base + k)
            s = env.robot.state()
            poses = [(s.x, s.y, s.z, s.yaw)]
            start_distance, act_time, steps = float(info["distance"]), 0.0, 0
            turns = {True: 0, False: 0}  # toward the goal, away from it
            reverse = 0
            entropy, likeliest = 0.0, 0.0  # of the network's action distribution, summed
            while True:
                t0 = time.perf_counter()
                action = policy.act(obs)
                act_time += time.perf_counter() - t0
                if isinstance(policy, A3CPolicy) and policy.probabilities is not None:
                    p = policy.probabilities
                    entropy -= float(np.sum(p * np.log(np.maximum(p, 1e-12))))
                    likeliest += float(p.max())
                bearing = float(obs["orientation"][2]) * math.pi
                if action in (LEFT, RIGHT) and abs(bearing) > TURN_TOLERANCE:
                    turns[(action == LEFT) == (bearing > 0)] += 1
                reverse += action == BACKWARD
                obs, _, terminated, truncated, info = env.step(action)
                steps += 1
                s = env.robot.state()
                poses.append((s.x, s.y, s.z, s.yaw))
                if terminated or truncated:
                    break
            xy = np.asarray(poses)[:, :2]
            rows.append(
                {
                    "episode": k,
                    "outcome": outcome(info),
                    "steps": steps,
                    "time_s": steps * CONTROL_PERIOD,
                    "start_distance_m": start_distance,
                    "final_distance_m": float(info["distance"]),
                    "path_m": float(np.linalg.norm(np.diff(xy, axis=0), axis=1).sum()),
                    "action_time_s": act_time / steps,
                    "turns_toward": turns[True],
                    "turns_away": turns[False],
                    "reverse_steps": reverse,
                    "policy_entropy": entropy / steps if learned else math.nan,
                    "likeliest_p": likeliest / steps if learned else math.nan,
                }
            )
            if record:
                assert env.heightfield is not None
                recorded.append(
                    {
                        "poses": np.asarray(poses),
                        "goal": tuple(env.goal),
                        "goal_z": float(env.heightfield.height_at(*env.goal)),
                        "heights": env.heightfield.heights.copy(),
                        "extent": env.heightfield.extent,
                        "resolution": env.heightfield.resolution,
                        "outcome": rows[-1]["outcome"],
                    }
                )
    finally:
        env.close()
    table = pd.DataFrame(rows)
    if record:
        table.attrs["episodes"] = recorded
    return table


def load_policy(kind: str, path: Path | None = None) -> Policy:
    """``a3c`` (the saved network at ``path``, greedy), ``heuristic`` or ``random``."""
    if kind == VARIANT:
        assert path is not None
        return A3CPolicy.load(path)
    if kind == "heuristic":
        return HeuristicPolicy()
    if kind == "random":
        return RandomPolicy()
    raise ValueError(f"policy: unknown {kind!r}; allowed: {VARIANT}, heuristic, random")


RUN_KEYS = ("policy", "seed", "size_m2", "traversability", "condition")
"""The columns that name a test run in :func:`evaluate_episodes`."""


def _evaluate_task(task: tuple[Any, ...]) -> pd.DataFrame:
    torch.set_num_threads(1)  # the action time is measured on one thread (the claim's rule)
    kind, seed, path, size_m2, trav, n, first, depth, cells, hz, rule = task
    table = run_episodes(
        load_policy(kind, path),
        size_m2,
        trav,
        n,
        depth_size=depth,
        elevation_cells=cells,
        physics_hz=hz,
        stuck_rule=rule,
        first=first,
    )
    keys = {
        "policy": kind,
        "seed": seed,
        "size_m2": size_m2,
        "traversability": trav,
        "condition": condition_name(size_m2, trav),
    }
    return table.assign(**keys)[[*RUN_KEYS, *table.columns]]


def evaluate_episodes(
    config: A3cRoughTerrainConfig, specs: list[RunSpec], chunk: int = 10
) -> pd.DataFrame:
    """Every test episode, one row each: ``policy``, ``seed``, the cell and the columns of
    :func:`run_episodes`; ``config.eval_episodes`` per cell for every trained seed and for
    each baseline (seed 0: the heuristic is deterministic, the random policy reseeded per
    episode). Episodes run in chunks of ``chunk`` on every core."""
    runs: list[tuple[str, int, Path | None]] = [
        (VARIANT, s.seed, s.run_dir / POLICY_FILE) for s in specs
    ]
    runs += [("heuristic", 0, None), ("random", 0, None)]
    tasks = [
        (
            kind,
            seed,
            path,
            size,
            trav,
            min(chunk, config.eval_episodes - first),
            first,
            config.depth_size,
            config.elevation_cells,
            config.physics_hz,
            config.stuck_rule,
        )
        for kind, seed, path in runs
        for size in TEST_SIZES_M2
        for trav in TEST_TRAVERSABILITIES
        for first in range(0, config.eval_episodes, chunk)
    ]
    return pd.concat(parallel_map(_evaluate_task, tasks, desc="testing"), ignore_index=True)


def record_episode(
    kind: str,
    path: Path | None,
    size_m2: int,
    traversability: float,
    episode: int,
    config: A3cRoughTerrainConfig,
) -> dict[str, Any]:
    """Test episode ``episode`` of a cell, recorded (poses, terrain, goal): the path figures'
    and the replay's input, with its row of :func:`run_episodes` under ``row``."""
    table = run_episodes(
        load_policy(kind, path),
        size_m2,
        traversability,
        1,
        depth_size=config.depth_size,
        elevation_cells=config.elevation_cells,
        physics_hz=config.physics_hz,
        stuck_rule=config.stuck_rule,
        first=episode,
        record=True,
    )
    return {**table.attrs["episodes"][0], "row": table.iloc[0].to_dict()}


def evaluate_cli(
    profile: str, env: str, episodes: int, seed: int, agent: str | None = None
) -> dict[str, Any]:
    """``roughnav evaluate a3c_rough_terrain``: every saved seed of the agent in Table I's cell
    ``env`` (``100_90`` ... ``400_80``; or ``--size`` and ``--traversability``), episodes
    ``seed`` .. ``seed + episodes - 1`` of that cell's test seeds."""
    torch.set_num_threads(1)  # the action time is measured on one thread (the claim's rule)
    if agent not in (None, VARIANT):
        raise ParameterError("agent", f"unknown {agent!r}; allowed: {VARIANT}")
    runs = saved_runs(
        PAPER_ID,
        profile,
        VARIANT,
        [VARIANT],
        env,
        CONDITIONS,
        paths.RESULTS_DIR,
        model_file=POLICY_FILE,
    )
    size_m2, trav = int(env.split("_")[0]), int(env.split("_")[1]) / 100
    per_seed = {}
    for run in runs:
        try:
            trained = load_params(run, A3cRoughTerrainParams)
        except FileNotFoundError as err:
            raise ParameterError("profile", str(err)) from err
        assert isinstance(trained, A3cRoughTerrainParams)
        table = run_episodes(
            A3CPolicy.load(run / POLICY_FILE),
            size_m2,
            trav,
            episodes,
            depth_size=trained.depth_size,
            elevation_cells=trained.elevation_cells,
            physics_hz=trained.physics_hz,
            stuck_rule=trained.stuck_rule,
            first=seed,
        )
        counts = table["outcome"].value_counts()
        per_seed[run.name] = {
            "success_rate": float((table["outcome"] == "success").mean()),
            **{f"{o}_rate": float(counts.get(o, 0)) / len(table) for o in OUTCOMES[1:]},
            "mean_steps": float(table["steps"].mean()),
            "action_time_s": float(table["action_time_s"].mean()),
        }
    return {
        "paper": PAPER_ID,
        "profile": profile,
        "env": env,
        "agent": VARIANT,
        "episodes_per_seed": episodes,
        "seed": seed,
        "per_seed": per_seed,
    }


SAMPLED_CELL = (100, 0.9)
"""The Table I cell on which the trained agents also play by drawing their actions."""


def _sampled_task(task: tuple[Any, ...]) -> pd.DataFrame:
    torch.set_num_threads(1)
    seed, path, first, n, depth, cells, hz, rule = task
    policy = A3CPolicy.load(path)
    policy.sample = True
    policy.generator = torch.Generator().manual_seed(TEST_SEED + 1000 * seed + first)
    size_m2, trav = SAMPLED_CELL
    table = run_episodes(policy, size_m2, trav, n, depth_size=depth, elevation_cells=cells,
                         physics_hz=hz, stuck_rule=rule, first=first)  # fmt: skip
    return table.assign(policy=VARIANT, seed=seed, condition=condition_name(size_m2, trav))


def sampled_episodes(
    config: A3cRoughTerrainConfig, specs: list[RunSpec], chunk: int = 10
) -> pd.DataFrame:
    """The trained agents on the test episodes of :data:`SAMPLED_CELL` (the same terrains,
    starts and goals as :func:`evaluate_episodes`'), each action drawn from the network's
    distribution instead of taking its likeliest (the paper's choice, and the tables'):
    what the policy learned, apart from its argmax. Each chunk's draws are seeded from the
    training seed and the chunk's first episode."""
    tasks = [
        (s.seed, s.run_dir / POLICY_FILE, first, min(chunk, config.eval_episodes - first),
         config.depth_size, config.elevation_cells, config.physics_hz, config.stuck_rule)
        for s in specs
        for first in range(0, config.eval_episodes, chunk)
    ]  # fmt: skip
    return pd.concat(parallel_map(_sampled_task, tasks, desc="sampling"), ignore_index=True)
