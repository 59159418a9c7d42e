"""The instructor's answers to the notebook's exercises (:mod:`.exercises`), worked out apart
from the checks' own code; the notebook's ``solutions`` parameter makes its checks judge these
instead of the student's."""

from __future__ import annotations

import math


def returns(rewards: list[float], gamma: float = 0.99) -> list[float]:
    out, running = [], 0.0
    for r in reversed(rewards):
        running = r + gamma * running
        out.append(running)
    return out[::-1]


SOLUTIONS = {
    "eq4_reward": lambda context: 0.05 * (3.00 - 2.94) / 0.2,
    "n_step_returns": lambda context: returns([0.01, 0.02, 0.0, -0.5]),
    # the step limit binds: the 0.5 m window holds 5 samples 0.1 m apart, 0.4 m from first to
    # last, so 0.4 m x tan(angle) = 0.15 m
    "steepest_plane": lambda context: math.degrees(math.atan(0.15 / 0.4)),
}
