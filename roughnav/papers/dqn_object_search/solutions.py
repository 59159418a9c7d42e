"""The instructor's answers to the notebook's exercises (:mod:`.exercises`), worked out apart
from the checks' own code; the notebook's ``solutions`` parameter makes its checks judge these
instead of the student's."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np


def ddqn_target(rewards, dones, q_online_next, q_target_next, gamma):
    best = np.argmax(q_online_next, axis=1)
    return rewards + gamma * (1.0 - dones) * q_target_next[np.arange(len(best)), best]


def first_step_within_04(context: Mapping[str, Any]) -> int:
    trace = context["trace"]
    for _, row in trace.iterrows():
        if np.hypot(row["x"] - row["target_x"], row["y"] - row["target_y"]) <= 0.4:
            return int(row["t"])
    return -1


SOLUTIONS = {
    "double_dqn_target": lambda context: ddqn_target,
    "discounted_detection": lambda context: (500 * 0.99**19, 500 * 0.9**19),
    "goal_radius": first_step_within_04,
}
