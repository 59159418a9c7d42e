"""DDPG with a shorter road from the observation to the exploratory action.

:class:`LeanDDPG` is SB3's DDPG through :class:`~roughnav.agents.lean.LeanActorCritic`:
exploratory actions from the actor without ``predict``, no switches between train and eval
mode, and the target networks soft-updated in ``torch._foreach`` kernels. The result is the same
number for number (``tests/agents/test_lean.py`` checks it against SB3's DDPG); only the time
changes. It also keeps the Q statistics of every ``train`` call in ``q_stats``.
"""

from __future__ import annotations

from stable_baselines3 import DDPG

from roughnav.agents.lean import LeanActorCritic


class LeanDDPG(LeanActorCritic, DDPG):
    """SB3's DDPG, lean (:class:`~roughnav.agents.lean.LeanActorCritic`).

    DDPG takes only a ``Box`` action space (SB3 refuses any other); LeanDDPG also needs a
    ``Box`` observation and networks without batch norm or dropout, and refuses others.
    """
