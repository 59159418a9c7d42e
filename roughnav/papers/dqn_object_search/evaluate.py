"""Evaluation of dqn_object_search: greedy test episodes of the trained agents.

The Table 3 protocol (``evaluations`` independent test runs of ``episodes`` episodes per
agent, each counting the cans reached), the step-by-step trace of one search (Fig. 10) and
``roughnav evaluate dqn_object_search``.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import gymnasium as gym
import pandas as pd

from roughnav.agents.dqn import TdLoggingDQN
from roughnav.agents.policy import Policy, SB3Policy, greedy_q_action
from roughnav.evaluation import saved_runs
from roughnav.experiment import MODEL_FILE, RunSpec, parallel_map
from roughnav.papers.dqn_object_search.config import (
    AGENTS,
    EVAL_ENVS,
    PAPER_ID,
    DqnObjectSearchConfig,
)
from roughnav.papers.dqn_object_search.train import agent_class, make_env

EVAL_SEED_BASE = 100_000
"""Evaluation seeds of the notebook's agents: ``EVAL_SEED_BASE + EVAL_SEED_STRIDE x training
seed + test run``, disjoint from training (this paper's own, kept from before
:data:`roughnav.experiment.EVAL_SEED_OFFSET`, so that its tables stay the same)."""
EVAL_SEED_STRIDE = 1000


def load_model(path: Path, agent: str) -> TdLoggingDQN:
    """The saved model of ``agent`` at ``path``, on the CPU."""
    return agent_class(agent).load(path, device="cpu")


def greedy_policy(model: TdLoggingDQN) -> Policy:
    """argmax_a Q(s, a) of a trained model as a :class:`Policy` (no exploration)."""
    return SB3Policy(model, greedy_q_action(model))


def run_episodes(policy: Policy, env: gym.Env, episodes: int, seed: int) -> pd.DataFrame:
    """``episodes`` test episodes (the first reset seeded): one row per episode with its goals,
    how it ended, detections and discarded goals."""
    rows = []
    obs, _ = env.reset(seed=seed)
    for k in range(episodes):
        if k:
            obs, _ = env.reset()
        policy.reset()
        ret, steps, assumed, discarded = 0.0, 0, 0, 0
        while True:
            obs, reward, terminated, truncated, info = env.step(policy.act(obs))
            ret += reward
            steps += 1
            assumed += info["event"] == "assumed"
            discarded += info["event"] == "discarded"
            if terminated or truncated:
                break
        rows.append(
            {
                "episode": k,
                "goals": info["goals_reached"],
                "collision": bool(info["collision"]),
                "steps": steps,
                "return": ret,
                "assumed": assumed,
                "discarded": discarded,
            }
        )
    return pd.DataFrame(rows)


def evaluate(
    model_path: Path,
    agent: str,
    evaluations: int,
    episodes: int,
    seed: int,
    detector_noise: float = 0.05,
) -> pd.DataFrame:
    """Table 3 protocol: ``evaluations`` independent test runs of ``episodes`` episodes each.

    One row per test run: goals reached (the paper's count), collisions, time-outs, detections
    and discarded goals. Run ``e`` uses evaluation seed ``seed + e``.
    """
    env = make_env(detector_noise)
    try:
        policy = greedy_policy(load_model(model_path, agent))
        rows = []
        for e in range(evaluations):
            ep = run_episodes(policy, env, episodes, seed + e)
            rows.append(
                {
                    "evaluation": e + 1,
                    "goals": int(ep["goals"].sum()),
                    "collisions": int(ep["collision"].sum()),
                    "timeouts": int((~ep["collision"]).sum()),
                    "episodes": len(ep),
                    "assumed": int(ep["assumed"].sum()),
                    "discarded": int(ep["discarded"].sum()),
                }
            )
    finally:
        env.close()
    return pd.DataFrame(rows)


def _evaluate_spec(job: tuple[RunSpec, int, int, float]) -> pd.DataFrame:
    spec, evaluations, episodes, noise = job
    table = evaluate(
        spec.run_dir / MODEL_FILE, spec.variant, evaluations, episodes,
        EVAL_SEED_BASE + EVAL_SEED_STRIDE * spec.seed, noise,
    )  # fmt: skip
    return table.assign(variant=spec.variant, seed=spec.seed)


def evaluate_runs(config: DqnObjectSearchConfig, specs: list[RunSpec]) -> pd.DataFrame:
    """Every trained agent through the Table 3 protocol, two agents at a time.

    Evaluation seeds (100,000 + 1000 x training seed + test run) are disjoint from training.
    """
    jobs = [(s, config.evaluations, config.eval_episodes, config.detector_noise) for s in specs]
    tables = parallel_map(_evaluate_spec, jobs, desc="evaluating")
    return pd.concat(tables, ignore_index=True)


def evaluate_cli(
    profile: str, env: str, episodes: int, seed: int, agent: str | None = None
) -> dict[str, Any]:
    """``roughnav evaluate dqn_object_search``: every saved seed of ``agent`` (default ddqn)
    over the profile's test runs (five) of ``episodes`` episodes each, on the search arena
    (``--env search``), from evaluation seed ``seed``."""
    variant = agent or "ddqn"
    runs = saved_runs(PAPER_ID, profile, variant, AGENTS, env, EVAL_ENVS)
    config = DqnObjectSearchConfig().for_profile(profile)
    per_seed = {}
    for run_dir in runs:
        table = evaluate(
            run_dir / MODEL_FILE, variant, config.evaluations, episodes, seed,
            config.detector_noise,
        )  # fmt: skip
        per_seed[run_dir.name] = {
            "goals_mean": float(table["goals"].mean()),
            "goals_std": float(table["goals"].std(ddof=1)),
            "goals_max": int(table["goals"].max()),
            "collision_rate": float(table["collisions"].sum() / table["episodes"].sum()),
        }
    return {"paper": PAPER_ID, "profile": profile, "env": env, "agent": variant,
            "episodes_per_run": episodes, "runs": config.evaluations, "seed": seed,
            "per_seed": per_seed}  # fmt: skip


# -- one search, step by step (Fig. 10) -------------------------------------------------------


def search_trace(model_path: Path, agent: str, seed: int, max_episodes: int = 20) -> pd.DataFrame:
    """One test episode that searches, detects and then reaches the can, step by step: pose,
    confidence, assumed goal and events — the first of ``max_episodes`` seeded episodes in
    which a goal is assumed before the arrival, else the last one tried."""
    env = make_env(0.05)
    policy = greedy_policy(load_model(model_path, agent))
    obs, info = env.reset(seed=seed)
    rows: list[dict[str, Any]] = []
    for _ in range(max_episodes):
        policy.reset()
        rows = [_trace_row(0, info, "start")]
        for t in range(1, 101):
            obs, _, terminated, truncated, info = env.step(policy.act(obs))
            rows.append(_trace_row(t, info, "reached" if info["is_success"] else info["event"]))
            if info["is_success"] or terminated or truncated:
                break
        if info["is_success"] and any(r["goal_x"] == r["goal_x"] for r in rows[:-1]):
            break  # reached, and a goal was assumed on the way (goal_x is not NaN)
        obs, info = env.reset()
    env.close()
    return pd.DataFrame(rows)


def _trace_row(t: int, info: dict[str, Any], event: str) -> dict[str, Any]:
    """One step of a search trace; ``start`` rows mark a reset (also one seeing the can)."""
    x, y, yaw = info["pose"]
    goal = info["assumed_goal"]
    return {
        "t": t,
        "x": x,
        "y": y,
        "yaw": yaw,
        "confidence": info["confidence"],
        "goal_x": goal[0] if goal else math.nan,
        "goal_y": goal[1] if goal else math.nan,
        "target_x": info["target"][0],
        "target_y": info["target"][1],
        "event": event,
    }
