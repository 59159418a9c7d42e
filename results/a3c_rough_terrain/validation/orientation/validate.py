"""Validation runs for how quick's network reads the orientation (issue #19; not part of the
notebook).

Rule, written before any of these runs (README.md beside this file):
adopt bearing_encoding = "sincos" with orientation_skip = True ("sincos+skip") at the quick
profile in place of the paper's reading ("angle": roll, pitch and goal bearing / pi through
the orientation layer alone) only if A3C agents trained with quick's other settings on
validation seeds 500, 501 and 502 reach, greedily, on the validation terrains (seeds
VALIDATION_SEED + k, k < 20, of the 100 m² cells at 90 % and 80 % traversability: 40 episodes
per agent, terrains no test uses),
  (a) a mean success over the three seeds at least 0.10 above that of the "angle" agents, and
  (b) a higher success on at least two of the three seeds.
Otherwise quick keeps "angle". The two-level bootstrap CI of the difference is reported
beside the decision, not used by it. The "angle" agents are the entropy validation's
(../entropy: its 0.01 weight is quick's current configuration, trained on the same seeds in
session 19 and judged on the same 40 terrains per agent); they are not trained again. The
rule is roughnav.papers.a3c_rough_terrain.analysis.decide_setting with ORIENTATION_RULE.

Run from the repository root (about 12 minutes on the 2-core machine, one agent at a time,
its two workers on the two cores):
    .venv/bin/python results/a3c_rough_terrain/validation/orientation/validate.py
It trains into runs/ beside it through the package's own trainer (run records included) and
writes validation_episodes.csv (both readings' episodes) and result.json; the committed
record keeps each run's train.json and episodes.csv, not its weights.
"""

import dataclasses
import json
from pathlib import Path

import pandas as pd

from roughnav.experiment import parallel_map, run_all
from roughnav.papers.a3c_rough_terrain import train
from roughnav.papers.a3c_rough_terrain.analysis import (
    ENTROPY_VALIDATION,
    ORIENTATION_RULE,
    decide_setting,
)
from roughnav.papers.a3c_rough_terrain.config import A3cRoughTerrainConfig
from roughnav.papers.a3c_rough_terrain.evaluate import VALIDATION_SEED, load_policy, run_episodes
from roughnav.papers.a3c_rough_terrain.train import POLICY_FILE, VARIANT

HERE = Path(__file__).resolve().parent
SEEDS = (500, 501, 502)
CELLS = ((100, 0.9), (100, 0.8))
EPISODES = 20
COLUMN = "orientation"


def candidate_config() -> A3cRoughTerrainConfig:
    quick = A3cRoughTerrainConfig.for_profile("quick")
    return dataclasses.replace(quick, seeds=SEEDS, bearing_encoding="sincos",
                               orientation_skip=True)  # fmt: skip


def judge(job: tuple) -> pd.DataFrame:
    seed, path, size, trav = job
    config = candidate_config()
    table = run_episodes(load_policy(VARIANT, Path(path)), size, trav, EPISODES,
                         depth_size=config.depth_size, elevation_cells=config.elevation_cells,
                         physics_hz=config.physics_hz, stuck_rule=config.stuck_rule,
                         seed_base=VALIDATION_SEED)  # fmt: skip
    return table.assign(seed=seed, cell=f"{size}_{round(trav * 100)}")


def current_episodes() -> pd.DataFrame:
    """The "angle" agents' validation episodes: the entropy validation's 0.01 weight."""
    table = pd.read_csv(ENTROPY_VALIDATION / "validation_episodes.csv")
    table = table[table["entropy_coef"] == 0.01].drop(columns="entropy_coef")
    assert sorted(table["seed"].unique()) == list(SEEDS)
    return table


if __name__ == "__main__":
    specs = train.run_specs(candidate_config(), HERE / "runs" / ORIENTATION_RULE["candidate"])
    run_all(specs, processes=2, progress=False)
    jobs = [(s.seed, str(s.run_dir / POLICY_FILE), size, trav)
            for s in specs for size, trav in CELLS]  # fmt: skip
    new = pd.concat(parallel_map(judge, jobs, processes=2, progress=False))
    episodes = pd.concat([current_episodes().assign(**{COLUMN: ORIENTATION_RULE["current"]}),
                          new.assign(**{COLUMN: ORIENTATION_RULE["candidate"]})])  # fmt: skip
    episodes.to_csv(HERE / "validation_episodes.csv", index=False)
    result = decide_setting(episodes, COLUMN, ORIENTATION_RULE)
    result["wall_seconds_per_run"] = {
        f"{ORIENTATION_RULE['candidate']}/{s.seed}": json.loads(
            (s.run_dir / "train.json").read_text()
        )["wall_seconds"]
        for s in specs
    }
    (HERE / "result.json").write_text(json.dumps(result, indent=1) + "\n")
    print(json.dumps(result, indent=1))
