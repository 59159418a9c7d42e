"""The A3C rough-terrain paper's preset (Zhang et al.): the rough-terrain env with its four
primitive actions, its reward (eq. 4) and its undesirable terminal states.

Not registered yet: adding an id to :mod:`roughnav.envs` edits a module every trainer
imports (a cache key of every committed agent), so the registration lands with the paper.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from gymnasium.utils import EzPickle

from roughnav.envs.actions import DiscreteTable
from roughnav.envs.base import GoalTask
from roughnav.envs.rough import RoughTerrainNavEnv
from roughnav.sim.robots import RobotState

FORWARD_SPEED = 0.6
"""m/s of the forward and backward primitives (unstated; ours: half the Jaguar's 1.2 m/s)."""
TURN_RATE = 0.8
"""rad/s of the turning primitives (unstated; ours)."""


def primitives(v: float = FORWARD_SPEED, omega: float = TURN_RATE) -> DiscreteTable:
    """Forward, backward, turn left, turn right (Sec. III-B) as (v, omega) commands."""
    return DiscreteTable([[v, 0.0], [-v, 0.0], [0.0, omega], [0.0, -omega]])


@dataclass(frozen=True)
class ClosestApproachReward:
    """Eq. 4: ``mu (d_min - d_t) / dt`` when the robot is closer to the goal than it has ever
    been (``d_min`` the closest distance up to the step before); ``0.5 + r_v`` on reaching the
    goal, ``r_v`` the start-to-goal distance over the time taken (m/s); ``-0.5`` on an
    undesirable terminal state; 0 otherwise. Terms: ``approach``, ``goal``, ``failure``."""

    mu: float = 0.05
    goal: float = 0.5
    failure: float = -0.5

    def terms(
        self,
        *,
        distance: float,
        closest: float,
        dt: float,
        reached: bool,
        failed: bool,
        start_distance: float,
        elapsed: float,
    ) -> dict[str, float]:
        out = {"approach": 0.0, "goal": 0.0, "failure": 0.0}
        if reached:
            out["goal"] = self.goal + start_distance / max(elapsed, dt)
        elif failed:
            out["failure"] = self.failure
        elif distance < closest:
            out["approach"] = self.mu * (closest - distance) / dt
        return out


class TerrainA3CEnv(RoughTerrainNavEnv):
    """``RoughTerrainNavEnv`` as Zhang et al. set it up (see the module's docstring).

    Differences from the generic env: ``Discrete(4)`` actions (:func:`primitives`); the reward
    of eq. 4 (:class:`ClosestApproachReward`, ``mu`` 0.05) instead of the progress reward; the
    goal radius ``d_g`` 0.5 m; an episode ends with -0.5 on flipping over, on being stuck, or
    after ``max_steps`` (``n_m`` = 600) steps, a terminal state like the others (the paper
    counts the time-out among them), reported as ``timeout`` in ``info``. With
    ``traversability_range`` (low, high) every new terrain draws its traversable fraction
    uniformly from it (the paper trains over 70-90 %); ``info["traversability"]`` says which.
    Terrains have no obstacles, so the paper's "repeated collision with the same obstacle"
    cannot occur.
    Other arguments are :class:`RoughTerrainNavEnv`'s.
    """

    def __init__(
        self,
        *,
        max_steps: int = 600,
        reward: ClosestApproachReward = ClosestApproachReward(),
        forward_speed: float = FORWARD_SPEED,
        turn_rate: float = TURN_RATE,
        stuck_steps: int = 50,
        traversability_range: tuple[float, float] | None = None,
        **kwargs: Any,
    ) -> None:
        kwargs.setdefault(
            "task",
            GoalTask(
                goal_radius=0.5, min_goal_distance=3.0, max_goal_distance=8.0,
                stuck_steps=stuck_steps,
            ),
        )  # fmt: skip
        super().__init__(action_map=primitives(forward_speed, turn_rate), **kwargs)
        EzPickle.__init__(
            self,
            max_steps=max_steps,
            reward=reward,
            forward_speed=forward_speed,
            turn_rate=turn_rate,
            stuck_steps=stuck_steps,
            traversability_range=traversability_range,
            **kwargs,
        )
        if traversability_range is not None:
            lo, hi = traversability_range
            if not 0.0 < lo <= hi < 1.0:
                raise ValueError(
                    "traversability_range: must be 0 < low <= high < 1, "
                    f"got {traversability_range!r}"
                )
        self.traversability_range = traversability_range
        if max_steps < 1:
            raise ValueError(f"max_steps: must be >= 1, got {max_steps!r}")
        self.max_steps, self.reward_fn = max_steps, reward
        self._steps, self._closest, self._start_distance = 0, np.inf, 0.0

    def _build_scene(self, rng: np.random.Generator) -> None:
        if self.traversability_range is not None and self.new_terrain_each_episode:
            self.traversability = float(rng.uniform(*self.traversability_range))
        super()._build_scene(rng)

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[Any, dict[str, Any]]:
        obs, info = super().reset(seed=seed, options=options)
        self._steps, self._closest, self._start_distance = 0, self._distance, self._distance
        return obs, info

    def _outcome(
        self, state: RobotState, action: Any, command: np.ndarray
    ) -> tuple[dict[str, float], bool, dict[str, Any]]:
        _, terminated, info = super()._outcome(state, action, command)
        self._steps += 1
        reached = info["is_success"]
        timeout = self._steps >= self.max_steps and not terminated
        failed = (info["flipped"] or info["stuck"] or timeout) and not reached
        dt = self.world.control_dt
        terms = self.reward_fn.terms(
            distance=info["distance"],
            closest=self._closest,
            dt=dt,
            reached=reached,
            failed=failed,
            start_distance=self._start_distance,
            elapsed=self._steps * dt,
        )
        self._closest = min(self._closest, info["distance"])
        info["timeout"] = bool(timeout)
        info["traversability"] = self.traversability
        return terms, bool(terminated or timeout), info
