"""Validation runs for lower entropy weights at quick (issue #19; not part of the notebook).

Rules, written before any of these runs (README.md beside this file): each candidate weight,
zeta = 0.001 and zeta = 0, is judged against the paper's 0.01 by the test of the earlier
validations: A3C agents trained with quick's other settings on validation seeds 500, 501 and
502 reach, greedily, on the validation terrains (seeds VALIDATION_SEED + k, k < 20, of the
100 m² cells at 90 % and 80 % traversability: 40 episodes per agent, terrains no test uses),
  (a) a mean success over the three seeds at least 0.10 above that of the 0.01 agents, and
  (b) a higher success on at least two of the three seeds.
Of the candidates that pass, quick adopts the one with the higher mean success (the larger
weight on a tie); with none passing, quick keeps 0.01. The two-level bootstrap CIs of the
differences are reported beside the decision, not used by it. The 0.01 agents are the
orientation validation's "sincos+skip" agents (../orientation: quick's configuration since
that validation, trained on the same seeds and judged on the same 40 terrains per agent), as
the GAE validation used them; they are not trained again. The rules are
roughnav.papers.a3c_rough_terrain.validation.ENTROPY_LOW_RULES (analysis.ENTROPY_LOW_RULES when
these runs were made; moved after them, unchanged), applied by decide_entropy_low.

Run from the repository root (about 12 minutes on the 2-core machine):
    .venv/bin/python results/a3c_rough_terrain/validation/entropy_low/validate.py
It trains into runs/ beside it through the package's own trainer (run records included) and
writes validation_episodes.csv (every weight's episodes) and result.json; the committed
record keeps each run's train.json and episodes.csv, not its weights.
"""

import dataclasses
import json
from pathlib import Path

import pandas as pd

from roughnav.papers.a3c_rough_terrain.analysis import ORIENTATION_RULE, ORIENTATION_VALIDATION
from roughnav.papers.a3c_rough_terrain.config import A3cRoughTerrainConfig
from roughnav.papers.a3c_rough_terrain.validation import (
    ENTROPY_LOW_RULES,
    SEEDS,
    decide_entropy_low,
    train_and_judge,
)

HERE = Path(__file__).resolve().parent
COLUMN = "entropy_coef"


def current_episodes() -> pd.DataFrame:
    """The 0.01 agents' validation episodes: the orientation validation's "sincos+skip"
    agents."""
    table = pd.read_csv(ORIENTATION_VALIDATION / "validation_episodes.csv")
    table = table[table["orientation"] == ORIENTATION_RULE["candidate"]]
    assert sorted(table["seed"].unique()) == list(SEEDS)
    return table.drop(columns="orientation")


if __name__ == "__main__":
    quick = A3cRoughTerrainConfig.for_profile("quick")
    current = ENTROPY_LOW_RULES[0]["current"]
    assert (quick.bearing_encoding, quick.orientation_skip, quick.entropy_coef) == (
        "sincos", True, current)  # fmt: skip
    frames, seconds = [current_episodes().assign(**{COLUMN: current})], {}
    for rule in ENTROPY_LOW_RULES:
        coef = rule["candidate"]
        config = dataclasses.replace(quick, seeds=SEEDS, entropy_coef=coef)
        new, wall = train_and_judge(config, HERE / "runs" / str(coef))
        frames.append(new.assign(**{COLUMN: coef}))
        seconds.update({f"{coef}/{s}": t for s, t in wall.items()})
    episodes = pd.concat(frames)
    episodes.to_csv(HERE / "validation_episodes.csv", index=False)
    result = decide_entropy_low(episodes)
    result["wall_seconds_per_run"] = seconds
    (HERE / "result.json").write_text(json.dumps(result, indent=1) + "\n")
    print(json.dumps(result, indent=1))
