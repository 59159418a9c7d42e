"""The A3C rough-terrain paper's preset (Zhang et al.), registered as
``roughnav/TerrainA3C-v0``: the rough-terrain env with its four primitive actions, its reward
(eq. 4) and its undesirable terminal states, on the paper's 100 m² training terrains.
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass
from typing import Any

import numpy as np
from gymnasium.utils import EzPickle

from roughnav.envs.actions import DiscreteTable
from roughnav.envs.base import GoalTask, PhysicsSpec
from roughnav.envs.rough import RoughTerrainNavEnv
from roughnav.sim.robots import RobotState
from roughnav.sim.terrain import TerrainSpec

FORWARD_SPEED = 0.6
"""m/s of the forward and backward primitives (unstated; ours: half the Jaguar's 1.2 m/s)."""
TURN_RATE = 0.8
"""rad/s of the turning primitives (unstated; ours)."""


STUCK_RULES = ("slip", "displacement")
"""How "stuck" is told (the paper: "being stuck, e.g. on a too-steep hill", no rule given).
``slip``: over the last ``stuck_steps`` steps the commands asked for at least
:data:`SLIP_MIN_COMMANDED` m of travel and the base travelled (its path, summed step by step)
less than :data:`SLIP_FRACTION` of it: the wheels turn and the robot does not move.
``displacement``: the base ended less than ``task.stuck_distance`` (5 cm) from where it was
``stuck_steps`` steps before, whatever it was asked to do; a policy that turns in place or
dithers back and forth is "stuck" by it (sessions 10-11 used it: 10 of 12 random episodes on
validation terrains ended stuck by it, each step moving the base 4-7 cm)."""
SLIP_MIN_COMMANDED = 1.0
"""m of commanded travel (|v| dt summed over the window) below which ``slip`` never fires."""
SLIP_FRACTION = 0.1
"""``slip`` fires when the base's path over the window is below this share of the commanded."""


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
    """``RoughTerrainNavEnv`` as Zhang et al. set it up: four primitives, eq. 4, and an
    episode that ends in an undesirable terminal state.

    ## Description
    ``roughnav/TerrainA3C-v0``. A Jaguar-4x4-sized skid-steer (PyBullet contact: it climbs,
    slides and flips) on a freshly generated 10 x 10 m (100 m², the paper's training size)
    heightfield at 0.1 m resolution, its traversable fraction drawn for every new terrain from
    ``traversability_range`` (70-90 %, as the paper's training terrains), a cell traversable
    below 25 degrees of slope and 0.15 m of step. Physics at 240 Hz, 48 substeps: one action
    per 0.2 s (the control period is unstated; ours). Terrains have no obstacles, so the
    paper's "repeated collision with the same obstacle" cannot occur.

    ## Action Space
    ``Discrete(4)`` (:func:`primitives`, Sec. III-B), each held for one control period:

    | Index | Action | Unit | Range |
    |---|---|---|---|
    | 0 | forward, v = ``forward_speed`` (0.6) | m/s | {0} |
    | 1 | backward, v = -``forward_speed`` | m/s | {1} |
    | 2 | turn left in place, omega = ``turn_rate`` (0.8) | rad/s | {2} |
    | 3 | turn right in place, omega = -``turn_rate`` | rad/s | {3} |

    ## Observation Space
    ``Dict`` of float32 arrays, as ``roughnav/RoughTerrainNav-v0``: the front depth camera
    (84 x 84, 60 degrees wide, z-depth over far = 8 m), the robot-centred elevation map (84 x
    84 cells over 4 m, heights relative to the ground under the robot; the paper builds it
    with OctoMap and grid_map, we read it from the height array), and the orientation whose
    third angle is the heading relative to the goal (Sec. III-B). The paper's network reads
    the first three; ``goal`` is there for other learners.

    | Key | Observation | Unit | Range |
    |---|---|---|---|
    | ``depth`` | ``(1, H, W)`` depth image / far | m / 8 m | [0.0125, 1] |
    | ``elevation`` | ``(1, cells, cells)`` heights / elevation_scale, clipped | m / 1 m | [-1, 1] |
    | ``orientation`` | ``(3,)`` roll, pitch, goal bearing (left +) / pi | rad / pi | [-1, 1] |
    | ``goal`` | ``(1,)`` goal distance / the terrain's diagonal, clipped | m / 14.1 m | [0, 1] |

    ## Rewards
    Eq. 4 (:class:`ClosestApproachReward`; terms in ``info`` as ``reward_<term>``):
    ``approach`` mu (d_min - d_t) / dt, mu = 0.05, when the robot is closer to the goal than
    it has ever been; ``goal`` 0.5 + r_v on reaching it, r_v the start-to-goal distance over
    the time taken (m/s); ``failure`` -0.5 on an undesirable terminal state; 0 otherwise.

    ## Starting State
    A new terrain at every reset (``new_terrain_each_episode``); start and goal drawn among
    traversable cells at least 1 m from the edge, 3 to 8 m apart; heading uniform; the
    vehicle dropped at rest.

    ## Episode End
    Terminated on reaching the goal (within d_g = 0.5 m, ``is_success``) or on an
    undesirable terminal state: flipping over (tilt beyond 75 degrees, ``flipped``), being
    stuck (``stuck``: by the default ``stuck_rule`` "slip", over the last 5 s,
    ``task.stuck_steps`` = 25 steps, the commands asked for at least 1 m of travel and the
    base's path was under a tenth of it; see :data:`STUCK_RULES`), leaving the terrain
    (``off_terrain``: the base outside the heightfield's extent; the paper's environments
    are bounded, ours end at the heightfield's edge, and a vehicle driving over it falls and
    flips) or the time-out after ``max_steps`` n_m = 600 steps (``timeout``; the paper
    counts it among the terminal states, so it terminates rather than truncates, and the
    registration's ``max_episode_steps`` is the same 600). ``info`` also has ``distance`` (m)
    and ``traversability`` (this terrain's).

    ## Arguments
    ``max_steps``, ``reward`` (a :class:`ClosestApproachReward`), ``forward_speed``,
    ``turn_rate``, ``stuck_steps`` (used when ``task`` is not given), ``stuck_rule``,
    ``traversability_range`` ((low, high), or None for a fixed ``traversability``), and
    :class:`~roughnav.envs.rough.RoughTerrainNavEnv`'s (``terrain``, ``traversability``,
    ``depth``, ``elevation_cells``, ``physics``, ``task``, ...).
    """

    def __init__(
        self,
        *,
        max_steps: int = 600,
        reward: ClosestApproachReward = ClosestApproachReward(),
        forward_speed: float = FORWARD_SPEED,
        turn_rate: float = TURN_RATE,
        stuck_steps: int = 25,
        stuck_rule: str = "slip",
        traversability_range: tuple[float, float] | None = (0.7, 0.9),
        **kwargs: Any,
    ) -> None:
        if stuck_rule not in STUCK_RULES:
            raise ValueError(
                f"stuck_rule: unknown {stuck_rule!r}; allowed: {', '.join(STUCK_RULES)}"
            )
        kwargs.setdefault(
            "task",
            GoalTask(
                goal_radius=0.5, min_goal_distance=3.0, max_goal_distance=8.0,
                stuck_steps=stuck_steps,
            ),
        )  # fmt: skip
        kwargs.setdefault("terrain", TerrainSpec(size_x=10.0, size_y=10.0, resolution=0.1))
        kwargs.setdefault("physics", PhysicsSpec(physics_hz=240.0, substeps=48))
        super().__init__(action_map=primitives(forward_speed, turn_rate), **kwargs)
        EzPickle.__init__(
            self,
            max_steps=max_steps,
            reward=reward,
            forward_speed=forward_speed,
            turn_rate=turn_rate,
            stuck_steps=stuck_steps,
            stuck_rule=stuck_rule,
            traversability_range=traversability_range,
            **kwargs,
        )
        self.stuck_rule = stuck_rule
        self._slip: deque[tuple[float, float]] = deque()
        self._last_xy = (0.0, 0.0)
        self._commanded = 0.0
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
        state = self.robot.state()
        self._slip.clear()
        self._last_xy = (state.x, state.y)
        return obs, info

    def _is_stuck(self, state: RobotState) -> bool:
        if self.stuck_rule == "displacement":
            return super()._is_stuck(state)
        n = self.task.stuck_steps
        travelled = math.hypot(state.x - self._last_xy[0], state.y - self._last_xy[1])
        self._last_xy = (state.x, state.y)
        if n <= 0:
            return False
        self._slip.append((travelled, self._commanded))
        if len(self._slip) > n:
            self._slip.popleft()
        if len(self._slip) < n:
            return False
        path = sum(t for t, _ in self._slip)
        commanded = sum(c for _, c in self._slip)
        return commanded >= SLIP_MIN_COMMANDED and path < SLIP_FRACTION * commanded

    def _outcome(
        self, state: RobotState, action: Any, command: np.ndarray
    ) -> tuple[dict[str, float], bool, dict[str, Any]]:
        self._commanded = abs(float(command[0])) * self.world.control_dt  # read by _is_stuck
        _, terminated, info = super()._outcome(state, action, command)
        self._steps += 1
        reached = info["is_success"]
        x_min, x_max, y_min, y_max = self.heightfield.extent  # type: ignore[union-attr]
        off = not (x_min < state.x < x_max and y_min < state.y < y_max) and not reached
        terminated = terminated or off
        timeout = self._steps >= self.max_steps and not terminated
        failed = (info["flipped"] or info["stuck"] or off or timeout) and not reached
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
        info["off_terrain"] = bool(off)
        info["timeout"] = bool(timeout)
        info["traversability"] = self.traversability
        return terms, bool(terminated or timeout), info
