"""The notebook's exercises (see :mod:`roughnav.exercises`): each checked against the package."""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from roughnav.agents.a3c import n_step_returns
from roughnav.envs.terrain_a3c import ClosestApproachReward
from roughnav.exercises import Exercise, close
from roughnav.sim.terrain import Heightfield, traversability_map

REWARDS = [0.01, 0.02, 0.0, -0.5]
"""Exercise 2's segment: four rewards, the last a failure that ends the episode."""


def eq4(closest: float, distance: float, dt: float) -> float:
    """The env's eq. 4 reward of a step that neither reaches the goal nor fails."""
    terms = ClosestApproachReward().terms(
        distance=distance,
        closest=closest,
        dt=dt,
        reached=False,
        failed=False,
        start_distance=5.0,
        elapsed=10.0,
    )
    return sum(terms.values())


def _check_reward(answer: Any, context: Mapping[str, Any]) -> tuple[bool, str]:
    return close(answer, eq4(3.00, 2.94, 0.2), 1e-6)


def _check_returns(answer: Any, context: Mapping[str, Any]) -> tuple[bool, str]:
    got = [float(a) for a in answer]
    want = n_step_returns(REWARDS, 0.0, 0.99)
    if len(got) == len(want) and np.allclose(got, want, atol=1e-4):
        return True, (
            "each R_t is r_t + 0.99 R_(t+1), from the end back, with no bootstrap "
            "after a terminal step: the failure reaches back to step 0 as "
            f"{want[0]:.4f}."
        )
    if len(got) == len(want) and np.allclose(got[::-1], want, atol=1e-4):
        return False, "your returns are in reverse order: R_0 first."
    return False, f"{[round(g, 4) for g in got]} is not it."


def plane_traversable(degrees: float, size: float = 4.0, resolution: float = 0.1) -> bool:
    """Whether every sample of a plane tilted ``degrees`` (about y) is traversable by the
    env's defaults (25 degrees, a 0.15 m step in the 0.5 m footprint)."""
    n = round(size / resolution) + 1
    xs = np.arange(n) * resolution
    heights = np.tile(xs * math.tan(math.radians(degrees)), (n, 1))
    free = traversability_map(Heightfield.centred(heights, resolution), 25.0, 0.15)
    return bool(free[5:-5, 5:-5].all())  # away from the edges, where windows are cut short


def steepest_plane(step: float = 0.05) -> float:
    """The steepest tilt (degrees, to ``step``) at which a plane is traversable everywhere."""
    angle = 0.0
    while plane_traversable(angle + step):
        angle += step
    return angle


def _check_plane(answer: Any, context: Mapping[str, Any]) -> tuple[bool, str]:
    want = steepest_plane()
    if abs(float(answer) - want) <= 0.3:
        return True, (
            f"about {want:.1f} degrees: the 0.15 m step across the footprint's "
            "samples (0.4 m from first to last at 0.1 m) binds before the 25-degree "
            "slope limit: a plain hillside steeper than that is an obstacle."
        )
    if abs(float(answer) - 25.0) <= 0.3:
        return False, "25 degrees is the slope limit alone; the step limit binds first."
    return False, f"{float(answer):.1f} degrees is not it."


EXERCISES = {
    "eq4_reward": Exercise(
        "Exercise 1 (eq. 4 by hand)",
        "the robot is closer than ever, so the reward is mu (d_min - d_t) / dt with mu = 0.05 "
        "(envs/terrain_a3c.py, ClosestApproachReward).",
        _check_reward,
    ),
    "n_step_returns": Exercise(
        "Exercise 2 (the n-step returns of eq. 2)",
        "start from R = 0 after the terminal step and go backwards: R_t = r_t + gamma R_(t+1); "
        "give a list with R_0 first.",
        _check_returns,
    ),
    "steepest_plane": Exercise(
        "Exercise 3 (what counts as traversable)",
        "a cell is traversable when its slope is at most 25 degrees and the heights within the "
        "0.5 m footprint around it differ by at most 0.15 m (sim/terrain/generation.py, "
        "traversability_map): count the samples the footprint holds at 0.1 m; which limit "
        "binds first on a plane?",
        _check_plane,
    ),
}
