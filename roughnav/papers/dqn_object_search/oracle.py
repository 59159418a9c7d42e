"""Oracle ceilings of the target search: how many cans a scripted robot can reach per 100
episodes under each reading of the paper's episode rules (issue #18).

Two scripted searchers drive a *ghost* robot (``solid=False``: obstacles neither stop nor
penalise it) at the paper's fixed 0.15 m/s with its five yaw rates:

* ``perfect`` knows where the can is from the first step and pursues it: no robot with these
  actions does better, so its count is a ceiling for the reading;
* ``detector`` knows only what our detector model reports: it turns on the spot until the
  tracker assumes a goal, pursues the assumed goal, and, when a full turn shows nothing,
  drives on to the next scan point. It is a floor of what the detector allows, not a ceiling.

A reading under which even ``perfect`` cannot exceed the paper's best test run (Table 3: 171
cans in 100 episodes) cannot be the paper's.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable, Iterable, Mapping
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

import roughnav  # noqa: F401  (registers the envs)
from roughnav.envs.object_search import YAW_RATES, ObjectSearchEnv, SearchReading
from roughnav.evaluation import two_level_bootstrap
from roughnav.experiment import Progress, RunSpec
from roughnav.papers.dqn_object_search.config import DqnObjectSearchConfig, OracleParams
from roughnav.papers.dqn_object_search.train import make_env
from roughnav.sim.sensors import wrap_angle

KNOWLEDGE = ("perfect", "detector")
"""What a scripted searcher knows of the can: its true position, or our detector's reports."""
PAPER_BEST_RUN = 171
"""The paper's best test run, cans in 100 episodes (Table 3, DDQN's max)."""
PAPER_DDQN_MEAN = 158.0
"""The paper's DDQN mean, cans per 100 test episodes (Table 3)."""
ORACLE_SEED = 900_200
"""Seed of the oracle episodes: outside the training and test seeds of the notebook."""
CEILINGS_FILE = "ceilings.csv"
READINGS = {
    f"{limit} / {spawn} / {dt} s": SearchReading(step_limit=limit, spawn=spawn, control_dt=dt)
    for limit, spawn, dt in itertools.product(("episode", "target"), ("arena", "box", "near"),
                                              (0.36, 0.2))
}  # fmt: skip
"""The candidate readings the oracle judges: step limit x spawn x control period. Whether the
can survives a reset and the reward constants do not change what a ghost robot can reach."""
SCAN_POINTS = ((1.5, 0.0), (0.0, 1.5), (-1.5, 0.0), (0.0, -1.5))
"""Where the ``detector`` searcher drives to look again when a full turn showed nothing: the
middles of the four half-arenas, each within the detector's reach of most of its half."""


def pursuit_action(pose: tuple[float, float, float], target: tuple[float, float], dt: float) -> int:
    """The action whose yaw rate, held for ``dt``, leaves the smallest bearing error to
    ``target`` (ties: the first, i.e. the leftmost)."""
    x, y, yaw = pose
    error = wrap_angle(math.atan2(target[1] - y, target[0] - x) - yaw)
    residual = [abs(wrap_angle(error - rate * dt)) for rate in YAW_RATES]
    return int(np.argmin(residual))


class ScriptedSearcher:
    """A searcher of :data:`KNOWLEDGE` over an :class:`ObjectSearchEnv` (see the module)."""

    def __init__(self, knowledge: str) -> None:
        if knowledge not in KNOWLEDGE:
            raise ValueError(f"knowledge: unknown {knowledge!r}; allowed: {', '.join(KNOWLEDGE)}")
        self.knowledge = knowledge
        self.reset()

    def reset(self) -> None:
        self._turned, self._scan = 0.0, None

    def __call__(self, env: ObjectSearchEnv) -> int:
        assert env.robot is not None
        s = env.robot.state()
        pose, dt = (s.x, s.y, s.yaw), env.world.control_dt
        if self.knowledge == "perfect":
            return pursuit_action(pose, (float(env.target[0]), float(env.target[1])), dt)
        if env.tracker.goal is not None:
            self._turned, self._scan = 0.0, None
            return pursuit_action(pose, env.tracker.goal, dt)
        if self._scan is not None:
            if math.dist((s.x, s.y), self._scan) > 0.3:
                return pursuit_action(pose, self._scan, dt)
            self._scan, self._turned = None, 0.0
        if self._turned < 2.0 * math.pi:
            self._turned += YAW_RATES[0] * dt
            return 0
        # a full turn showed nothing: drive to the next scan point, farthest first
        self._scan = max(SCAN_POINTS, key=lambda p: math.dist(p, (s.x, s.y)))
        return pursuit_action(pose, self._scan, dt)


def run_searcher(
    reading: SearchReading,
    knowledge: str,
    episodes: int,
    seed: int,
    detector_noise: float = 0.05,
    progress: Callable[[int], None] | None = None,
) -> pd.DataFrame:
    """``episodes`` episodes of the ghost robot under ``reading``: one row each with the cans
    reached, the steps taken and how it ended (``timeout`` or ``cap``)."""
    env = make_env(detector_noise, reading=reading, solid=False)
    base: ObjectSearchEnv = env.unwrapped  # type: ignore[assignment]
    searcher = ScriptedSearcher(knowledge)
    rows = []
    env.reset(seed=seed)
    for episode in range(episodes):
        searcher.reset()
        steps, done, info = 0, False, {}
        while not done:
            _, _, terminated, truncated, info = env.step(searcher(base))
            steps += 1
            done = terminated or truncated
        capped = reading.step_limit == "target" and info["attempt_steps"] < 100
        rows.append({"episode": episode, "goals": int(info["goals_reached"]), "steps": steps,
                     "end": "cap" if capped else "timeout"})  # fmt: skip
        if progress is not None:
            progress(1)
        env.reset()
    env.close()
    return pd.DataFrame(rows)


def ceilings(
    readings: Mapping[str, SearchReading],
    episodes: int,
    seed: int,
    knowledge: Iterable[str] = KNOWLEDGE,
    detector_noise: float = 0.05,
    progress: Callable[[int], None] | None = None,
) -> pd.DataFrame:
    """Cans per 100 episodes of each searcher under each reading, with a 95 % bootstrap CI
    over its episodes and the share of episodes cut by :data:`~roughnav.envs.object_search.
    TARGET_CAP` (a cut episode makes the count a lower bound of what the searcher can do)."""
    rows = []
    for name, reading in readings.items():
        for k in knowledge:
            per_episode = run_searcher(reading, k, episodes, seed, detector_noise, progress)
            goals = per_episode["goals"].to_numpy(dtype=float)
            est = two_level_bootstrap([goals], "mean", seed=seed)  # one seed: its episodes
            lo, hi = est.low, est.high
            rows.append({
                "reading": name, "searcher": k, "step_limit": reading.step_limit,
                "spawn": reading.spawn, "control_dt": reading.control_dt,
                "goals_per_100": 100.0 * goals.mean(), "ci_low": 100.0 * lo,
                "ci_high": 100.0 * hi, "cut_share": float((per_episode["end"] == "cap").mean()),
                "episodes": episodes,
            })  # fmt: skip
    return pd.DataFrame(rows)


def ruled_out(table: pd.DataFrame, best_run: float = PAPER_BEST_RUN) -> pd.Series:
    """The rule, fixed before the oracle ran: a reading is ruled out when the upper end of the
    ``perfect`` searcher's 95 % CI lies below the paper's best test run. True/False per row
    of :func:`ceilings` (the ``detector`` rows take their reading's verdict)."""
    perfect = table[table["searcher"] == "perfect"].set_index("reading")["ci_high"] < best_run
    return table["reading"].map(perfect).astype(bool)


def run_specs(config: DqnObjectSearchConfig, root: Path) -> list[RunSpec]:
    """One oracle run per searcher over all :data:`READINGS` (two, so they run side by side)."""
    total = config.oracle_episodes * len(READINGS)
    params = OracleParams(total_steps=total, episodes=config.oracle_episodes,
                          detector_noise=config.detector_noise)  # fmt: skip
    return [
        RunSpec(
            f"oracle_{k}",
            ORACLE_SEED,
            params,
            root,
            f"{__name__}:train",
            artifacts=(CEILINGS_FILE,),
        )
        for k in KNOWLEDGE
    ]


def train(spec: RunSpec, out_dir: Path, progress: Progress) -> dict[str, Any]:
    """The trainer of an oracle run: the ceilings of its searcher, written to ceilings.csv."""
    p = spec.params
    if not isinstance(p, OracleParams):
        raise TypeError(f"{spec.key}: expected OracleParams, got {type(p).__name__}")
    knowledge = spec.variant.removeprefix("oracle_")
    table = ceilings(READINGS, p.episodes, spec.seed, (knowledge,), p.detector_noise, progress)
    table.to_csv(out_dir / CEILINGS_FILE, index=False)
    return {"readings": len(READINGS), "episodes": p.episodes}


def load_ceilings(specs: Iterable[RunSpec]) -> pd.DataFrame:
    """The ceilings of finished oracle runs, with the :func:`ruled_out` column."""
    table = pd.concat([pd.read_csv(s.artifact(CEILINGS_FILE)) for s in specs], ignore_index=True)
    table["ruled_out"] = ruled_out(table)
    return table


def reading_name(reading: SearchReading) -> str:
    """The :data:`READINGS` key of ``reading`` (its step limit, spawn and control period)."""
    return f"{reading.step_limit} / {reading.spawn} / {reading.control_dt} s"


def ceilings_sentence(table: pd.DataFrame, adopted: SearchReading, literal: SearchReading) -> str:
    """What the ceilings say, assembled from ``table`` (:func:`load_ceilings`): the readings
    ruled out, the literal reading's ceilings and the adopted reading's."""

    def cell(name: str, searcher: str) -> str:
        row = table[(table["reading"] == name) & (table["searcher"] == searcher)].iloc[0]
        bound = " (a lower bound: some episodes were cut)" if row["cut_share"] > 0 else ""
        return f"{row['goals_per_100']:.0f} [{row['ci_low']:.0f}, {row['ci_high']:.0f}]{bound}"

    n = int(table["episodes"].iloc[0])
    out = sorted(set(table.loc[table["ruled_out"], "reading"]), key=list(READINGS).index)
    lit, ado = reading_name(literal), reading_name(adopted)
    text = (
        f"Ruled out (the perfect searcher's CI below the paper's best run, {PAPER_BEST_RUN}): "
        + (", ".join(f"`{r}`" for r in out) if out else "none")
        + f". Under the literal reading `{lit}` a perfect searcher reaches {cell(lit, 'perfect')} "
        f"cans per 100 episodes and our detector searcher {cell(lit, 'detector')}; "
        f"under the adopted `{ado}`, {cell(ado, 'perfect')} and {cell(ado, 'detector')} "
        f"(95 % bootstrap CIs over {n} episodes each)."
    )
    row = table.set_index(["reading", "searcher"])["goals_per_100"]
    if (lit, "perfect") in row.index:
        share = PAPER_DDQN_MEAN / row[lit, "perfect"]
        times = PAPER_DDQN_MEAN / row[lit, "detector"]
        text += (
            f" The paper's DDQN mean ({PAPER_DDQN_MEAN:.0f}) is {share:.0%} of the perfect "
            f"searcher's count under the literal reading and {times:.1f} times the detector "
            "searcher's."
        )
    return text
