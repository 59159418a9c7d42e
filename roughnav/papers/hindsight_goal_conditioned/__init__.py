"""Manderson et al., "Self-Supervised, Goal-Conditioned Policies for Navigation in Unstructured
Environments" (IROS 2020), ground-vehicle part: a terrain model learned from the vehicle's own
IMU, planned with by random K-shooting, then made goal-conditioned by hindsight relabelling.

The notebook ``notebooks/hindsight_goal_conditioned.py`` is a narrative over these modules:

- ``config``: the typed config, its profiles, the paper's constants and the run parameters;
  the only module the registry imports.
- ``data``: driving a policy and recording what it saw, did and felt; the hindsight sampler.
- ``train``: the stages of a seed (collect -> fit -> plan -> relabel -> fit -> test) as runs.
- ``evaluate``: the planners as policies, the test drives, the waypoint runs and the
  ``roughnav evaluate hindsight_goal_conditioned`` front.
- ``analysis``: Table I, the horizon accuracy, the claims' estimates and verdicts.
- ``figures``: every figure.

This ``__init__`` imports nothing, so a run's recorded sources are only those it uses.
"""
