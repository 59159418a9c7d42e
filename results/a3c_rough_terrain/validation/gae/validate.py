"""Validation runs for quick's advantage estimate (issue #19; not part of the notebook).

Rule, written before any of these runs (README.md beside this file):
adopt gae_lambda = 0.95 (generalised advantage estimation in the policy step) at the quick
profile in place of 1.0 (eq. 2's n-step advantage) only if A3C agents trained with quick's
other settings on validation seeds 500, 501 and 502 reach, greedily, on the validation
terrains (seeds VALIDATION_SEED + k, k < 20, of the 100 m² cells at 90 % and 80 %
traversability: 40 episodes per agent, terrains no test uses),
  (a) a mean success over the three seeds at least 0.10 above that of the lambda = 1.0
      agents, and
  (b) a higher success on at least two of the three seeds.
Otherwise quick keeps 1.0. The two-level bootstrap CI of the difference is reported beside
the decision, not used by it. The lambda = 1.0 agents are the orientation validation's
"sincos+skip" agents (../orientation: quick's configuration since that validation, trained
on the same seeds and judged on the same 40 terrains per agent); they are not trained again.
The rule is roughnav.papers.a3c_rough_terrain.analysis.decide_setting with GAE_RULE.

Run from the repository root (about 12 minutes on the 2-core machine):
    .venv/bin/python results/a3c_rough_terrain/validation/gae/validate.py
It trains into runs/ beside it through the package's own trainer (run records included) and
writes validation_episodes.csv (both settings' episodes) and result.json; the committed
record keeps each run's train.json and episodes.csv, not its weights.
"""

import dataclasses
import json
from pathlib import Path

import pandas as pd

from roughnav.papers.a3c_rough_terrain.analysis import (
    GAE_RULE,
    ORIENTATION_RULE,
    ORIENTATION_VALIDATION,
    decide_setting,
)
from roughnav.papers.a3c_rough_terrain.config import A3cRoughTerrainConfig
from roughnav.papers.a3c_rough_terrain.validation import SEEDS, train_and_judge

HERE = Path(__file__).resolve().parent
COLUMN = "gae_lambda"


def current_episodes() -> pd.DataFrame:
    """The lambda = 1.0 agents' validation episodes: the orientation validation's
    "sincos+skip" agents."""
    table = pd.read_csv(ORIENTATION_VALIDATION / "validation_episodes.csv")
    table = table[table["orientation"] == ORIENTATION_RULE["candidate"]]
    assert sorted(table["seed"].unique()) == list(SEEDS)
    return table.drop(columns="orientation")


if __name__ == "__main__":
    quick = A3cRoughTerrainConfig.for_profile("quick")
    assert (quick.bearing_encoding, quick.orientation_skip, quick.gae_lambda) == (
        "sincos", True, GAE_RULE["current"])  # fmt: skip
    config = dataclasses.replace(quick, seeds=SEEDS, gae_lambda=GAE_RULE["candidate"])
    new, seconds = train_and_judge(config, HERE / "runs" / str(GAE_RULE["candidate"]))
    episodes = pd.concat([current_episodes().assign(**{COLUMN: GAE_RULE["current"]}),
                          new.assign(**{COLUMN: GAE_RULE["candidate"]})])  # fmt: skip
    episodes.to_csv(HERE / "validation_episodes.csv", index=False)
    result = decide_setting(episodes, COLUMN, GAE_RULE)
    result["wall_seconds_per_run"] = {f"{GAE_RULE['candidate']}/{s}": t for s, t in seconds.items()}
    (HERE / "result.json").write_text(json.dumps(result, indent=1) + "\n")
    print(json.dumps(result, indent=1))
