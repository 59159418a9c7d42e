"""The notebook's exercises (see :mod:`roughnav.exercises`): each checked against the package."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np
import pandas as pd

from roughnav.envs.mapless import TaiReward
from roughnav.envs.rewards import StepContext
from roughnav.exercises import Exercise, close

N_RANGES = 10
"""The observation's first 10 entries are the range findings (m / 3.5 m)."""


def step_reward(prev_distance: float, distance: float) -> float:
    """The reward of a step that neither arrives nor collides, by the env's own reward."""
    ctx = StepContext(
        distance=distance,
        prev_distance=prev_distance,
        heading_error=0.0,
        min_range=1.0,
        clearance=1.0,
        reached=False,
        collided=False,
        flipped=False,
        v=0.2,
        omega=0.0,
        v_max=0.25,
        omega_max=1.0,
        dt=0.1,
    )
    return sum(TaiReward()(ctx).values())


def _check_reward(answer: Any, context: Mapping[str, Any]) -> tuple[bool, str]:
    return close(answer, step_reward(1.20, 1.17), 1e-6)


def reached_within(table: pd.DataFrame, radius: float) -> int:
    """How many of a :func:`~.evaluate.drive_targets` run's targets its trajectories came
    within ``radius`` m of (a target reached at the run's own radius counts whatever it is)."""
    count = 0
    for row, points in zip(table.to_dict("records"), table.attrs["trajectories"], strict=True):
        xy = np.asarray(points)
        nearest = float(np.min(np.hypot(xy[:, 0] - row["goal_x"], xy[:, 1] - row["goal_y"])))
        count += int(row["outcome"] == "reached" or nearest <= radius)
    return count


def _check_threshold(answer: Any, context: Mapping[str, Any]) -> tuple[bool, str]:
    table = context["table"]
    want = reached_within(table, 0.7)
    now = int((table["outcome"] == "reached").sum())
    if int(answer) == want:
        return True, (
            f"{want} of {len(table)}: {want - now} more than the {now} reached at 0.5 m, "
            "those that passed within 0.7 m and then collided or timed out."
        )
    return False, f"{int(answer)} is not it (at 0.5 m the run reached {now})."


def _check_noise(answer: Any, context: Mapping[str, Any]) -> tuple[bool, str]:
    rng = np.random.default_rng(0)
    obs = np.concatenate([np.full(N_RANGES, 0.5), [0.3, -0.2, 0.1, 0.4]]).astype(np.float32)
    if answer(obs.copy(), 0.05, rng) is None:
        return False, "your function returns None: return the noisy observation."
    draws = np.array([answer(obs.copy(), 0.05, rng) for _ in range(2000)], dtype=float)
    if draws.shape != (2000, obs.size):
        shape = draws.shape[1:]
        return False, f"your function returns shape {shape}, not the observation's {obs.shape}."
    if not np.allclose(draws[:, N_RANGES:], obs[N_RANGES:]):
        return False, "the last four entries (target distance, bearing, v, omega) changed."
    if draws[:, :N_RANGES].min() < 0.0 or draws[:, :N_RANGES].max() > 1.0:
        return False, "some ranges left [0, 1]: clip them."
    std = float(draws[:, :N_RANGES].std())
    if abs(std - 0.05) > 0.005 or abs(float(draws[:, :N_RANGES].mean()) - 0.5) > 0.005:
        return False, f"the noise on the ranges has std {std:.3f}, not sigma = 0.05 (mean 0)."
    edge = np.array(
        [answer(np.concatenate([np.ones(N_RANGES), obs[N_RANGES:]]), 0.05, rng) for _ in range(200)]
    )
    if edge[:, :N_RANGES].max() > 1.0:
        return False, "a range at 1 (nothing within 3.5 m) went above 1: clip after adding."
    return True, (
        f"noise of std {std:.3f} on the 10 ranges only, clipped to [0, 1]. Wrap the env with it "
        "(gymnasium.wrappers.TransformObservation) to see how the agent copes."
    )


EXERCISES = {
    "progress_reward": Exercise(
        "Exercise 1 (the reward by hand)",
        "no arrival and no collision leaves only the progress term, 500 x (d_(t-1) - d_t), "
        "with distances in metres (envs/mapless.py, TaiReward).",
        _check_reward,
    ),
    "arrive_threshold": Exercise(
        "Exercise 2 (move the goal threshold)",
        "a target counts as reached when the robot's centre comes within the radius; look at "
        "each target's trajectory (fig5['ddpg'].attrs['trajectories']) and its nearest point.",
        _check_threshold,
    ),
    "lidar_noise": Exercise(
        "Exercise 3 (add lidar noise)",
        "add rng.normal(0, sigma, 10) to obs[:10] only, then np.clip(..., 0, 1); return the "
        "whole observation.",
        _check_noise,
    ),
}
