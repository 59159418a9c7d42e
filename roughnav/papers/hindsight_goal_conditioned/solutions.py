"""The instructor's answers to the notebook's exercises (:mod:`.exercises`), worked out apart
from the checks' own code; the notebook's ``solutions`` parameter makes its checks judge these
instead of the student's."""

from __future__ import annotations

SOLUTIONS = {
    # the mean is 9.81 on z and every sample is 1.5 from it: RMS 1.5 m/s², between the
    # thresholds 1.2 and 2.7
    "window_rms": lambda context: (1.5, "medium"),
    # step 3: 4 (5 belongs to the next episode); step 4 ends its episode: no goal
    "hindsight_goals": lambda context: ([4], []),
    # -(0.2 + 0.2) - (0.4 + 0.2 + 0.3) = -1.3
    "planner_score": lambda context: -1.3,
}
