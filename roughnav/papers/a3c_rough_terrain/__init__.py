"""Zhang et al., "Robot Navigation of Environments with Unknown Rough Terrain Using Deep
Reinforcement Learning" (SSRR 2018): an LSTM actor-critic trained by A3C drives a Jaguar 4x4
to goals over generated hills, valleys and rubble from a depth image, an elevation map and
its orientation; Table I reports its success on new terrains by size and traversability.

The notebook ``notebooks/a3c_rough_terrain.py`` is a narrative over these modules:

- ``config``: the typed config with its profiles, the paper's constants (Table I's cells,
  the control period, the test seeds) and the typed run parameters; the only module the
  registry imports.
- ``network``: the paper's network (Figs. 2-3).
- ``train``: the run specs, the env of a run, the trainer (:mod:`roughnav.agents.a3c`) and
  the throughput measurement.
- ``evaluate``: the trained agents and the two baselines (straight to goal, random) as
  policies, the test episodes over Table I's cells, a recorded episode, and the
  ``roughnav evaluate a3c_rough_terrain`` front.
- ``analysis``: training curves, Table I, outcomes, the claims' estimates and verdicts.
- ``figures``: every figure.

This ``__init__`` imports nothing, so a trainer's recorded sources are only those it uses.
"""
