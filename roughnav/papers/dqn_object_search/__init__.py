"""Lee & Yusuf, "Mobile Robot Navigation Using Deep Reinforcement Learning" (Processes 2022).

DQN against Double DQN on a target-object search: a TurtleBot-sized robot searches a 6 x 6 m
room for a Coke can with a laser and an object detector, then drives to it. The notebook is
``notebooks/dqn_object_search.py``; the paper's facts are ``papers/dqn_object_search.yaml``.

Modules (this ``__init__`` imports none of them, so a trainer's recorded sources stay its own):

* ``config``: the typed config :class:`~.config.DqnObjectSearchConfig` with its profiles, the
  paper's constants (agents, env id) and the typed run parameters :class:`~.config.DqnParams`;
  the only module the registry imports.
* ``train``: the run specs, the search env and the trainer of one (agent, seed).
* ``evaluate``: greedy test episodes, the Table 3 protocol, the Fig. 10 search trace and
  ``roughnav evaluate dqn_object_search``.
* ``analysis``: training cost and curves, Table 3 and the DDQN gain, the two detectors
  compared, and the discount-factor sweep's tables.
* ``figures``: every figure of the notebook and the sweep's Figs. 14/17 analogue.
"""
