"""Validation runs for the reward-constants choice of issue #18 (not part of the notebook).

Rule, written before any of these runs and before the sweep's robotis points finished:
adopt reward_constants=robotis4 in place of the paper's only if DDQN trained on validation
seeds 100-102 under it has (a) collisions per episode < 0.2, (b) >= 100 cans per 100
episodes, and (c) fewer collisions per episode than DDQN under the paper's constants on the
same validation seeds; all on evaluation seeds 7000 + 10 x seed (5 test runs x 100 episodes
per agent, the Table 3 protocol), which no notebook run uses. Otherwise keep the paper's.

Run from the repository root (about 16 minutes on the 2-core machine, two agents at a time):
    .venv/bin/python results/dqn_object_search/validation/reward_constants/validate.py
It trains into runs/ beside it; the committed record keeps each run's train.json and
episodes.csv, not its weights.
"""
import dataclasses, json, sys
from pathlib import Path
from roughnav.experiment import run_all, parallel_map
from roughnav.papers.dqn_object_search import train, evaluate
from roughnav.papers.dqn_object_search.config import DqnObjectSearchConfig, reading_of

HERE = Path(__file__).resolve().parent


def config_of(r):
    return dataclasses.replace(DqnObjectSearchConfig().for_profile("quick"),
                               seeds=(100, 101, 102), reward_constants=r)


def judge(job):
    r, seed, path = job
    config = config_of(r)
    t = evaluate.evaluate(Path(path), "ddqn", 5, 100, 7000 + 10 * seed,
                          config.detector_noise, reading_of(config))
    return {"goals_per_100": float(100 * t["goals"].sum() / t["episodes"].sum()),
            "collisions_per_episode": float(t["collisions"].sum() / t["episodes"].sum())}


if __name__ == "__main__":
    rewards = sys.argv[1:] or ["paper", "robotis4"]
    specs = []
    for r in rewards:
        specs += [(r, s) for s in train.run_specs(config_of(r), HERE / "runs" / r)
                  if s.variant == "ddqn"]
    run_all([s for _, s in specs], processes=2, progress=False)
    jobs = [(r, s.seed, str(s.run_dir / "model.zip")) for r, s in specs]
    rows = parallel_map(judge, jobs, processes=2, progress=False)
    out = {f"{r}/{seed}": row for (r, seed, _), row in zip(jobs, rows)}
    for k, v in out.items():
        print(k, v, flush=True)
    (HERE / "result.json").write_text(json.dumps(out, indent=1))
