"""Validation runs for quick's entropy weight (issue #19; not part of the notebook).

Rule, written before any of these runs (README.md beside this file):
adopt entropy_coef = 0.001 at the quick profile in place of 0.01 only if A3C agents trained
with quick's other settings on validation seeds 500, 501 and 502 reach, greedily, on the
validation terrains (seeds VALIDATION_SEED + k, k < 20, of the 100 m² cells at 90 % and 80 %
traversability: 40 episodes per agent, terrains no test uses),
  (a) a mean success over the three seeds at least 0.10 above that of the agents trained
      with 0.01 on the same seeds, and
  (b) a higher success on at least two of the three seeds.
Otherwise quick keeps 0.01 (the paper's). The two-level bootstrap CI of the difference is
reported beside the decision, not used by it. (The rule ran here as a local function; after
the runs it moved, unchanged, into the package as
roughnav.papers.a3c_rough_terrain.analysis.decide_entropy, and a test checks that it gives the
committed result.json from the committed validation_episodes.csv.)

Run from the repository root (about 30 minutes on the 2-core machine, one agent at a time,
its two workers on the two cores):
    .venv/bin/python results/a3c_rough_terrain/validation/entropy/validate.py
It trains into runs/ beside it through the package's own trainer (run records included) and
writes result.json; the committed record keeps each run's train.json and episodes.csv, not
its weights.
"""

import dataclasses
import json
from pathlib import Path

import pandas as pd

from roughnav.experiment import parallel_map, run_all
from roughnav.papers.a3c_rough_terrain import train
from roughnav.papers.a3c_rough_terrain.analysis import decide_entropy
from roughnav.papers.a3c_rough_terrain.config import A3cRoughTerrainConfig
from roughnav.papers.a3c_rough_terrain.evaluate import VALIDATION_SEED, load_policy, run_episodes
from roughnav.papers.a3c_rough_terrain.train import POLICY_FILE, VARIANT

HERE = Path(__file__).resolve().parent
SEEDS = (500, 501, 502)
COEFS = (0.01, 0.001)
CELLS = ((100, 0.9), (100, 0.8))
EPISODES = 20


def config_of(coef: float) -> A3cRoughTerrainConfig:
    quick = A3cRoughTerrainConfig.for_profile("quick")
    return dataclasses.replace(quick, seeds=SEEDS, entropy_coef=coef)


def judge(job: tuple) -> pd.DataFrame:
    coef, seed, path, size, trav = job
    config = config_of(coef)
    table = run_episodes(load_policy(VARIANT, Path(path)), size, trav, EPISODES,
                         depth_size=config.depth_size, elevation_cells=config.elevation_cells,
                         physics_hz=config.physics_hz, stuck_rule=config.stuck_rule,
                         seed_base=VALIDATION_SEED)  # fmt: skip
    return table.assign(entropy_coef=coef, seed=seed, cell=f"{size}_{round(trav * 100)}")


if __name__ == "__main__":
    specs = [(c, s) for c in COEFS for s in train.run_specs(config_of(c), HERE / "runs" / str(c))]
    run_all([s for _, s in specs], processes=2, progress=False)
    jobs = [(c, s.seed, str(s.run_dir / POLICY_FILE), size, trav)
            for c, s in specs for size, trav in CELLS]  # fmt: skip
    episodes = pd.concat(parallel_map(judge, jobs, processes=2, progress=False))
    episodes.to_csv(HERE / "validation_episodes.csv", index=False)
    result = decide_entropy(episodes)
    result["wall_seconds_per_run"] = {
        f"{c}/{s.seed}": json.loads((s.run_dir / "train.json").read_text())["wall_seconds"]
        for c, s in specs
    }
    (HERE / "result.json").write_text(json.dumps(result, indent=1) + "\n")
    print(json.dumps(result, indent=1))
