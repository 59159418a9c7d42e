"""Yuan's mapless navigation (DDPG, after Tai et al. 2017): the reward and the worlds.

``roughnav/MaplessNav-v0`` is :class:`~roughnav.envs.flat.FlatNavEnv` with the paper's parts:
a TurtleBot-like diff drive that never reverses (v in [0, 0.5] m/s, omega in [-0.5, 0.5]
rad/s, Sec. III-A), ten range findings over the front 180 degrees normalised by 3.5 m, the
target in polar coordinates and the previous action (the 14-D state of Tai et al.), the reward
of Sec. III-C, and targets that respawn on arrival. ``world`` picks the arena: the curriculum's
``a`` (no obstacles) and ``b`` (four corner cubes), the evaluation worlds ``unseen1``,
``unseen2`` and ``moving`` (Figs. 2, 4, 6), and ``b_random``: a stage (b) of random layouts of
five mixed obstacles, redrawn every episode (a training world of ours, not the paper's).
"""

from __future__ import annotations

import functools
from dataclasses import dataclass
from typing import Any

import numpy as np
from gymnasium.utils import EzPickle

from roughnav.envs.base import GoalTask, PhysicsSpec
from roughnav.envs.flat import FlatNavEnv
from roughnav.envs.rewards import StepContext
from roughnav.sim.arenas import ArenaSpec, Layout, MovingObstacle, Obstacle, named_layout
from roughnav.sim.robots import DiffDrive
from roughnav.sim.sensors import Lidar2D

ARENA_SIZE = 4.0
"""Side of the square arena (m), Sec. III-A ("a 4x4 ground")."""
V_MAX, OMEGA_MAX = 0.5, 0.5
"""Velocity limits (m/s, rad/s), Sec. III-A."""
RANGE_NORMALISATION = 3.5
"""Range findings are divided by 3.5 m (authors' code, environment.py line 189)."""
COLLISION_RANGE = 0.2
"""c_o: a range below 0.2 m is a collision (authors' code, environment.py line 100)."""
ARRIVE_DISTANCE = 0.2
"""c_d: the target is reached within 0.2 m (authors' code, training threshold, line 35)."""
EPISODE_STEPS = 250
"""Steps per episode (authors' code, ddpg_stage_1.py line 72: ``one_round_step >= 250``)."""
WORLDS = ("a", "b", "b_random", "unseen1", "unseen2", "moving")
LAYOUT_TRIES = 20
"""Draws of a random layout before giving up (each draw places every obstacle 500 times)."""


@dataclass(frozen=True)
class TaiReward:
    """Sec. III-C: r = 120 if d_t < c_d; -100 if min x_t < c_o; else 500 (d_{t-1} - d_t).

    Terms ``arrive``, ``collision``, ``progress`` (one of them is non-zero each step; an
    arrival outranks a collision in the same step, as in the authors' ``setReward``).
    """

    arrive: float = 120.0
    collision: float = -100.0
    progress_gain: float = 500.0

    def __call__(self, ctx: StepContext) -> dict[str, float]:
        terms = {"arrive": 0.0, "collision": 0.0, "progress": 0.0}
        if ctx.reached:
            terms["arrive"] = self.arrive
        elif ctx.collided:
            terms["collision"] = self.collision
        else:
            terms["progress"] = self.progress_gain * (ctx.prev_distance - ctx.distance)
        return terms


UNSEEN1 = ArenaSpec(
    size_x=ARENA_SIZE,
    size_y=ARENA_SIZE,
    n_obstacles=5,
    shapes=("box", "cylinder", "sphere"),
    size_range=(0.3, 0.5),
    height=0.4,
    min_clearance=0.6,
)
"""Unseen env 1 (Fig. 4a): cube, sphere and cylinder obstacles at random positions; the count
and sizes are read off the figure approximately (unstated in the text)."""

UNSEEN2 = ArenaSpec(
    size_x=ARENA_SIZE,
    size_y=ARENA_SIZE,
    n_obstacles=8,
    shapes=("box", "cylinder", "sphere"),
    size_range=(0.3, 0.5),
    height=0.4,
    min_clearance=0.45,
)
"""Unseen env 2 (Fig. 4b): more obstacles and narrower passages than unseen env 1."""

B_RANDOM = ArenaSpec(
    size_x=ARENA_SIZE,
    size_y=ARENA_SIZE,
    n_obstacles=5,
    shapes=("box", "cylinder", "sphere"),
    size_range=(0.3, 0.5),
    height=0.4,
    min_clearance=0.4,
)
"""``b_random``: five obstacles of the unseen worlds' shapes and sizes (as many as unseen env 1
has) at random positions, at least 0.4 m apart, redrawn at every reset from the episode's
generator. Nothing excludes a draw close to a fixed unseen layout (those come from their own
seeds, :data:`UNSEEN_LAYOUT_SEEDS`)."""

UNSEEN_LAYOUT_SEEDS = {"unseen1": 101, "unseen2": 202}
"""Each unseen env is one fixed world, as in the paper; these seeds draw them."""

MOVING_SPEED = 0.2
"""Speed of the moving cube (m/s), Sec. IV."""


def moving_layout() -> Layout:
    """The ``moving`` world: the four corner cubes plus a cube crossing the arena at 0.2 m/s."""
    corners = named_layout("four_corners_4x4")
    cube = Obstacle.box(0.0, -1.2, (0.4, 0.4, 0.4))
    crossing = MovingObstacle(cube, waypoints=((0.0, -1.2), (0.0, 1.2)), speed=MOVING_SPEED)
    return Layout(ARENA_SIZE, ARENA_SIZE, obstacles=corners.obstacles, moving=(crossing,))


def world_arena(world: str) -> dict[str, Any]:
    """The ``arena`` (and ``layout_seed``) arguments of FlatNavEnv for one of :data:`WORLDS`."""
    if world == "a":
        return {"arena": "empty_4x4"}
    if world == "b":
        return {"arena": "four_corners_4x4"}
    if world == "b_random":
        return {"arena": B_RANDOM}
    if world in UNSEEN_LAYOUT_SEEDS:
        spec = UNSEEN1 if world == "unseen1" else UNSEEN2
        return {"arena": spec, "layout_seed": UNSEEN_LAYOUT_SEEDS[world]}
    if world == "moving":
        return {"arena": moving_layout()}
    raise ValueError(f"world: unknown {world!r}; allowed: {', '.join(WORLDS)}")


class MaplessNavEnv(FlatNavEnv):
    """``FlatNavEnv`` with the parts of Yuan's paper (``roughnav/MaplessNav-v0``).

    ## Description
    A TurtleBot-like kinematic diff drive (radius 0.105 m) that never reverses drives to
    targets in a walled 4 x 4 m arena, seeing ten range findings over its front 180 degrees,
    the target in polar coordinates and its previous action: the 14-D state of Tai et al.
    (Sec. III-A). Targets respawn on arrival, so an episode collects as many as it can.
    ``world`` picks the arena: the curriculum's ``"a"`` (walls only, Fig. 2a) and ``"b"``
    (four corner cubes, Fig. 2b), the evaluation worlds ``"unseen1"``, ``"unseen2"`` (fixed
    random layouts, Fig. 4) and ``"moving"`` (the corner cubes plus a cube crossing the arena
    at 0.2 m/s, Fig. 6), and ``"b_random"`` (five random obstacles redrawn every episode; a
    training world of ours, not the paper's). One action per 0.1 s.

    ## Action Space
    ``Box(-1, 1, (2,), float32)``, clipped to [-1, 1] and mapped affinely onto the robot's
    command range (:class:`~roughnav.envs.actions.ContinuousAffine`). ``v`` is an affine map
    of tanh, which equals a sigmoid output (the paper's linear-velocity activation):

    | Index | Action | Unit | Range |
    |---|---|---|---|
    | 0 | forward speed v = min_speed + (0.5 - min_speed) (a0 + 1) / 2 | m/s | [min_speed, 0.5] |
    | 1 | yaw rate omega = 0.5 a1 (counter-clockwise positive) | rad/s | [-0.5, 0.5] |

    ## Observation Space
    ``Box((14,), float32)``. Beam angles are in the robot frame, counter-clockwise from
    straight ahead; a range is clipped to [0.12, 3.5] m and divided by 3.5 m (authors' code,
    environment.py line 189). The space's bounds are [0, 1] for the ranges and the distance,
    [-1, 1] for the rest.

    | Index | Observation | Unit | Range |
    |---|---|---|---|
    | 0 | beam 0 range, at -90°, right | m / 3.5 m | [0.034, 1] |
    | 1 | beam 1 range, at -70° | m / 3.5 m | [0.034, 1] |
    | 2 | beam 2 range, at -50° | m / 3.5 m | [0.034, 1] |
    | 3 | beam 3 range, at -30° | m / 3.5 m | [0.034, 1] |
    | 4 | beam 4 range, at -10° | m / 3.5 m | [0.034, 1] |
    | 5 | beam 5 range, at +10° | m / 3.5 m | [0.034, 1] |
    | 6 | beam 6 range, at +30° | m / 3.5 m | [0.034, 1] |
    | 7 | beam 7 range, at +50° | m / 3.5 m | [0.034, 1] |
    | 8 | beam 8 range, at +70° | m / 3.5 m | [0.034, 1] |
    | 9 | beam 9 range, at +90°, left | m / 3.5 m | [0.034, 1] |
    | 10 | target distance / 5.66 m (the arena's diagonal), clipped | m / 5.66 m | [0, 1] |
    | 11 | target bearing in the robot frame (left positive) / pi | rad / pi | (-1, 1] |
    | 12 | previous action a0 (the previous v, normalised; 0 after a reset) | 1 | [-1, 1] |
    | 13 | previous action a1 (the previous omega, normalised; 0 after a reset) | 1 | [-1, 1] |

    ## Rewards
    :class:`TaiReward`, Sec. III-C: r = 120 if d_t < c_d; -100 if min x_t < c_o; else
    500 (d_(t-1) - d_t), with c_d = ``arrive_distance`` and c_o = 0.2 m. Terms in ``info``
    (exactly one is non-zero each step; an arrival outranks a collision in the same step):
    ``reward_arrive``, ``reward_collision``, ``reward_progress``. After an arrival the
    progress counts from the new target.

    ## Starting State
    A uniformly drawn free point at least 0.255 m (the radius plus 0.15 m) from every
    obstacle and wall, the heading uniform in [-pi, pi); the target a free point at least
    0.5 m from the start. A moving obstacle starts at its first waypoint. The previous
    action is 0.

    ## Episode End
    Terminated on a collision: the paper's min x_t < c_o evaluated on the exact distance from
    the robot's centre to the nearest obstacle or wall (a dense 360 degree scan), < 0.2 m, not
    on the ten sparse beams, so an obstacle between two beams still counts. Reaching a target
    (centre within ``arrive_distance``) does not end it: ``is_success`` is set, a new target
    is drawn (free, >= 0.5 m away) and ``goals_reached`` counts up. Truncated after 250 steps
    (authors' code, ddpg_stage_1.py line 72). ``info`` also has ``flipped`` and ``stuck``
    (always False here) and ``distance`` (m, to the current target).

    ## Arguments
    * ``world``: one of :data:`WORLDS` (default ``"a"``; the registration's too).
    * ``arrive_distance``: c_d, the target radius (m, default 0.2).
    * ``layout``: an explicit :class:`~roughnav.sim.arenas.Layout` replacing the world's
      arena (the Fig. 6 probes).
    * ``min_speed``: a speed floor in [0, 0.5) m/s: the action maps onto v in
      [min_speed, 0.5] m/s, the robot's command range (default 0: the paper's).
    * ``render_mode``: ``"rgb_array"`` or ``"human"``.
    """

    def __init__(
        self,
        *,
        world: str = "a",
        arrive_distance: float = ARRIVE_DISTANCE,
        layout: Layout | None = None,
        min_speed: float = 0.0,
        render_mode: str | None = None,
    ) -> None:
        if not 0.0 <= min_speed < V_MAX:
            raise ValueError(f"min_speed must be in [0, {V_MAX}) m/s, got {min_speed!r}")
        self.world_name = world
        self.min_speed = float(min_speed)
        robot = functools.partial(DiffDrive, v_max=V_MAX, omega_max=OMEGA_MAX, v_min=min_speed)
        radius = 0.105  # TurtleBot3 Burger footprint, the DiffDrive default
        arena = world_arena(world) if layout is None else {"arena": layout}
        super().__init__(
            **arena,
            robot=robot,
            lidar=functools.partial(
                Lidar2D, n_beams=10, fov=3.141592653589793, max_range=RANGE_NORMALISATION
            ),
            task=GoalTask(
                goal_radius=arrive_distance,
                min_goal_distance=0.5,
                collision_margin=COLLISION_RANGE - radius,
                continue_after_goal=True,
                reward=TaiReward(),
            ),
            physics=PhysicsSpec(physics_hz=10.0, substeps=1),
            start_clearance=0.15,
            render_mode=render_mode,
        )
        EzPickle.__init__(
            self,
            world=world,
            arrive_distance=arrive_distance,
            layout=layout,
            min_speed=min_speed,
            render_mode=render_mode,
        )

    def _make_layout(self, rng: np.random.Generator) -> Layout:
        """A random world's layout, drawn again from the same generator (so still seeded) in
        the rare draw whose obstacles do not fit; a fixed world's layout as it is."""
        if not self.new_layout_each_episode:  # fixed seed or named: a redraw repeats it
            return super()._make_layout(rng)
        for _ in range(LAYOUT_TRIES - 1):
            try:
                return super()._make_layout(rng)
            except RuntimeError:
                continue
        return super()._make_layout(rng)
