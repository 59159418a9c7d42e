"""Off-road driving on classed ground (Manderson et al., hindsight paper), registered as
``roughnav/OffRoadNav-v0`` with the other presets (:data:`roughnav.envs.PRESETS`).

Parts: the :class:`~roughnav.sim.robots.CarLike` 1:5 buggy, ground from
:func:`~roughnav.sim.terrain.generate_classed_terrain` (smooth, medium and rough patches and
raised obstacles), a forward :class:`~roughnav.sim.offroad.GroundCamera`, an
:class:`~roughnav.sim.sensors.Imu` read at 60 Hz inside each control period
(:class:`~roughnav.sim.offroad.SampledWorld`), a :class:`~roughnav.sim.offroad.BumpSensor`, and
waypoints drawn at the paper's successive distances (scaled).
"""

from __future__ import annotations

import functools
import math
from collections import deque
from collections.abc import Sequence
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium.utils import EzPickle
from scipy import ndimage

from roughnav.envs.actions import ActionMap
from roughnav.envs.base import GoalTask, NavEnv, PhysicsSpec, RobotFactory
from roughnav.sim.offroad import (
    BumpSensor,
    GroundCamera,
    RoughnessLabeler,
    SampledWorld,
    rms_acceleration,
)
from roughnav.sim.robots import CarLike, RobotState
from roughnav.sim.sensors import DepthCamera, Imu
from roughnav.sim.terrain import (
    ClassedTerrain,
    TerrainClass,
    TerrainSpec,
    generate_classed_terrain,
    raymarch_depth,
)

ENV_ID = "roughnav/OffRoadNav-v0"
IMU_HZ = 60.0
"""The IMU's rate (Sec. III-C: windows of 20 samples at 60 Hz)."""
WINDOW = 20
"""IMU samples per roughness window, and so per control period: 20 / 60 Hz = 1/3 s."""
THRESHOLDS = (1.2, 2.7)
"""Vertical RMS acceleration (m/s²) between smooth and medium, and medium and rough. The paper
states none; ours, set once at the middles between the classes' median RMS measured by 1,200
steps of random driving on validation terrains of seed 800,000 at 240 Hz (0.54, 1.85 and
3.56 m/s²; the notebook's section 1 measures them again and shows the confusion they give)."""
WHEEL_TORQUE = 20.0
"""N m per driven wheel: with CarLike's default 8 the buggy stalls in rough patches (a rough
step's median RMS then falls to a medium one's)."""
WAYPOINT_MARGIN = 4.0
"""m: waypoints lie at least this far inside the terrain's edge, 2.5 m inside the line
where an episode ends (1.5 m inside the edge), so that a planner may go round rough ground on
the way to one (with 2 m, runs on fresh terrains ended at the edge chasing waypoints 0.5 m
from it)."""
GOAL_RANGE = 3.0
"""m: the waypoint is observed in the body frame over this length, its length clipped to 1
(the goal input of the paper's model; a farther waypoint is seen by its direction)."""
STALL_STEPS = 6
"""A stall: the buggy ended less than :data:`STALL_M` from where it was this many steps (2 s)
before."""
STALL_M = 0.1
"""m, see :data:`STALL_STEPS`. At the fixed throttle the buggy covers about 0.33 m a step; one
wedged in a rough patch does not get out again, and its IMU then reads about zero, which the
thresholds call smooth. Measured on the quick profile's six collection drives of session 15,
made before stalls ended episodes (7,055 steps): a quarter of seed 0's random steps were spent
stalled and labelled smooth. This rule fires in 12 of their episodes, in 10 of which the buggy
never moved 0.5 m again. Shorter windows also fire on a start from rest in a rough patch, where
the wheels rock the buggy back and forth for a second before it drives out (waypoint run
950,002: 5 cm net in the first 3 steps). A stall is labelled an obstacle and ends the episode,
as a bump does."""
START_CLEARANCE = 1.5
"""m: an episode starts at least this far from any obstacle cell (the bump sensor reaches
0.65 m ahead of the base) and at least :data:`WAYPOINT_MARGIN` inside the edge. With starts
anywhere off obstacles 2 m inside the edge, 2 of 6 waypoint runs on validation terrains
(seeds 800,300-800,305, session 16) ended before the first waypoint for every controller,
goal-only included: one in a bump, one at the edge."""
WAYPOINT_DISTANCE = (5.6, 2.6)
"""Mean and standard deviation (m) of the distance between successive waypoints: the paper's
28 m and 13 m (Sec. IV) divided by 5, to fit 8 waypoints on a 20 m terrain."""


class SteeringOnly(ActionMap):
    """``Box(-1, 1, (1,))``: the steering command, at a fixed ``throttle`` (the paper's model
    takes steering action sequences at the buggy's cruising speed)."""

    def __init__(self, throttle: float) -> None:
        if not 0.0 < throttle <= 1.0:
            raise ValueError(f"throttle: must be in (0, 1], got {throttle!r}")
        self.throttle = float(throttle)
        self.size = 1
        self.space = gym.spaces.Box(-1.0, 1.0, shape=(1,), dtype=np.float32)

    def command(self, action: Any) -> np.ndarray:
        steer = float(np.clip(np.asarray(action, dtype=np.float64).reshape(-1)[0], -1.0, 1.0))
        return np.array([self.throttle, steer])

    def normalise(self, action: Any) -> np.ndarray:
        return self.command(action)[1:].astype(np.float32)

    def __repr__(self) -> str:
        return f"SteeringOnly(throttle={self.throttle})"


def _terrain_spec(size_m: float) -> TerrainSpec:
    """Gentle hills the buggy climbs (relief 0.3 m): the ground's difficulty is its classes."""
    return TerrainSpec(size_x=size_m, size_y=size_m, resolution=0.1, relief=0.3)


class OffRoadNavEnv(NavEnv):
    """Drive a 1:5 buggy over classed off-road ground, past waypoints, feeling the terrain.

    ## Description
    ``roughnav/OffRoadNav-v0`` (Manderson et al.). A square terrain of side ``size_m`` (20 m,
    0.1 m samples) of gentle hills under patches of four classes -- smooth, medium, rough
    (bumps of RMS 0, 1 and 3 cm) and obstacles (raised 0.4 m) -- in the shares of the paper's
    Table I "random" row. The buggy drives at a fixed throttle (0.5: about 1 m/s) and the
    action steers. Every control period of 1/3 s the IMU's 20 samples at 60 Hz give the
    window's vertical RMS acceleration; thresholded, it is the step's measured class (``label``),
    obstacle when the bump sensor fires or the buggy has stalled (moved less than
    :data:`STALL_M` over :data:`STALL_STEPS` steps; a stalled buggy's IMU reads smooth). The
    generator's class under the buggy is ``true_class``, for checking only.

    ## Action Space
    ``Box(-1, 1, (1,), float32)``: steering, +1 full left lock (0.5 rad).

    ## Observation Space
    ``Dict`` of float32 arrays. The camera (default 64 x 36, 100 degrees wide) sits at
    (0.3, 0, 0.5) m on the buggy, pitched 0.7 rad down (it sees the ground from 0.44 m to
    4.9 m ahead of the base, the next step's included), up to 8 m; its frames are the grey
    :class:`~roughnav.sim.offroad.GroundCamera` images, newest last. The waypoint is given in
    the body frame over ``goal_range`` (3 m), its length clipped to 1.

    | Key | Observation | Unit | Range |
    |---|---|---|---|
    | ``image`` | ``(frames, H, W)`` the last ``frames`` (4) camera images | grey level | [0, 1] |
    | ``goal`` | ``(2,)`` waypoint x ahead, y left / ``goal_range`` | m / 3 m | [-1, 1] |

    ## Rewards
    ``terrain``: minus the measured class (0 smooth, -1 medium, -2 rough, -3 obstacle), the
    reward the paper's planner maximises in expectation (Sec. III-B); ``waypoint``: +1 on
    reaching a waypoint.

    ## Starting State
    A new terrain at every reset (``new_terrain_each_episode``); the buggy at rest on a
    random cell :data:`START_CLEARANCE` (1.5 m) or more from any obstacle and
    :data:`WAYPOINT_MARGIN` (4 m) or more inside the edge, heading uniform; the first waypoint
    drawn from there (see ``_sample_goal``), at least 4 m inside the edge.

    ## Episode End
    Terminated on a collision (``collision``: the bump sensor fired), a stall (``stuck``), a
    flip, or leaving the region 1.5 m inside the edge (``off_terrain``). Reaching a waypoint (within
    ``task.goal_radius`` 1 m) draws the next one. Truncated at the registration's 300 steps.
    ``info``: ``label``, ``true_class``, ``rms``, ``x``, ``y``, ``yaw`` beside the base keys.

    ## Arguments
    ``size_m``, ``throttle``, ``image_size`` (W, H), ``frames``, ``hfov_deg``,
    ``thresholds``, ``goal_range``, ``waypoint_distance`` (mean, std), ``robot``, ``task``,
    ``physics_hz`` (240), ``new_terrain_each_episode``, ``bump_scale_m`` (the rough bumps'
    correlation length, 0.1 m), ``render_mode``. The buggy's driven wheels get
    :data:`WHEEL_TORQUE` (20 N m each).
    """

    def __init__(
        self,
        *,
        size_m: float = 20.0,
        throttle: float = 0.5,
        image_size: Sequence[int] = (64, 36),
        frames: int = 4,
        hfov_deg: float = 100.0,
        thresholds: Sequence[float] = THRESHOLDS,
        goal_range: float = GOAL_RANGE,
        waypoint_distance: Sequence[float] = WAYPOINT_DISTANCE,
        robot: RobotFactory = functools.partial(CarLike, max_wheel_torque=WHEEL_TORQUE),
        task: GoalTask = GoalTask(
            goal_radius=1.0,
            continue_after_goal=True,
            stuck_steps=STALL_STEPS,
            stuck_distance=STALL_M,
        ),
        physics_hz: float = 240.0,
        new_terrain_each_episode: bool = True,
        bump_scale_m: float = 0.1,
        render_mode: str | None = None,
    ) -> None:
        every = round(physics_hz / IMU_HZ)
        if every < 1 or abs(every * IMU_HZ - physics_hz) > 1e-6:
            raise ValueError(f"physics_hz: must be a multiple of {IMU_HZ:g}, got {physics_hz!r}")
        physics = PhysicsSpec(physics_hz=physics_hz, substeps=every * WINDOW)
        super().__init__(
            robot=robot,
            task=task,
            physics=physics,
            action_map=SteeringOnly(throttle),
            render_mode=render_mode,
        )
        EzPickle.__init__(
            self,
            size_m=size_m,
            throttle=throttle,
            image_size=tuple(image_size),
            frames=frames,
            hfov_deg=hfov_deg,
            thresholds=tuple(thresholds),
            goal_range=goal_range,
            waypoint_distance=tuple(waypoint_distance),
            robot=robot,
            task=task,
            physics_hz=physics_hz,
            new_terrain_each_episode=new_terrain_each_episode,
            bump_scale_m=bump_scale_m,
            render_mode=render_mode,
        )
        if not size_m >= 8.0:
            raise ValueError(f"size_m: must be >= 8, got {size_m!r}")
        if frames < 1:
            raise ValueError(f"frames: must be >= 1, got {frames!r}")
        # the IMU is read inside the control period: NavEnv's plain world is replaced
        self.world.close()
        self.world = SampledWorld(
            sample_every=every, physics_hz=physics_hz, substeps=every * WINDOW, solver_iterations=10
        )
        width, height = (int(v) for v in image_size)
        self.size_m = float(size_m)
        self.frames = int(frames)
        self.goal_range = float(goal_range)
        self.waypoint_distance = (float(waypoint_distance[0]), float(waypoint_distance[1]))
        self.new_terrain_each_episode = new_terrain_each_episode
        self.bump_scale_m = float(bump_scale_m)
        self.labeler = RoughnessLabeler(thresholds)
        self.camera = GroundCamera(
            DepthCamera(
                width=width,
                height=height,
                hfov=math.radians(hfov_deg),
                far=8.0,
                mount=(0.3, 0.0, 0.5),
                pitch=0.7,
            )
        )
        self.imu = Imu(rate_hz=IMU_HZ)
        self.bump = BumpSensor()
        self.terrain: ClassedTerrain | None = None
        self._window: list[np.ndarray] = []
        self._stack: deque[np.ndarray] = deque(maxlen=self.frames)
        self._free = np.empty((0, 2))
        self._starts = np.empty((0, 2))
        self.observation_space = gym.spaces.Dict(
            {
                "image": gym.spaces.Box(0.0, 1.0, (self.frames, height, width), np.float32),
                "goal": gym.spaces.Box(-1.0, 1.0, (2,), np.float32),
            }
        )

    # -- scene ------------------------------------------------------------------------------

    def _build_scene(self, rng: np.random.Generator) -> None:
        if self.terrain is not None and not self.new_terrain_each_episode:
            self._stack.clear()
            return
        terrain = generate_classed_terrain(
            _terrain_spec(self.size_m), rng, bump_scale_m=self.bump_scale_m
        )
        if self.terrain is not None:
            self.world.clear()  # a new world: PyBullet keeps an old heightfield's data
            self.robot = None
        terrain.heightfield.add_to(self.world.client)
        self.world.add_sample_hook(self._sample_imu)
        self.terrain = terrain
        self.camera.attach(terrain, functools.partial(raymarch_depth, terrain.heightfield), rng)
        hf = terrain.heightfield
        free = terrain.class_map != TerrainClass.OBSTACLE
        jj, ii = np.nonzero(free)
        xs, ys = hf.xs[ii], hf.ys[jj]
        inner = 0.5 * self.size_m - 2.0
        keep = (np.abs(xs) < inner) & (np.abs(ys) < inner)
        self._free = np.stack([xs[keep], ys[keep]], axis=1)
        # starts: clear of obstacles and as far inside the edge as the waypoints
        clearance = ndimage.distance_transform_edt(free) * float(hf.xs[1] - hf.xs[0])
        start = clearance[jj, ii] >= START_CLEARANCE
        start &= np.maximum(np.abs(xs), np.abs(ys)) < 0.5 * self.size_m - WAYPOINT_MARGIN
        self._starts = np.stack([xs[start], ys[start]], axis=1) if start.any() else self._free
        self._stack.clear()

    def _sample_imu(self) -> None:
        if self.robot is not None:
            self._window.append(self.imu.observe(self.robot))

    def _ground_z(self, x: float, y: float) -> float:
        assert self.terrain is not None
        return float(self.terrain.heightfield.height_at(x, y)) + 0.02

    def _sample_start_goal(
        self, rng: np.random.Generator
    ) -> tuple[tuple[float, float, float], tuple[float, float]]:
        x, y = self._starts[rng.integers(len(self._starts))]
        yaw = float(rng.uniform(-math.pi, math.pi))
        self.imu.reset()
        self._window = []
        return (float(x), float(y), yaw), self._sample_goal(rng, float(x), float(y))

    def _sample_goal(self, rng: np.random.Generator, x: float, y: float) -> tuple[float, float]:
        """The next waypoint: a distance ~ N(mean, std) (at least 2 m) in a uniform direction,
        at least :data:`WAYPOINT_MARGIN` inside the edge and not on an obstacle; the nearest
        such free cell to the last point drawn after 100 draws."""
        assert self.terrain is not None
        mean, std = self.waypoint_distance
        inner = 0.5 * self.size_m - WAYPOINT_MARGIN
        for _ in range(100):
            d = max(2.0, float(rng.normal(mean, std)))
            a = float(rng.uniform(-math.pi, math.pi))
            gx, gy = x + d * math.cos(a), y + d * math.sin(a)
            if max(abs(gx), abs(gy)) < inner and self.terrain.class_at(gx, gy) != 3:
                return gx, gy
        free = self._free[np.abs(self._free).max(axis=1) < inner]
        k = int(np.argmin(np.hypot(*(free - (gx, gy)).T)))
        return float(free[k, 0]), float(free[k, 1])

    # -- sensing and judging ------------------------------------------------------------------

    def _clearance(self, state: RobotState) -> float:
        return math.inf  # collisions are the bump sensor's, judged in _outcome

    def _observe(self, state: RobotState) -> dict[str, np.ndarray]:
        assert self.robot is not None
        image = self.camera.observe(self.robot)
        self._stack.append(image)
        while len(self._stack) < self.frames:
            self._stack.appendleft(image)
        return {"image": np.stack(self._stack), "goal": self.goal_vector(state)}

    def goal_vector(self, state: RobotState) -> np.ndarray:
        """The waypoint in the body frame over ``goal_range``, its length clipped to 1."""
        dx, dy = self._goal[0] - state.x, self._goal[1] - state.y
        c, s = math.cos(state.yaw), math.sin(state.yaw)
        v = np.array([c * dx + s * dy, -s * dx + c * dy]) / self.goal_range
        n = float(np.hypot(*v))
        return (v / max(n, 1.0)).astype(np.float32)

    def _outcome(
        self, state: RobotState, action: Any, command: np.ndarray
    ) -> tuple[dict[str, float], bool, dict[str, Any]]:
        robot, terrain = self.robot, self.terrain
        assert robot is not None and terrain is not None
        window, self._window = self._window[-WINDOW:], []
        rms = rms_acceleration(np.array(window)) if len(window) >= 2 else 0.0
        bumped = self.bump.bumped(robot)
        stalled = self._is_stuck(state)
        label = self.labeler.label(rms, bumped or stalled)
        distance = self._goal_distance(state)
        reached = distance < self.task.goal_radius
        flipped = robot.is_flipped(state=state)
        edge = 0.5 * self.size_m - 1.5
        off = max(abs(state.x), abs(state.y)) > edge
        if reached:
            self._goals_reached += 1
            self.goal = self._sample_goal(self.np_random, state.x, state.y)
            distance = self._goal_distance(state)
        self._distance = distance
        terms = {"terrain": -float(label), "waypoint": 1.0 if reached else 0.0}
        info = {
            "is_success": bool(reached),
            "collision": bool(bumped),
            "flipped": bool(flipped),
            "stuck": bool(stalled),
            "off_terrain": bool(off),
            "distance": float(distance),
            "goals_reached": self._goals_reached,
            "label": int(label),
            "true_class": int(terrain.class_at(state.x, state.y)),
            "rms": float(rms),
            "x": float(state.x),
            "y": float(state.y),
            "yaw": float(state.yaw),
        }
        return terms, bool(bumped or stalled or flipped or off), info

    def _render_frame(self) -> np.ndarray:
        return self.world.rgb_top_down(extent=self.size_m)
