"""Rough-terrain navigation: a 4x4 vehicle on a heightfield, seeing depth and elevation."""

from __future__ import annotations

import functools
import math

import gymnasium as gym
import numpy as np

from roughnav.envs.base import GoalTask, NavEnv, PhysicsSpec, RobotFactory
from roughnav.sim.robots import Jaguar4x4, RobotState
from roughnav.sim.sensors import DepthCamera, Orientation
from roughnav.sim.terrain import (
    Heightfield,
    TerrainSpec,
    elevation_map,
    generate_with_traversability,
    raymarch_depth,
    traversability_map,
)

DepthFactory = type[DepthCamera] | functools.partial


class RoughTerrainNavEnv(NavEnv):
    """Drive a 4x4 rough-terrain vehicle to a goal over unknown hills, valleys and rubble.

    ## Description
    The terrain is a heightfield generated to a target traversable fraction for the robot's
    climbing limits (the A3C paper trains at 70-90 %). Parts: a robot (default
    :class:`~roughnav.sim.robots.Jaguar4x4`), the terrain (``terrain`` spec,
    ``traversability``, ``max_slope_deg``, ``max_step_m``), a forward depth camera ray-cast
    over the height array (``depth``), a robot-centred elevation map read from the height
    array, the robot's orientation, and a :class:`GoalTask`.

    ## Action Space
    ``Box(-1, 1, (2,))`` mapped onto (v, omega).

    ## Observation Space
    ``Dict``:
    ``depth`` ``(1, H, W)`` depth / far in [0, 1];
    ``elevation`` ``(1, cells, cells)`` heights relative to the ground under the robot divided
    by ``elevation_scale``, clipped to [-1, 1] (row 0 ahead, column 0 left);
    ``orientation`` ``(3,)`` roll, pitch and goal bearing, each / pi;
    ``goal`` ``(1,)`` goal distance / ``distance_scale`` clipped to [0, 1].

    ## Rewards
    ``task.reward`` (default :class:`~roughnav.envs.rewards.ProgressReward`), terms in
    ``info`` as ``reward_<term>``.

    ## Starting State
    Start and goal are drawn among traversable cells, ``task.min_goal_distance`` to
    ``task.max_goal_distance`` apart, the vehicle dropped just above the ground. With
    ``new_terrain_each_episode`` the terrain is regenerated at every reset.

    ## Episode End
    Terminated on reaching the goal, on flipping over (tilt beyond 75 degrees) or when stuck
    (``task.stuck_steps``); truncated by ``max_episode_steps``.

    ## Arguments
    ``terrain``, ``traversability``, ``max_slope_deg``, ``max_step_m``, ``robot``, ``depth``,
    ``elevation_cells``, ``elevation_size_m``, ``elevation_scale``, ``task``, ``physics``,
    ``new_terrain_each_episode``, ``render_mode``.
    """

    def __init__(
        self,
        *,
        terrain: TerrainSpec = TerrainSpec(size_x=12.7, size_y=12.7, resolution=0.1),
        traversability: float = 0.8,
        max_slope_deg: float = 25.0,
        max_step_m: float = 0.15,
        robot: RobotFactory = Jaguar4x4,
        depth: DepthFactory = functools.partial(
            DepthCamera, width=84, height=84, far=8.0, mount=(0.3, 0.0, 0.5), pitch=0.25
        ),
        elevation_cells: int = 84,
        elevation_size_m: float = 4.0,
        elevation_scale: float = 1.0,
        task: GoalTask = GoalTask(
            goal_radius=0.5, min_goal_distance=3.0, max_goal_distance=8.0, stuck_steps=50
        ),
        physics: PhysicsSpec = PhysicsSpec(physics_hz=240.0, substeps=12),
        new_terrain_each_episode: bool = True,
        render_mode: str | None = None,
    ) -> None:
        super().__init__(
            robot=robot,
            task=task,
            physics=physics,
            render_mode=render_mode,
            terrain=terrain,
            traversability=traversability,
            max_slope_deg=max_slope_deg,
            max_step_m=max_step_m,
            depth=depth,
            elevation_cells=elevation_cells,
            elevation_size_m=elevation_size_m,
            elevation_scale=elevation_scale,
            new_terrain_each_episode=new_terrain_each_episode,
        )
        if not 0.0 < traversability < 1.0:
            raise ValueError(f"traversability: must be in (0, 1), got {traversability!r}")
        self.terrain_spec = terrain
        self.traversability = traversability
        self.max_slope_deg = max_slope_deg
        self.max_step_m = max_step_m
        self.camera = depth()
        self.orientation = Orientation()
        self.elevation_cells = elevation_cells
        self.elevation_size_m = elevation_size_m
        self.elevation_scale = elevation_scale
        self.new_terrain_each_episode = new_terrain_each_episode
        self.distance_scale = math.hypot(terrain.size_x, terrain.size_y)
        self.heightfield: Heightfield | None = None
        self._terrain_body: int | None = None
        self._free_cells = np.empty((0, 2))
        h, w = self.camera.shape
        c = elevation_cells
        self.observation_space = gym.spaces.Dict(
            {
                "depth": gym.spaces.Box(0.0, 1.0, (1, h, w), np.float32),
                "elevation": gym.spaces.Box(-1.0, 1.0, (1, c, c), np.float32),
                "orientation": gym.spaces.Box(-1.0, 1.0, (3,), np.float32),
                "goal": gym.spaces.Box(0.0, 1.0, (1,), np.float32),
            }
        )

    def _build_scene(self, rng: np.random.Generator) -> None:
        if self.heightfield is not None and not self.new_terrain_each_episode:
            return
        hf = generate_with_traversability(
            self.terrain_spec, self.traversability, rng, self.max_slope_deg, self.max_step_m
        )
        c = self.world.client
        if self._terrain_body is not None:
            c.removeBody(self._terrain_body)
        self._terrain_body = hf.add_to(c)
        self.heightfield = hf
        self.camera.raymarch = functools.partial(raymarch_depth, hf)
        free = traversability_map(hf, self.max_slope_deg, self.max_step_m)
        # keep a margin from the terrain's edge so the vehicle cannot drive off the world
        margin = 1.0
        jj, ii = np.nonzero(free)
        xs, ys = hf.xs[ii], hf.ys[jj]
        x_min, x_max, y_min, y_max = hf.extent
        keep = (xs > x_min + margin) & (xs < x_max - margin)
        keep &= (ys > y_min + margin) & (ys < y_max - margin)
        self._free_cells = np.stack([xs[keep], ys[keep]], axis=1)
        if len(self._free_cells) == 0:
            raise RuntimeError("no traversable cell away from the terrain's edge; raise it")

    def _ground_z(self, x: float, y: float) -> float:
        assert self.heightfield is not None
        return float(self.heightfield.height_at(x, y)) + 0.05

    def _sample_start_goal(
        self, rng: np.random.Generator
    ) -> tuple[tuple[float, float, float], tuple[float, float]]:
        cells = self._free_cells
        for _ in range(1000):
            start, goal = cells[rng.integers(len(cells), size=2)]
            d = float(np.hypot(*(goal - start)))
            if self.task.min_goal_distance <= d <= self.task.max_goal_distance:
                yaw = float(rng.uniform(-math.pi, math.pi))
                return (float(start[0]), float(start[1]), yaw), (float(goal[0]), float(goal[1]))
        raise RuntimeError("no start/goal pair at the requested distances; relax them")

    def _sample_goal(self, rng: np.random.Generator, x: float, y: float) -> tuple[float, float]:
        goal = self._free_cells[rng.integers(len(self._free_cells))]
        return float(goal[0]), float(goal[1])

    def _clearance(self, state: RobotState) -> float:
        # on open terrain the hazards are flips and getting stuck, not contact with obstacles
        return math.inf

    def _observe(self, state: RobotState) -> dict[str, np.ndarray]:
        assert self.robot is not None and self.heightfield is not None
        depth = self.camera.observe(self.robot) / np.float32(self.camera.far)
        elevation = elevation_map(
            self.heightfield, state.x, state.y, state.yaw, self.elevation_size_m,
            self.elevation_cells,
        )  # fmt: skip
        elevation = np.clip(elevation / self.elevation_scale, -1.0, 1.0)
        distance = self._goal_distance(state)
        orientation = self.orientation.observe(self.robot, self.goal) / np.pi
        return {
            "depth": depth[None].astype(np.float32),
            "elevation": elevation[None].astype(np.float32),
            "orientation": np.clip(orientation, -1.0, 1.0).astype(np.float32),
            "goal": np.array([min(distance / self.distance_scale, 1.0)], dtype=np.float32),
        }

    def _render_frame(self) -> np.ndarray:
        return self.world.rgb_top_down(extent=self.terrain_spec.size_x)
