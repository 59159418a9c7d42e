"""Flat-arena lidar navigation: a robot, an arena of obstacles, a 2-D lidar, a polar goal."""

from __future__ import annotations

import functools
import math

import gymnasium as gym
import numpy as np
from gymnasium.utils import EzPickle

from roughnav.envs.actions import ActionMap
from roughnav.envs.base import GoalTask, NavEnv, PhysicsSpec, RobotFactory
from roughnav.sim.arenas import Arena, ArenaSpec, Layout, generate_layout, named_layout
from roughnav.sim.robots import DiffDrive, RobotState
from roughnav.sim.sensors import Lidar2D

LidarFactory = type[Lidar2D] | functools.partial


class FlatNavEnv(NavEnv):
    """Drive to a goal through a flat arena of static (and moving) obstacles, seeing by lidar.

    ## Description
    A robot starts at a random free pose in a walled arena and must reach a random goal
    without touching an obstacle. Parts: a robot (``robot``, default a TurtleBot3-like
    :class:`~roughnav.sim.robots.DiffDrive`), an arena (``arena``: a random
    :class:`~roughnav.sim.arenas.ArenaSpec`, fixed by ``layout_seed`` or redrawn, an explicit
    :class:`~roughnav.sim.arenas.Layout`, or a named layout), a
    :class:`~roughnav.sim.sensors.Lidar2D` (``lidar``) and a :class:`GoalTask` (``task``).

    ## Action Space
    ``action_map.space`` (:mod:`roughnav.envs.actions`); by default ``Box(-1, 1, (2,))``,
    clipped and mapped linearly onto the robot's command range, e.g. (v, omega)
    (:class:`~roughnav.envs.actions.ContinuousAffine`).

    ## Observation Space
    ``Box((n_beams + 4,))``, float32, with ``n = lidar.n_beams`` and beam angles in the robot
    frame (counter-clockwise, see :class:`~roughnav.sim.sensors.Lidar2D`):

    | Index | Observation | Unit | Range |
    |---|---|---|---|
    | 0 .. n-1 | beam ranges / ``max_range`` | m / max_range | [min_range / max_range, 1] |
    | n | goal distance / ``distance_scale``, clipped | m / distance_scale | [0, 1] |
    | n+1 | goal bearing in the robot frame (left positive) / pi | rad / pi | (-1, 1] |
    | n+2, n+3 | previous action (the action map's ``normalise``; 0 after a reset) | 1 | [-1, 1] |

    ## Rewards
    ``task.reward`` (default :class:`~roughnav.envs.rewards.ProgressReward`); every term is in
    ``info`` as ``reward_<term>`` and the terms sum to the reward.

    ## Starting State
    A free start pose with a uniform heading and a free goal between
    ``task.min_goal_distance`` and ``task.max_goal_distance`` away, both at least the robot's
    radius plus ``start_clearance`` from obstacles. With ``new_layout_each_episode`` the arena
    is redrawn at every reset, otherwise it is drawn once at the first reset.

    ## Episode End
    Terminated on reaching the goal (unless ``task.continue_after_goal``), on a collision (the
    footprint closer than ``task.collision_margin`` to an obstacle or a wall), on a flip, or
    when stuck (``task.stuck_steps``); truncated by the registration's ``max_episode_steps``.

    ## Arguments
    ``arena``, ``robot``, ``lidar``, ``task``, ``physics``, ``new_layout_each_episode``,
    ``layout_seed``, ``start_clearance``, ``distance_scale`` (None: the arena's diagonal),
    ``action_map`` (None: :class:`~roughnav.envs.actions.ContinuousAffine` onto the robot's
    command range), ``render_mode``.
    """

    def __init__(
        self,
        *,
        arena: ArenaSpec | Layout | str = ArenaSpec(size_x=6.0, size_y=6.0, n_obstacles=6),
        robot: RobotFactory = functools.partial(DiffDrive, v_max=0.5, omega_max=1.5),
        lidar: LidarFactory = functools.partial(Lidar2D, n_beams=24, max_range=3.5),
        task: GoalTask = GoalTask(goal_radius=0.3, collision_margin=0.02),
        physics: PhysicsSpec = PhysicsSpec(physics_hz=240.0, substeps=24),
        new_layout_each_episode: bool = True,
        layout_seed: int | None = None,
        start_clearance: float = 0.25,
        distance_scale: float | None = None,
        action_map: ActionMap | None = None,
        render_mode: str | None = None,
    ) -> None:
        super().__init__(
            robot=robot, task=task, physics=physics, action_map=action_map, render_mode=render_mode
        )
        EzPickle.__init__(
            self,
            arena=arena,
            robot=robot,
            lidar=lidar,
            task=task,
            physics=physics,
            new_layout_each_episode=new_layout_each_episode,
            layout_seed=layout_seed,
            start_clearance=start_clearance,
            distance_scale=distance_scale,
            action_map=action_map,
            render_mode=render_mode,
        )
        self.arena_spec = arena
        random_layout = isinstance(arena, ArenaSpec) and layout_seed is None
        self.new_layout_each_episode = new_layout_each_episode and random_layout
        self.layout_seed = layout_seed
        self.start_clearance = start_clearance
        self.lidar = lidar()
        self.world.add_ground()
        self.arena: Arena | None = None
        size = self._layout_size()
        self.distance_scale = distance_scale or math.hypot(*size)
        n = self.lidar.n_beams
        low = np.concatenate([np.zeros(n), [0.0, -1.0, -1.0, -1.0]]).astype(np.float32)
        high = np.ones(n + 4, dtype=np.float32)
        self.observation_space = gym.spaces.Box(low, high, dtype=np.float32)
        self._ranges = np.full(n, self.lidar.max_range, dtype=np.float32)
        self._goal_marker: int | None = None

    def _layout_size(self) -> tuple[float, float]:
        spec = self.arena_spec
        if isinstance(spec, str):
            spec = named_layout(spec)
        return spec.size_x, spec.size_y

    def _make_layout(self, rng: np.random.Generator) -> Layout:
        if isinstance(self.arena_spec, str):
            return named_layout(self.arena_spec)
        if isinstance(self.arena_spec, Layout):
            return self.arena_spec
        if self.layout_seed is not None:
            rng = np.random.default_rng(self.layout_seed)
        return generate_layout(self.arena_spec, rng)

    def _build_scene(self, rng: np.random.Generator) -> None:
        if self.arena is None or self.new_layout_each_episode:
            if self.arena is not None:
                self.arena.remove()
            self.arena = Arena(self.world, self._make_layout(rng))
        else:
            self.arena.reset()
        self.lidar.rng = rng

    def _sample_start_goal(
        self, rng: np.random.Generator
    ) -> tuple[tuple[float, float, float], tuple[float, float]]:
        assert self.arena is not None and self.robot is not None
        start, goal = self.arena.sample_start_goal(
            rng,
            self.robot.radius + self.start_clearance,
            min_distance=self.task.min_goal_distance,
            max_distance=self.task.max_goal_distance,
        )
        return (start[0], start[1], float(rng.uniform(-math.pi, math.pi))), goal

    def _sample_goal(self, rng: np.random.Generator, x: float, y: float) -> tuple[float, float]:
        assert self.arena is not None and self.robot is not None
        clearance = self.robot.radius + self.start_clearance
        for _ in range(1000):
            goal = self.arena.sample_free(rng, clearance)
            if (
                self.task.min_goal_distance
                <= math.dist(goal, (x, y))
                <= self.task.max_goal_distance
            ):
                return goal
        return self.arena.sample_free(rng, clearance)

    def _clearance(self, state: RobotState) -> float:
        assert self.arena is not None and self.robot is not None
        return float(self.arena.distance(state.x, state.y)) - self.robot.radius

    def _min_range(self) -> float:
        return float(self._ranges.min())

    def _observe(self, state: RobotState) -> np.ndarray:
        assert self.robot is not None
        self._ranges = self.lidar.observe(self.robot)
        distance, bearing = self.goal_polar(state)
        obs = np.empty(self.observation_space.shape, dtype=np.float32)
        n = self.lidar.n_beams
        obs[:n] = self._ranges / self.lidar.max_range
        obs[n] = min(distance / self.distance_scale, 1.0)
        obs[n + 1] = bearing / math.pi
        obs[n + 2 :] = self._last_action
        return obs

    def _render_frame(self) -> np.ndarray:
        c = self.world.client
        if self._goal_marker is None:
            visual = c.createVisualShape(c.GEOM_CYLINDER, radius=0.12, length=0.02,
                                         rgbaColor=(0.1, 0.8, 0.2, 1.0))  # fmt: skip
            self._goal_marker = c.createMultiBody(baseVisualShapeIndex=visual)
        c.resetBasePositionAndOrientation(
            self._goal_marker, (float(self.goal[0]), float(self.goal[1]), 0.01), (0, 0, 0, 1)
        )
        size = self._layout_size()
        return self.world.rgb_top_down(extent=max(size) + 0.5)
