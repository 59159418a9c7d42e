"""Evaluation of dqn_object_search: greedy test episodes of the trained agents.

The Table 3 protocol (``evaluations`` independent test runs of ``episodes`` episodes per
agent, each counting the cans reached; kept episode by episode for the two-level CIs of
the notebook), the step-by-step trace of one search (Fig. 10), the two detectors on the same
camera views and ``roughnav evaluate dqn_object_search``.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import pandas as pd

from roughnav.agents.dqn import TdLoggingDQN
from roughnav.agents.policy import Policy, SB3Policy, greedy_q_action
from roughnav.envs.object_search import CAMERA_MOUNT, SearchReading
from roughnav.evaluation import saved_runs
from roughnav.experiment import MODEL_FILE, RunSpec, parallel_map
from roughnav.papers.dqn_object_search.config import (
    AGENTS,
    EVAL_ENVS,
    PAPER_ID,
    DqnObjectSearchConfig,
    DqnParams,
    reading_of,
)
from roughnav.papers.dqn_object_search.train import agent_class, make_env
from roughnav.paths import AGENTS_DIR, EPISODES_FILE
from roughnav.records import read_record
from roughnav.sim.sensors import ColourDetector, GeometricDetector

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
                "hit": info["hit"],
                "steps": steps,
                "return": ret,
                "assumed": assumed,
                "discarded": discarded,
            }
        )
    return pd.DataFrame(rows)


def evaluate_episodes(
    model_path: Path,
    agent: str,
    evaluations: int,
    episodes: int,
    seed: int,
    detector_noise: float = 0.05,
    reading: SearchReading | None = None,
) -> pd.DataFrame:
    """Table 3 protocol, episode by episode: ``evaluations`` independent test runs of
    ``episodes`` episodes each; run ``e`` (``evaluation`` ``e + 1``) uses evaluation seed
    ``seed + e``. One row per test episode (the columns of :func:`run_episodes` and
    ``evaluation``); :func:`per_test_run` counts them per run. ``reading``: the episode
    rules the agent trained under (default the registered env's)."""
    env = make_env(detector_noise, reading=reading)
    try:
        policy = greedy_policy(load_model(model_path, agent))
        frames = [
            run_episodes(policy, env, episodes, seed + e).assign(evaluation=e + 1)
            for e in range(evaluations)
        ]
    finally:
        env.close()
    return pd.concat(frames, ignore_index=True)


def per_test_run(episodes: pd.DataFrame) -> pd.DataFrame:
    """The Table 3 counts of each test run of :func:`evaluate_episodes` rows (per ``variant``
    and ``seed`` too, where the rows have them): goals reached (the paper's count),
    collisions, time-outs, episodes, detections and discarded goals."""
    keys = [c for c in ("variant", "seed") if c in episodes.columns]
    g = episodes.groupby([*keys, "evaluation"], sort=False)
    out = g.agg(
        goals=("goals", "sum"),
        collisions=("collision", "sum"),
        episodes=("episode", "size"),
        assumed=("assumed", "sum"),
        discarded=("discarded", "sum"),
    ).reset_index()
    out["timeouts"] = out["episodes"] - out["collisions"]
    columns = ["evaluation", "goals", "collisions", "timeouts", "episodes", "assumed", "discarded"]
    return out[[*columns, *keys]].astype({c: int for c in columns})


def evaluate(
    model_path: Path,
    agent: str,
    evaluations: int,
    episodes: int,
    seed: int,
    detector_noise: float = 0.05,
    reading: SearchReading | None = None,
) -> pd.DataFrame:
    """Table 3 protocol: ``evaluations`` independent test runs of ``episodes`` episodes each,
    one row per test run (:func:`per_test_run` of :func:`evaluate_episodes`)."""
    return per_test_run(
        evaluate_episodes(model_path, agent, evaluations, episodes, seed, detector_noise, reading)
    )


def _evaluate_spec(job: tuple[RunSpec, int, int, float]) -> pd.DataFrame:
    spec, evaluations, episodes, noise = job
    reading = spec.params.reading() if isinstance(spec.params, DqnParams) else None
    table = evaluate_episodes(
        spec.run_dir / MODEL_FILE, spec.variant, evaluations, episodes,
        EVAL_SEED_BASE + EVAL_SEED_STRIDE * spec.seed, noise, reading,
    )  # fmt: skip
    return table.assign(variant=spec.variant, seed=spec.seed)


def evaluate_runs(config: DqnObjectSearchConfig, specs: list[RunSpec]) -> pd.DataFrame:
    """Every trained agent through the Table 3 protocol, two agents at a time: one row per
    test episode (:func:`evaluate_episodes`) with its ``variant`` and ``seed``.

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
            config.detector_noise, reading_of(config),
        )  # fmt: skip
        per_seed[run_dir.name] = {
            "goals_per_100_episodes": float(100.0 * table["goals"].sum() / table["episodes"].sum()),
            "collisions_per_episode": float(table["collisions"].sum() / table["episodes"].sum()),
            "goals_mean": float(table["goals"].mean()),
            "goals_std": float(table["goals"].std(ddof=1)),
            "goals_max": int(table["goals"].max()),
            "collision_rate": float(table["collisions"].sum() / table["episodes"].sum()),
        }
    return {"paper": PAPER_ID, "profile": profile, "env": env, "agent": variant,
            "episodes_per_run": episodes, "runs": config.evaluations, "seed": seed,
            "reading": dataclasses.asdict(reading_of(config)),
            "per_seed": per_seed}  # fmt: skip


# -- one search, step by step (Fig. 10) -------------------------------------------------------


def search_trace(
    model_path: Path,
    agent: str,
    seed: int,
    max_episodes: int = 20,
    reading: SearchReading | None = None,
) -> pd.DataFrame:
    """One test episode that searches, detects and then reaches the can, step by step: pose,
    confidence, assumed goal and events — the first of ``max_episodes`` seeded episodes in
    which a goal is assumed before the arrival, else the last one tried."""
    env = make_env(0.05, reading=reading)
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


# -- a run's saved episodes: what the claims are measured on -------------------------------

PER_EPISODE_TABLE = "table3_per_episode"
"""The notebook's table of every test episode (the input of the two-level CIs)."""
PER_RUN_TABLE = "table3_per_test_run"
"""The notebook's table of every test run (the paper's Table 3 unit)."""


TEST_UNIT = ("variant", "seed", "goals", "collisions", "episodes")
"""The columns of a test unit (one test episode, or one test run) of :class:`RunData`."""


@dataclass(frozen=True)
class RunData:
    """What the claims are measured on, for one training budget.

    ``training``: every run's training episodes (``episodes.csv`` with ``variant`` and
    ``seed``); ``test``: test units with ``variant``, ``seed``, ``goals``, ``collisions`` and
    ``episodes``, one row per test episode or, where a run saved only those, per test run
    (``unit`` says which); ``parameters``: the run's config values (``config.to_dict()``).
    """

    training: pd.DataFrame
    parameters: Mapping[str, Any]
    test: pd.DataFrame = field(default_factory=lambda: pd.DataFrame(columns=list(TEST_UNIT)))
    unit: str = "episode"

    def span(self, which: str) -> tuple[float, float]:
        """The steps (after, up to] of ``first`` / ``last`` quarter of training, or of the
        ``learning`` quarter: the first quarter after learning starts."""
        total, start = float(self.parameters["total_steps"]), self.parameters["learning_starts"]
        return {
            "first": (0.0, total / 4),
            "last": (0.75 * total, total),
            "learning": (float(start), start + (total - start) / 4),
        }[which]

    def episodes(self, agent: str, which: str) -> pd.DataFrame:
        """``agent``'s training episodes that end in the span ``which`` (:meth:`span`)."""
        lo, hi = self.span(which)
        t = self.training
        return t[(t["variant"] == agent) & (t["timestep"] > lo) & (t["timestep"] <= hi)]


def test_units(per_episode: pd.DataFrame) -> pd.DataFrame:
    """Rows of :func:`~.evaluate.evaluate_runs` (one per test episode) as test units."""
    units = per_episode.assign(collisions=per_episode["collision"].astype(int), episodes=1)
    return units[list(TEST_UNIT)]


def load_saved_run(folder: Path) -> RunData | None:
    """The claims' inputs of a finished notebook run in ``folder`` (e.g. the paper profile's
    ``results/dqn_object_search/paper``), or None unless its run record, every run's training
    episodes and its test episodes (or, from runs that saved no episodes, its test runs) are
    all there."""
    record = read_record(folder)
    if record is None or record.get("status") != "complete":
        return None
    params = record["parameters"]
    frames = []
    for agent in AGENTS:
        for seed in params["seeds"]:
            path = folder / AGENTS_DIR / agent / f"seed{seed}" / EPISODES_FILE
            if not path.exists():
                return None
            frames.append(pd.read_csv(path).assign(variant=agent, seed=seed))
    if (folder / f"{PER_EPISODE_TABLE}.csv").exists():
        test, unit = test_units(pd.read_csv(folder / f"{PER_EPISODE_TABLE}.csv")), "episode"
    elif (folder / f"{PER_RUN_TABLE}.csv").exists():
        runs = pd.read_csv(folder / f"{PER_RUN_TABLE}.csv")
        test, unit = runs[list(TEST_UNIT)], "test run"
    else:
        return None
    return RunData(pd.concat(frames, ignore_index=True), params, test, unit)


# -- the two detectors on the same views, and how well they agree (section 5) ---------------


def detector_agreement(views: int, seed: int) -> pd.DataFrame:
    """Random robot poses in the search arena, each seen by both detectors.

    One row per view: the true distance and bearing of the can from the robot, whether each
    detector reports it, their confidences, and each one's position error (m) against the
    can's true position.
    """
    env = make_env(0.0).unwrapped
    env.reset(seed=seed)
    rng = np.random.default_rng(seed)
    geometric = GeometricDetector(mount=CAMERA_MOUNT)
    pixel = ColourDetector(mount=CAMERA_MOUNT)
    rows = []
    while len(rows) < views:
        tx, ty = env.target
        # stand 0.6-4 m from the can, facing it within +-60 degrees, so most views can see it
        r, a = rng.uniform(0.6, 4.0), rng.uniform(-math.pi, math.pi)
        x, y = tx + r * math.cos(a), ty + r * math.sin(a)
        if not env.arena.is_free(x, y, env.robot.radius + 0.05):
            continue
        yaw = math.atan2(ty - y, tx - x) + rng.uniform(-math.pi / 3, math.pi / 3)
        env.robot.reset(x, y, yaw)
        row: dict[str, Any] = {"distance": r, "bearing": math.atan2(
            math.sin(math.atan2(ty - y, tx - x) - yaw), math.cos(math.atan2(ty - y, tx - x) - yaw)
        )}  # fmt: skip
        for name, det in (("geometric", geometric), ("pixel", pixel)):
            d = det.detect(env.robot, env.target_id)
            row[f"{name}_seen"] = d.position is not None
            row[f"{name}_confidence"] = d.confidence
            if d.position is None:
                row[f"{name}_error_m"] = math.nan
            else:
                c, s = math.cos(yaw), math.sin(yaw)
                wx = x + c * d.position[0] - s * d.position[1]
                wy = y + s * d.position[0] + c * d.position[1]
                row[f"{name}_error_m"] = math.hypot(wx - tx, wy - ty)
        rows.append(row)
        if len(rows) % 25 == 0:  # move the can now and then, for varied backgrounds
            env.place((x, y, yaw), env.arena.sample_free(rng, 0.3))
    env.close()
    return pd.DataFrame(rows)


def agreement_summary(views: pd.DataFrame) -> pd.DataFrame:
    """Detection rates, agreement and position errors of the two detectors."""
    both = views["geometric_seen"] & views["pixel_seen"]
    assumed = (views["geometric_confidence"] >= 0.7) == (views["pixel_confidence"] >= 0.7)
    rows = [
        ("views", len(views)),
        ("geometric detection rate", views["geometric_seen"].mean()),
        ("pixel detection rate", views["pixel_seen"].mean()),
        ("seen by both or neither", (views["geometric_seen"] == views["pixel_seen"]).mean()),
        ("same side of the 0.70 threshold", assumed.mean()),
        ("pixel position error, median (m)", views.loc[both, "pixel_error_m"].median()),
        ("pixel position error, 90th pct (m)", views.loc[both, "pixel_error_m"].quantile(0.9)),
        (
            "confidence difference, median |geo - pixel|",
            (views.loc[both, "geometric_confidence"] - views.loc[both, "pixel_confidence"])
            .abs()
            .median(),
        ),
    ]
    return pd.DataFrame(rows, columns=["quantity", "value"])
