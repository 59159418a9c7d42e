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
from roughnav.papers.a3c_rough_terrain.analysis import decide_setting
from roughnav.papers.a3c_rough_terrain.config import A3cRoughTerrainConfig
from roughnav.papers.a3c_rough_terrain.evaluate import VALIDATION_SEED, load_policy, run_episodes
from roughnav.paths import RESULTS_DIR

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


ENTROPY_LOW_VALIDATION = RESULTS_DIR / "a3c_rough_terrain" / "validation" / "entropy_low"
"""The validation runs that judged lower entropy weights for quick once the network read the
orientation as sine and cosine (session 22's pilots found quick's policies all but uniform
after training: entropy 1.385 nats of log 4 = 1.386)."""

ENTROPY_LOW_RULES = (
    {"candidate": 0.001, "current": 0.01, "gain_at_least": 0.10, "seeds_higher": 2},
    {"candidate": 0.0, "current": 0.01, "gain_at_least": 0.10, "seeds_higher": 2},
)
"""The rules for giving quick a lower entropy weight than the paper's 0.01, written in
``validate.py`` before its runs: each candidate is judged against 0.01 by the test of
:data:`ENTROPY_RULE` (:func:`decide_setting`); of the candidates that pass, quick adopts the
one with the higher mean greedy success over the seeds (the larger weight, the paper's side,
on a tie); with none passing it keeps 0.01."""


def decide_entropy_low(episodes: pd.DataFrame) -> dict[str, Any]:
    """:data:`ENTROPY_LOW_RULES` applied to validation episodes (columns ``entropy_coef``,
    ``seed``, ``outcome``): each candidate's :func:`decide_setting` result, and the weight
    quick adopts (``entropy_coef_for_quick``)."""
    current = ENTROPY_LOW_RULES[0]["current"]
    judged = {}
    for rule in ENTROPY_LOW_RULES:
        pair = episodes[episodes["entropy_coef"].isin([rule["candidate"], current])]
        judged[str(rule["candidate"])] = decide_setting(pair, "entropy_coef", rule)
    passing = [r["candidate"] for r in ENTROPY_LOW_RULES if judged[str(r["candidate"])]["adopt"]]
    chosen = max(
        passing,
        key=lambda c: (judged[str(c)]["mean_success"][str(c)], c),
        default=current,
    )
    return {
        "candidates": judged,
        "rule": "each candidate: adopt if gain >= 0.1 and higher on >= 2 of 3 seeds; of those "
        "passing, the higher mean greedy success (the larger weight on a tie); none: keep "
        f"{current}",
        "adopt": bool(passing),
        "entropy_coef_for_quick": chosen,
    }


def entropy_low_sentence(folder: Path = ENTROPY_LOW_VALIDATION) -> str:
    """What the validation of the lower entropy weights decided, from its ``result.json``
    ("" where it is absent)."""
    path = folder / "result.json"
    if not path.is_file():
        return ""
    d = json.loads(path.read_text())
    current = str(ENTROPY_LOW_RULES[0]["current"])
    first = next(iter(d["candidates"].values()))
    parts = []
    for c, r in d["candidates"].items():
        ci = r["difference_ci"]
        parts.append(
            f"zeta = {c} {r['mean_success'][c]:.3f}, a difference of {ci['value']:+.3f} "
            f"[{ci['low']:+.3f}, {ci['high']:+.3f}], higher on {r['seeds_higher']} of "
            f"{len(r['success_per_seed'][c])} seeds ({'passes' if r['adopt'] else 'fails'})"
        )
    chosen = d["entropy_coef_for_quick"]
    verdict = (
        f"so quick adopts zeta = {chosen:g}"
        if d["adopt"]
        else f"so quick keeps the paper's {current}"
    )
    return (
        "The entropy weight again, with the orientation read as sine and cosine, by rules "
        f"written before the runs ({d['rule']}): greedy success on validation terrains (100 m² "
        f"at 90 and 80 %) {first['mean_success'][current]:.3f} with the paper's {current} "
        f"against {'; '.join(parts)} (95 % CIs, two-level bootstrap: "
        f"{first['difference_ci']['n']}), {verdict}."
    )
