"""The instructor's answers to the notebook's exercises (:mod:`.exercises`), worked out apart
from the checks' own code; the notebook's ``solutions`` parameter makes its checks judge these
instead of the student's."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np


def add_range_noise(obs: np.ndarray, sigma: float, rng: np.random.Generator) -> np.ndarray:
    out = np.array(obs, dtype=np.float32, copy=True)
    out[:10] = np.clip(out[:10] + rng.normal(0.0, sigma, 10), 0.0, 1.0)
    return out


def within_07(context: Mapping[str, Any]) -> int:
    table = context["table"]
    count = 0
    for k, points in enumerate(table.attrs["trajectories"]):
        goal = np.array([table["goal_x"].iloc[k], table["goal_y"].iloc[k]])
        came = min(float(np.linalg.norm(np.asarray(p) - goal)) for p in points)
        count += int(table["outcome"].iloc[k] == "reached" or came <= 0.7)
    return count


SOLUTIONS = {
    "progress_reward": lambda context: 500 * (1.20 - 1.17),  # the progress term alone: 15
    "arrive_threshold": within_07,
    "lidar_noise": lambda context: add_range_noise,
}
