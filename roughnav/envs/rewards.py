"""Reward functions: small, named, each returning its terms.

A reward function takes the :class:`StepContext` of one control step and returns a mapping of
named terms; the env's reward is their sum, and every term is reported in ``info`` as
``reward_<term>``. Each function's docstring cites the equation it implements. Paper-specific
rewards live beside the paper's preset and follow the same shape.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple, Protocol


class StepContext(NamedTuple):
    """What a reward or termination rule may look at after one control step (a named tuple:
    one is made every step).

    Attributes:
        distance: distance from the robot to the goal after the step (m).
        prev_distance: the same distance before the step (m).
        heading_error: goal bearing in the robot frame, wrapped to (-pi, pi] (rad).
        min_range: the smallest range the robot's range sensor reads (m), ``inf`` without one.
        clearance: distance from the robot's footprint to the nearest obstacle (m).
        reached: whether the goal was reached this step.
        collided: whether the robot collided this step.
        flipped: whether the robot tipped over this step.
        v: commanded forward speed (m/s).
        omega: commanded yaw rate (rad/s).
        v_max: the robot's forward speed limit (m/s).
        omega_max: the robot's yaw-rate limit (rad/s).
        dt: control period (s).
    """

    distance: float
    prev_distance: float
    heading_error: float
    min_range: float
    clearance: float
    reached: bool
    collided: bool
    flipped: bool
    v: float
    omega: float
    v_max: float
    omega_max: float
    dt: float


class RewardFunction(Protocol):
    """Maps one step's context to named reward terms that sum to the reward."""

    def __call__(self, ctx: StepContext) -> dict[str, float]: ...


@dataclass(frozen=True)
class ProgressReward:
    """Sparse terminal rewards plus dense progress towards the goal.

    ``r = r_goal`` when the goal is reached, ``r = r_collision`` on a collision or a flip, and
    otherwise ``r = k_progress * (d_{t-1} - d_t) - c_time``: the common shape of goal-driven
    navigation rewards (Tai et al., IROS 2017, Eq. 3, with a time cost). Terms: ``goal``,
    ``collision``, ``progress``, ``time``.
    """

    goal: float = 100.0
    collision: float = -100.0
    progress_gain: float = 10.0
    time_cost: float = 0.05

    def __call__(self, ctx: StepContext) -> dict[str, float]:
        terms = {"goal": 0.0, "collision": 0.0, "progress": 0.0, "time": 0.0}
        if ctx.reached:
            terms["goal"] = self.goal
        elif ctx.collided or ctx.flipped:
            terms["collision"] = self.collision
        else:
            terms["progress"] = self.progress_gain * (ctx.prev_distance - ctx.distance)
            terms["time"] = -self.time_cost
        return terms
