"""The probe that found the wrong-way turning (session 20, exploratory: evidence for choosing
what to validate, not a result). It plays a saved agent greedily for up to 200 steps on
validation terrains 800,000-800,003 (100 m², 90 %) and counts its actions per goal-bearing
bin. Session 19's seed-0 agent is in git history:
    git show f7afb66:results/a3c_rough_terrain/quick/agents/a3c/seed0/policy.pt > /tmp/s19.pt
    .venv/bin/python results/a3c_rough_terrain/validation/orientation/probe.py /tmp/s19.pt
Its output is probe.txt beside this file. Actions: forward, backward, left, right; bearing /
pi, left positive (a goal on the left needs a left turn)."""

import collections
import sys
from pathlib import Path

import numpy as np

from roughnav.agents.a3c import A3CPolicy
from roughnav.papers.a3c_rough_terrain.evaluate import VALIDATION_SEED
from roughnav.papers.a3c_rough_terrain.train import make_env

policy = A3CPolicy.load(Path(sys.argv[1]))
env = make_env(size_m=10.0, traversability=0.9, depth_size=32, elevation_cells=48, physics_hz=60.0)
bins: dict[int, np.ndarray] = collections.defaultdict(lambda: np.zeros(4, dtype=int))
for k in range(4):
    obs, info = env.reset(seed=VALIDATION_SEED + k)
    policy.reset()
    for _ in range(200):
        action = policy.act(obs)
        bins[int(np.clip((float(obs["orientation"][2]) + 1) * 4, 0, 7))][action] += 1
        obs, _, terminated, truncated, info = env.step(action)
        if terminated or truncated:
            break
print("bearing / pi    forward backward left right")
for b in sorted(bins):
    print(f"{b / 4 - 1:+.2f}..{(b + 1) / 4 - 1:+.2f}   ", *bins[b])
