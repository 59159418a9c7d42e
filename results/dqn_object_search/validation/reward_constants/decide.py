"""Applies the rule of notebooks/dqn_object_search.sweeps.yaml (readings_reward, written
before these runs; in the package as roughnav.papers.dqn_object_search.sweeps.REWARD_RULE) to
result.json and writes decision.json. Run from the repository root:
    .venv/bin/python results/dqn_object_search/validation/reward_constants/decide.py"""

import json
from pathlib import Path

from roughnav.papers.dqn_object_search.sweeps import decide_reward_constants

here = Path(__file__).parent
decision = decide_reward_constants(json.loads((here / "result.json").read_text()))
decision["n"] = "3 validation seeds (100-102) x 5 test runs x 100 episodes, means over seeds"
(here / "decision.json").write_text(json.dumps(decision, indent=1) + "\n")
print(json.dumps(decision, indent=1))
