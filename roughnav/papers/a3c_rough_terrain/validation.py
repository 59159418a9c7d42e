"""Validation runs that choose a quick setting (issue #19): train a configuration's agents
through the package's trainer and judge them greedily on validation terrains, which no test
uses. The folders under ``results/a3c_rough_terrain/validation/`` each hold one such choice:
its rule (written before the runs), its ``validate.py``, its episodes and ``result.json``;
:func:`roughnav.papers.a3c_rough_terrain.analysis.decide_setting` applies the rule."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pandas as pd

from roughnav.experiment import parallel_map, run_all
from roughnav.papers.a3c_rough_terrain import train
from roughnav.papers.a3c_rough_terrain.config import A3cRoughTerrainConfig
from roughnav.papers.a3c_rough_terrain.evaluate import VALIDATION_SEED, load_policy, run_episodes

SEEDS = (500, 501, 502)
"""The validation seeds every validation trains (disjoint from the profiles' 0-4)."""
CELLS = ((100, 0.9), (100, 0.8))
"""The Table I cells the validation terrains come from: 100 m² at 90 % and 80 %."""
EPISODES = 20
"""Validation terrains per cell and agent (seeds VALIDATION_SEED + k, k < 20)."""


def _judge(job: tuple[Any, ...]) -> pd.DataFrame:
    config, seed, path, size, trav = job
    table = run_episodes(load_policy(train.VARIANT, Path(path)), size, trav, EPISODES,
                         depth_size=config.depth_size, elevation_cells=config.elevation_cells,
                         physics_hz=config.physics_hz, stuck_rule=config.stuck_rule,
                         seed_base=VALIDATION_SEED)  # fmt: skip
    return table.assign(seed=seed, cell=f"{size}_{round(trav * 100)}")


def train_and_judge(config: A3cRoughTerrainConfig, root: Path) -> tuple[pd.DataFrame, dict]:
    """Train ``config``'s seeds into ``root`` (one run at a time, its workers on the cores)
    and play each agent greedily on the validation terrains: the episodes (columns of
    :func:`run_episodes`, ``seed``, ``cell``) and each run's training wall time."""
    specs = train.run_specs(config, root)
    run_all(specs, processes=2, progress=False)
    jobs = [(config, s.seed, str(s.run_dir / train.POLICY_FILE), size, trav)
            for s in specs for size, trav in CELLS]  # fmt: skip
    episodes = pd.concat(parallel_map(_judge, jobs, processes=2, progress=False))
    seconds = {
        s.seed: json.loads((s.run_dir / "train.json").read_text())["wall_seconds"] for s in specs
    }
    return episodes, seconds
