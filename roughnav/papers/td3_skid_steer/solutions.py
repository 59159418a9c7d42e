"""The instructor's answers to the notebook's exercises (:mod:`.exercises`), worked out apart
from the checks' own code; the notebook's ``solutions`` parameter makes its checks judge these
instead of the student's."""

from __future__ import annotations

import math

HALF_TRACK = 0.5 * 1.875 * 0.5708  # half the effective track (m)
WHEEL_RADIUS = 0.17775  # m

SOLUTIONS = {
    "eq11_reward": lambda context: 1 / 2.0 + math.cos(0.5) + 0.8 - abs(-0.4),
    "break_even_gamma": lambda context: 1 - (1 / 0.5 + 1) / 100,  # 3 / (1 - gamma) = 100
    "wheel_speeds": lambda context: (
        (0.5 - HALF_TRACK * 1.0) / WHEEL_RADIUS,
        (0.5 + HALF_TRACK * 1.0) / WHEEL_RADIUS,
    ),
}
