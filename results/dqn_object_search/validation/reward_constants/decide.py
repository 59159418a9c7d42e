"""Applies the rule of notebooks/dqn_object_search.sweeps.yaml (readings_reward, written
before these runs) to result.json and writes decision.json. Run from the repository root:
    .venv/bin/python results/dqn_object_search/validation/reward_constants/decide.py"""
import json
from pathlib import Path

here = Path(__file__).parent
result = json.loads((here / "result.json").read_text())


def mean(reward, key):
    values = [v[key] for k, v in result.items() if k.startswith(reward + "/")]
    return sum(values) / len(values)


c4, c0 = mean("robotis4", "collisions_per_episode"), mean("paper", "collisions_per_episode")
g4 = mean("robotis4", "goals_per_100")
tests = {"collisions_below_0.2": c4 < 0.2, "goals_at_least_100": g4 >= 100,
         "fewer_collisions_than_paper": c4 < c0}
decision = {"robotis4_collisions_per_episode": round(c4, 4),
            "paper_collisions_per_episode": round(c0, 4),
            "robotis4_goals_per_100": round(g4, 2), "paper_goals_per_100":
            round(mean("paper", "goals_per_100"), 2), "tests": tests,
            "adopt_robotis4": all(tests.values()),
            "n": "3 validation seeds (100-102) x 5 test runs x 100 episodes, means over seeds"}
(here / "decision.json").write_text(json.dumps(decision, indent=1) + "\n")
print(json.dumps(decision, indent=1))
