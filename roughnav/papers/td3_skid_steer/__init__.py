"""Júnior et al., "TD3-Based DRL for Skid-Steering Robot Navigation in Multi-Scale
Environments": TD3 (Cimurs' goal-driven method) drives a skid-steering Husky to goals in three
worlds of different scales (A sparse, B mid-sized, C with narrow passages); the paper reports
the critic's convergence per world (Table I) and the B-trained model's transfer (Figs. 9-11).

The notebook ``notebooks/td3_skid_steer.py`` is a narrative over these modules:

- ``config``: the typed config with its profiles, the paper's constants (worlds, robots,
  variant names) and the typed run parameters (:class:`Td3SkidSteerParams`); the only module
  the registry imports.
- ``train``: the run specs and the trainer (TD3 with Q statistics, the episode log).
- ``evaluate``: saved agents as policies, the test episodes, every run's test table and the
  ``roughnav evaluate td3_skid_steer`` front.
- ``analysis``: the test table's aggregation, the ICR slip experiment and the physics-rate
  check, the Q statistics and Table I, training curves, the sweep's rows and tables.
- ``figures``: every figure and the sweep plotter.

This ``__init__`` imports nothing, so a trainer's recorded sources are only those it uses.
"""
