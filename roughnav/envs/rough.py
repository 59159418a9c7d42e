"""Rough-terrain navigation: a 4x4 vehicle on a heightfield, seeing depth and elevation."""

from __future__ import annotations

import functools
import math

import gymnasium as gym
import numpy as np
from gymnasium.utils import EzPickle

from roughnav.envs.actions import ActionMap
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
    ``roughnav/RoughTerrainNav-v0``. The terrain is a heightfield generated to a target
    traversable fraction for the robot's climbing limits (the A3C paper trains at 70-90 %;
    default 80 % of a 12.7 x 12.7 m field at 0.1 m resolution, a cell traversable below
    ``max_slope_deg`` 25 degrees and ``max_step_m`` 0.15 m). Parts: a robot (default
    :class:`~roughnav.sim.robots.Jaguar4x4`, a skid-steer under PyBullet contact that climbs,
    slides and flips), the terrain (``terrain`` spec, ``traversability``, ``max_slope_deg``,
    ``max_step_m``), a forward depth camera ray-cast over the height array (``depth``), a
    robot-centred elevation map read from the height array, the robot's orientation, and a
    :class:`GoalTask`. Physics at 240 Hz, 12 substeps: one action per 0.05 s.

    ## Action Space
    ``action_map.space``; by default ``Box(-1, 1, (2,), float32)``, clipped to [-1, 1] and
    mapped affinely onto the robot's command range
    (:class:`~roughnav.envs.actions.ContinuousAffine`), held for one control period:

    | Index | Action | Unit | Range |
    |---|---|---|---|
    | 0 | commanded forward speed v = 1.2 a0 (the Jaguar's v_max) | m/s | [-1.2, 1.2] |
    | 1 | commanded yaw rate omega = a1 (counter-clockwise positive) | rad/s | [-1, 1] |

    ## Observation Space
    ``Dict`` of float32 arrays. ``depth`` is the camera's z-depth (along the optical axis)
    clipped to its [near, far] = [0.1, 8] m; the camera (default 84 x 84, 60 degrees wide)
    sits at (0.3, 0, 0.5) m on the robot, pitched 0.25 rad down. ``elevation`` covers an
    ``elevation_size_m`` (4 m) square around the robot in ``elevation_cells`` (84) cells,
    row 0 farthest ahead, column 0 leftmost, heights relative to the ground under the robot.

    | Key | Observation | Unit | Range |
    |---|---|---|---|
    | ``depth`` | ``(1, H, W)`` depth image / far | m / 8 m | [0.0125, 1] |
    | ``elevation`` | ``(1, cells, cells)`` heights / elevation_scale, clipped | m / 1 m | [-1, 1] |
    | ``orientation`` | ``(3,)`` roll, pitch, goal bearing (left +) / pi | rad / pi | [-1, 1] |
    | ``goal`` | ``(1,)`` goal distance / 17.96 m (the diagonal), clipped | m / 17.96 m | [0, 1] |

    (The pitch stays within [-0.5, 0.5].)

    ## Rewards
    ``task.reward``, by default :class:`~roughnav.envs.rewards.ProgressReward` (Tai et al.,
    IROS 2017, Eq. 3, with a time cost); each term is in ``info`` as ``reward_<term>`` and
    they sum to the reward: ``goal`` +100 on reaching the goal; ``collision`` -100 on a flip
    (open terrain has no obstacles to collide with); otherwise ``progress``
    10 (d_prev - d), d the goal distance (m) after the step, and ``time`` -0.05.

    ## Starting State
    With ``new_terrain_each_episode`` (the default) the terrain is regenerated from the
    episode's generator at every reset. Start and goal are drawn among traversable cells at
    least 1 m from the terrain's edge, ``task.min_goal_distance`` to
    ``task.max_goal_distance`` (3 to 8 m) apart; the heading is uniform in [-pi, pi) and the
    vehicle is dropped at rest 0.05 m above the ground.

    ## Episode End
    Terminated on reaching the goal (the base within 0.5 m, ``is_success``), on flipping
    over (tilt beyond 75 degrees, ``flipped``) or when stuck (moved less than 0.05 m over
    the last ``task.stuck_steps`` = 50 steps, ``stuck``); ``collision`` is always False.
    Truncated after 500 steps (the registration's ``max_episode_steps``). ``info`` also has
    ``distance`` (m) and ``goals_reached``.

    ## Arguments
    ``terrain``, ``traversability``, ``max_slope_deg``, ``max_step_m``, ``robot``, ``depth``
    (a :class:`~roughnav.sim.sensors.DepthCamera` factory; its size sets H, W),
    ``elevation_cells``, ``elevation_size_m``, ``elevation_scale``, ``task``, ``physics``,
    ``new_terrain_each_episode``, ``action_map`` (None:
    :class:`~roughnav.envs.actions.ContinuousAffine` onto the robot's command range),
    ``render_mode`` (``"rgb_array"`` or ``"human"``).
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
        action_map: ActionMap | None = None,
        render_mode: str | None = None,
    ) -> None:
        super().__init__(
            robot=robot, task=task, physics=physics, action_map=action_map, render_mode=render_mode
        )
        EzPickle.__init__(
            self,
            terrain=terrain,
            traversability=traversability,
            max_slope_deg=max_slope_deg,
            max_step_m=max_step_m,
            robot=robot,
            depth=depth,
            elevation_cells=elevation_cells,
            elevation_size_m=elevation_size_m,
            elevation_scale=elevation_scale,
            task=task,
            physics=physics,
            new_terrain_each_episode=new_terrain_each_episode,
            action_map=action_map,
            render_mode=render_mode,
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
        if self._terrain_body is not None:
            # a new world, not a removed body: PyBullet would keep the old heightfield's data
            self.world.clear()
            self.robot = None  # reset() builds a new one on the new terrain
        self._terrain_body = hf.add_to(self.world.client)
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
