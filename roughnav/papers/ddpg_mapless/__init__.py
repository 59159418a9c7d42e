"""Yuan, "Mapless Navigation Using Deep-RL Algorithms" (after Tai, Paolo & Liu, IROS 2017).

A DDPG agent that sees ten sparse range findings, the target in polar coordinates and its own
previous velocity learns to drive a TurtleBot-sized robot to targets in a 4 x 4 m arena,
trained with a two-stage curriculum (no obstacles, then obstacles) and compared with a
from-scratch ablation and with an OMPL RRT* planner that knows the map.

Modules:

- ``config``: the typed config (fields with their sources, profiles), the paper's names
  (variants, evaluation worlds), the typed run parameters :class:`DdpgMaplessParams` and
  the paper's entry ``PAPER``; the only module the registry imports.
- ``train``: the run specs (one per variant and seed) and the trainer.
- ``evaluate``: loading agents, driving them to targets (test episodes), the evaluation
  tables and the ``roughnav evaluate ddpg_mapless`` front.
- ``analysis``: training curves, aggregation, time-out (stall) analysis, the Fig. 5 (RRT*)
  and Fig. 6 (reaction) experiments and the sweep tables.
- ``figures``: the sweep figures (``roughnav sweep ddpg_mapless``).

This ``__init__`` imports nothing, so a trainer's recorded sources are only what it uses.
"""
