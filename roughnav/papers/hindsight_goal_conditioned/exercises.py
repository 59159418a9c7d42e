"""The notebook's exercises (see :mod:`roughnav.exercises`): each checked against the package."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np
import torch

from roughnav.envs.offroad import THRESHOLDS
from roughnav.exercises import Exercise, close
from roughnav.models.terrain import expected_class
from roughnav.papers.hindsight_goal_conditioned.data import Recording, hindsight_goals
from roughnav.sim.offroad import RoughnessLabeler, rms_acceleration
from roughnav.sim.terrain import TerrainClass

PROBABILITIES = [[0.7, 0.2, 0.1, 0.0], [0.4, 0.4, 0.1, 0.1]]
"""Exercise 3's predicted class probabilities over a two-step horizon."""


def window() -> np.ndarray:
    """Exercise 1's window: 20 samples alternating 9.81 +- 1.5 m/s² on the z axis."""
    z = 9.81 + 1.5 * np.where(np.arange(20) % 2 == 0, 1.0, -1.0)
    return np.stack([np.zeros(20), np.zeros(20), z], axis=1)


def _check_rms(answer: Any, context: Mapping[str, Any]) -> tuple[bool, str]:
    rms, name = answer
    want = rms_acceleration(window())
    label = RoughnessLabeler(THRESHOLDS).label(want).name.lower()
    ok, why = close(rms, want, 1e-3)
    if not ok:
        return False, f"the RMS: {why}"
    if str(name).lower() != label:
        return False, f"the RMS is right; {name!r} is not its class with thresholds {THRESHOLDS}."
    return True, f"{want:.2f} m/s² about the window's mean (gravity is the mean), so {label}."


def goal_candidates() -> tuple[list[int], list[int]]:
    """Every goal step the sampler can draw for samples at steps 3 and 4 (bound 2)."""
    rec = Recording(
        frames=np.zeros((8, 1, 1), np.uint8),
        first=np.zeros(8, bool),
        actions=np.zeros(8, np.float32),
        labels=np.zeros(8, np.int8),
        true_class=np.zeros(8, np.int8),
        rms=np.zeros(8, np.float32),
        poses=np.zeros((8, 3), np.float32),
        episode=np.array([0, 0, 0, 0, 0, 1, 1, 1], np.int32),
    )
    rng = np.random.default_rng(0)
    out = []
    for t in (3, 4):
        draws = hindsight_goals(rec, np.full(400, t), 2, rng)
        out.append(sorted({int(g) for g in draws if g > t}))
    return out[0], out[1]


def _check_goals(answer: Any, context: Mapping[str, Any]) -> tuple[bool, str]:
    want = goal_candidates()
    got = tuple(sorted(int(v) for v in part) for part in answer)
    if got == want:
        return True, (
            "step 3 reaches 4 but not 5 (episode 1 is another trajectory); step 4 is its "
            "episode's last, so it has no future to relabel with."
        )
    return False, f"{got} is not it."


def planner_score() -> float:
    """Minus the expected class summed over the horizon (Sec. III-B), by the model's code."""
    logits = torch.log(torch.tensor(PROBABILITIES).clamp_min(1e-12))
    return -float(expected_class(logits).sum())


def _check_score(answer: Any, context: Mapping[str, Any]) -> tuple[bool, str]:
    return close(answer, planner_score(), 1e-4)


EXERCISES = {
    "window_rms": Exercise(
        "Exercise 1 (a roughness score by hand)",
        "subtract the window's mean from every sample, then take the root of the mean squared "
        f"length (sim/offroad.py, rms_acceleration); classes cut at {THRESHOLDS} m/s²: give "
        f"(rms, class), class one of {[c.name.lower() for c in TerrainClass][:3]}.",
        _check_rms,
    ),
    "hindsight_goals": Exercise(
        "Exercise 2 (hindsight goals)",
        "a goal is 1 to 'bound' steps in the sample's future and in the same episode "
        "(papers/hindsight_goal_conditioned/data.py, hindsight_goals); give two lists.",
        _check_goals,
    ),
    "planner_score": Exercise(
        "Exercise 3 (the planner's score)",
        "per step, the expected class is sum_c c p(c) with c = 0, 1, 2, 3; the score is minus "
        "its sum over the horizon (Sec. III-B).",
        _check_score,
    ),
}
