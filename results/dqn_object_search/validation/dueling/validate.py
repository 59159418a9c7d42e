"""Validation runs for SB2's dueling head at quick (issue #18; not part of the notebook).

Rule (roughnav.papers.dqn_object_search.sweeps.DUELING_RULE), written before any of these
runs: adopt dueling=True for quick in place of a plain MLP only if DDQN with the head, trained
at the quick budget on validation seeds 100-102, has (a) a mean of collisions per test episode
at least 0.03 below the plain MLP's on the same seeds, (b) fewer collisions on at least 2 of
the 3 seeds, and (c) a mean of cans per 100 episodes at most 10 below the plain MLP's; each
agent through 5 test runs x 100 episodes on evaluation seeds 7000 + 10 x seed (the Table 3
protocol), which no notebook run uses. Otherwise quick keeps the plain MLP.

Run from the repository root (two agents at a time):
    .venv/bin/python results/dqn_object_search/validation/dueling/validate.py
It trains into runs/ beside it (the committed record keeps each run's train.json and
episodes.csv, not its weights), writes every test episode to episodes.csv and the rule's
outcome to decision.json.
"""

import dataclasses
import json
from pathlib import Path

import pandas as pd

from roughnav.experiment import parallel_map, run_all
from roughnav.papers.dqn_object_search import evaluate, sweeps, train
from roughnav.papers.dqn_object_search.config import DqnObjectSearchConfig, reading_of

HERE = Path(__file__).resolve().parent
SEEDS = (100, 101, 102)


def config_of(dueling):
    quick = DqnObjectSearchConfig().for_profile("quick")
    return dataclasses.replace(quick, seeds=SEEDS, dueling=dueling)


def judge(job):
    dueling, seed, path = job
    config = config_of(dueling)
    table = evaluate.evaluate_episodes(Path(path), "ddqn", 5, 100, 7000 + 10 * seed,
                                       config.detector_noise, reading_of(config))  # fmt: skip
    return table.assign(dueling=dueling, seed=seed)


if __name__ == "__main__":
    specs = []
    for dueling in (False, True):
        arm = "dueling" if dueling else "plain"
        specs += [(dueling, s) for s in train.run_specs(config_of(dueling), HERE / "runs" / arm)
                  if s.variant == "ddqn"]  # fmt: skip
    run_all([s for _, s in specs], processes=2, progress=False)
    jobs = [(dueling, s.seed, str(s.run_dir / "model.zip")) for dueling, s in specs]
    episodes = pd.concat(parallel_map(judge, jobs, processes=2, progress=False))
    columns = ["dueling", "seed", "evaluation", "episode", "goals", "collision", "steps"]
    episodes[columns].to_csv(HERE / "episodes.csv", index=False)
    decision = sweeps.decide_dueling(episodes)
    (HERE / "decision.json").write_text(json.dumps(decision, indent=1) + "\n")
    print(sweeps.dueling_validation_sentence(HERE))
