"""Júnior et al., TD3 on a skid-steering Husky in three environments: the reward and the worlds.

``roughnav/SkidSteerNav-v0`` is :class:`~roughnav.envs.flat.FlatNavEnv` with the paper's parts
(Sec. III; Cimurs et al.'s public code where the paper is silent, marked "Cimurs"):

* **Robot** (``robot``): ``"husky"`` — the Clearpath Husky under PyBullet wheel–ground contact
  (:class:`~roughnav.sim.robots.Husky`, skid-steer: the wheels slip whenever it turns);
  ``"icr"`` — a kinematic skid-steer moved by the ICR model of Mandow et al. (eqs. 2–5,
  :class:`~roughnav.sim.robots.KinematicSkidSteer`) with ``icr_model``'s χ, e and y_ICRv;
  ``"diffdrive"`` — the same body moved by the ideal differential drive (eq. 1: χ = 1, e = 0).
  v_max 1 m/s, ω_max 1 rad/s (Cimurs).
* **Action** (eqs. 7, 10): two numbers in [−1, 1]; v = v_max a1 (reverse allowed, as eq. 7
  reads), ω = ω_max a2. Control period 0.1 s (Cimurs' ``TIME_DELTA``).
* **State** (Sec. III-B, 24-D): a 360° scan of :data:`SCAN_BEAMS` beams reduced to 20 sectors
  (minimum per sector, sector 0 starting straight behind, counter-clockwise) divided by the
  10 m range; goal distance / 10 m clipped to 1; goal bearing / π; the previous action.
* **Reward** (eq. 11): +100 within 0.5 m of the goal, −100 within 0.7 m of an obstacle,
  otherwise 1/d + cos θ + v − |ω| (:class:`Td3Reward`).
* **Goals** (Sec. III-E, "Gaussian around the start, radius growing across episodes"): a
  goal is the start plus an isotropic Gaussian offset whose σ grows linearly from
  ``goal_sigma[0]`` to ``goal_sigma[1]`` over ``curriculum_episodes`` episodes, redrawn until
  it is free and at least :data:`MIN_GOAL_DISTANCE` away (:class:`GoalCurriculum`).
* **Worlds** (Sec. III-C, Figs. 3–5): ``A`` 24 × 28 m sparse, ``B`` 20 × 20 m denser, ``C``
  14 × 14 m with partition walls whose gaps are the narrow passages; solid boxes and
  cylinders only (no hollow or thin objects). The figures give no coordinates, so each is
  one fixed layout drawn from the stated ingredients (:data:`WORLD_SPECS`).
* **Episodes**: 500 steps (a time-out truncates, it is not terminal: Cimurs), end on the goal
  or a collision.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium.utils import EzPickle

from roughnav.envs.base import GoalTask, PhysicsSpec
from roughnav.envs.flat import FlatNavEnv
from roughnav.envs.rewards import StepContext
from roughnav.sim.arenas import ArenaSpec, generate_layout
from roughnav.sim.robots import Husky, IcrKinematicModel, KinematicSkidSteer, RobotState
from roughnav.sim.sensors import Lidar2D, sector_min

V_MAX, OMEGA_MAX = 1.0, 1.0
"""Velocity limits (m/s, rad/s): Cimurs' code (the paper states none)."""
CONTROL_DT = 0.1
"""Control period (s): Cimurs' ``TIME_DELTA``."""
GOAL_RADIUS = 0.5
"""The goal is reached within 0.5 m (Sec. III-D)."""
COLLISION_DISTANCE = 0.7
"""A collision is an obstacle within 0.7 m of the robot's centre, where the lidar sits
(Sec. III-D)."""
MAX_RANGE = 10.0
"""Lidar range and normalisation (m): Cimurs clips the Velodyne scan at 10 m."""
SCAN_BEAMS = 120
"""Beams of the simulated 360° scan before the reduction to 20 sectors (3° apart)."""
N_SECTORS = 20
"""Lidar readings in the state (Sec. III-B)."""
LIDAR_HEIGHT = 0.45
"""Mounting height of the scan plane (m): a VLP-16 on the Husky's top plate."""
EPISODE_STEPS = 500
"""Steps per episode (Cimurs' ``max_ep``)."""
MIN_GOAL_DISTANCE = 1.0
"""Goals closer than this to the start are redrawn (m)."""
FREE_CLEARANCE = 1.0
"""Starts and goals keep this distance from obstacles (m): the collision distance + 0.3 m."""
ROBOTS = ("husky", "icr", "diffdrive")
GOAL_SIGMA = (1.5, 3.5)
"""Default σ of the goal Gaussian at the first and after the last curriculum episode (m);
the test goals use the second."""

WORLD_SPECS: dict[str, ArenaSpec] = {
    "A": ArenaSpec(
        size_x=24.0, size_y=28.0, n_obstacles=12, shapes=("box", "cylinder"),
        size_range=(0.8, 2.0), height=1.0, min_clearance=2.5, wall_height=1.0,
    ),
    "B": ArenaSpec(
        size_x=20.0, size_y=20.0, n_obstacles=12, shapes=("box", "cylinder"),
        size_range=(0.8, 2.0), height=1.0, min_clearance=2.0, wall_height=1.0,
    ),
    "C": ArenaSpec(
        size_x=14.0, size_y=14.0, n_obstacles=5, shapes=("box", "cylinder"),
        size_range=(0.8, 1.5), height=1.0, min_clearance=1.5, n_passages=2,
        passage_width=2.2, wall_height=1.0,
    ),
}  # fmt: skip
"""The three environments (Sec. III-C): size as stated; obstacle count, size and spacing our
reading of "sparse", "denser" and "narrow passages" (Figs. 3–5 give no coordinates). In C two
partition walls cross the arena, each with one 2.2 m gap: 0.8 m wider than the 1.4 m a
Husky needs between its two 0.7 m collision distances."""
WORLD_LAYOUT_SEEDS = {"A": 41, "B": 44, "C": 43}
"""Each environment is one fixed layout; these seeds draw them."""


@dataclass(frozen=True)
class Td3Reward:
    """Eq. 11: r = +100 if the goal is reached; −100 on a collision; else 1/d + cos θ + v − |ω|.

    d is the goal distance after the step (m), θ the heading error (rad), v and ω the commanded
    velocities (m/s, rad/s). Terms ``goal``, ``collision``, ``distance`` (1/d), ``heading``
    (cos θ), ``speed`` (v) and ``turn`` (−|ω|); a goal reached in a colliding step counts as
    the goal, as in Cimurs' ``get_reward`` (target first).
    """

    goal: float = 100.0
    collision: float = -100.0

    def __call__(self, ctx: StepContext) -> dict[str, float]:
        terms = {"goal": 0.0, "collision": 0.0, "distance": 0.0, "heading": 0.0, "speed": 0.0,
                 "turn": 0.0}  # fmt: skip
        if ctx.reached:
            terms["goal"] = self.goal
        elif ctx.collided or ctx.flipped:
            terms["collision"] = self.collision
        else:
            terms["distance"] = 1.0 / max(ctx.distance, 1e-6)
            terms["heading"] = math.cos(ctx.heading_error)
            terms["speed"] = ctx.v
            terms["turn"] = -abs(ctx.omega)
        return terms


def lingering_value(gamma: float, distance: float = GOAL_RADIUS) -> float:
    """Discounted return of standing still facing the goal at ``distance`` forever under
    eq. 11: (1/d + cos 0 + 0 − 0) / (1 − γ). Arriving is worth +100 once, so a policy that
    stops short of the goal out-earns one that arrives whenever this exceeds 100."""
    return (1.0 / distance + 1.0) / (1.0 - gamma)


def break_even_gamma(distance: float = GOAL_RADIUS, arrival: float = 100.0) -> float:
    """The γ at which standing at ``distance`` facing the goal is worth exactly arriving:
    (1/d + 1) / (1 − γ) = ``arrival``; above it eq. 11 pays more for stopping short."""
    return 1.0 - (1.0 / distance + 1.0) / arrival


@dataclass(frozen=True)
class GoalCurriculum:
    """Goals at the start plus N(0, σ² I), σ growing linearly over episodes (Sec. III-E).

    Attributes:
        sigma_start, sigma_end: σ of the first and of every episode from ``episodes`` on (m).
        episodes: episodes over which σ grows (0: σ_end from the first episode on).
    """

    sigma_start: float = GOAL_SIGMA[0]
    sigma_end: float = GOAL_SIGMA[1]
    episodes: int = 0

    def __post_init__(self) -> None:
        if not 0.0 < self.sigma_start <= self.sigma_end:
            raise ValueError(
                f"need 0 < sigma_start <= sigma_end, got {self.sigma_start}, {self.sigma_end}"
            )
        if self.episodes < 0:
            raise ValueError(f"episodes must be >= 0, got {self.episodes!r}")

    def sigma(self, episode: int) -> float:
        """σ in episode ``episode`` (0-based)."""
        if self.episodes <= 0:
            return self.sigma_end
        frac = min(episode / self.episodes, 1.0)
        return self.sigma_start + frac * (self.sigma_end - self.sigma_start)


def make_robot(
    world: Any, robot: str, icr_model: IcrKinematicModel | None = None
) -> Husky | KinematicSkidSteer:
    """The robot named ``robot`` (one of :data:`ROBOTS`) at the paper's speed limits."""
    if robot == "husky":
        return Husky(world, v_max=V_MAX, omega_max=OMEGA_MAX)
    if robot == "icr":
        model = icr_model or IcrKinematicModel(track_width=Husky.TRACK_WIDTH, chi=1 / 1.875)
        # the Husky's controller widens the track by 1 / chi, i.e. it inverts the model
        return KinematicSkidSteer(
            world, model=model, v_max=V_MAX, omega_max=OMEGA_MAX, compensate_slip=True
        )
    if robot == "diffdrive":
        return KinematicSkidSteer(
            world,
            model=IcrKinematicModel(track_width=Husky.TRACK_WIDTH),
            v_max=V_MAX,
            omega_max=OMEGA_MAX,
        )
    raise ValueError(f"robot: unknown {robot!r}; allowed: {', '.join(ROBOTS)}")


class SkidSteerNavEnv(FlatNavEnv):
    """``FlatNavEnv`` with the parts of Júnior et al.'s paper (``roughnav/SkidSteerNav-v0``).

    ## Description
    A Husky-sized skid-steer robot drives to goals drawn around its start in one of three
    fixed worlds (Sec. III-C): ``"A"`` 24 x 28 m sparse, ``"B"`` 20 x 20 m denser, ``"C"``
    14 x 14 m with two partition walls whose 2.2 m gaps are the narrow passages. ``robot``
    picks how it moves: ``"husky"`` (the Clearpath Husky under PyBullet wheel-ground contact,
    slipping whenever it turns), ``"icr"`` (kinematic, the ICR model of Mandow et al.,
    eqs. 2-5, with ``icr_model``'s parameters, commands inverted through the model) or
    ``"diffdrive"`` (kinematic, the ideal differential drive of eq. 1). It sees a 360 degree
    scan reduced to 20 sectors, the goal in polar coordinates and its previous action
    (Sec. III-B). One action per 0.1 s (Cimurs' ``TIME_DELTA``).

    ## Action Space
    ``Box(-1, 1, (2,), float32)``, clipped to [-1, 1] and mapped affinely onto the robot's
    command range (:class:`~roughnav.envs.actions.ContinuousAffine`), eqs. 7 and 10; reverse
    is allowed, as eq. 7 reads:

    | Index | Action | Unit | Range |
    |---|---|---|---|
    | 0 | commanded forward speed v = v_max a0 (v_max 1 m/s, Cimurs) | m/s | [-1, 1] |
    | 1 | commanded yaw rate omega = omega_max a1 (counter-clockwise positive) | rad/s | [-1, 1] |

    ## Observation Space
    ``Box((24,), float32)``. A :data:`SCAN_BEAMS`-beam scan (beam i at -180 + 3 i degrees in
    the robot frame, counter-clockwise from straight ahead, 0.45 m high, ranges clipped to
    [0.12, 10] m) is reduced to 20 sectors of six beams, each the minimum of its beams
    (:func:`~roughnav.sim.sensors.sector_min`), divided by the 10 m range. The space's bounds
    are [0, 1] for the sectors and the distance, [-1, 1] for the rest.

    | Index | Observation | Unit | Range |
    |---|---|---|---|
    | 0 | sector 0 minimum, beams at -180° .. -165° | m / 10 m | [0.012, 1] |
    | 1 | sector 1 minimum, beams at -162° .. -147° | m / 10 m | [0.012, 1] |
    | 2 | sector 2 minimum, beams at -144° .. -129° | m / 10 m | [0.012, 1] |
    | 3 | sector 3 minimum, beams at -126° .. -111° | m / 10 m | [0.012, 1] |
    | 4 | sector 4 minimum, beams at -108° .. -93° | m / 10 m | [0.012, 1] |
    | 5 | sector 5 minimum, beams at -90° .. -75° | m / 10 m | [0.012, 1] |
    | 6 | sector 6 minimum, beams at -72° .. -57° | m / 10 m | [0.012, 1] |
    | 7 | sector 7 minimum, beams at -54° .. -39° | m / 10 m | [0.012, 1] |
    | 8 | sector 8 minimum, beams at -36° .. -21° | m / 10 m | [0.012, 1] |
    | 9 | sector 9 minimum, beams at -18° .. -3° | m / 10 m | [0.012, 1] |
    | 10 | sector 10 minimum, beams at 0° .. +15° | m / 10 m | [0.012, 1] |
    | 11 | sector 11 minimum, beams at +18° .. +33° | m / 10 m | [0.012, 1] |
    | 12 | sector 12 minimum, beams at +36° .. +51° | m / 10 m | [0.012, 1] |
    | 13 | sector 13 minimum, beams at +54° .. +69° | m / 10 m | [0.012, 1] |
    | 14 | sector 14 minimum, beams at +72° .. +87° | m / 10 m | [0.012, 1] |
    | 15 | sector 15 minimum, beams at +90° .. +105° | m / 10 m | [0.012, 1] |
    | 16 | sector 16 minimum, beams at +108° .. +123° | m / 10 m | [0.012, 1] |
    | 17 | sector 17 minimum, beams at +126° .. +141° | m / 10 m | [0.012, 1] |
    | 18 | sector 18 minimum, beams at +144° .. +159° | m / 10 m | [0.012, 1] |
    | 19 | sector 19 minimum, beams at +162° .. +177° | m / 10 m | [0.012, 1] |
    | 20 | goal distance / 10 m, clipped | m / 10 m | [0, 1] |
    | 21 | goal bearing in the robot frame (left positive) / pi | rad / pi | (-1, 1] |
    | 22 | previous action a0 (0 after a reset) | 1 | [-1, 1] |
    | 23 | previous action a1 (0 after a reset) | 1 | [-1, 1] |

    ## Rewards
    :class:`Td3Reward`, eq. 11: r = +100 if the goal is reached; -100 on a collision; else
    1/d + cos theta + v - abs(omega), d the goal distance after the step (m), theta the
    heading error (rad), v and omega the commanded velocities. Terms in ``info``:
    ``reward_goal``, ``reward_collision`` (also on a flip), ``reward_distance`` (1/d),
    ``reward_heading`` (cos theta), ``reward_speed`` (v), ``reward_turn`` (-abs(omega)); a
    goal reached in a colliding step counts as the goal (Cimurs' ``get_reward``).

    ## Starting State
    The world's fixed layout (:data:`WORLD_SPECS`, drawn with :data:`WORLD_LAYOUT_SEEDS`). The
    start is a uniformly drawn point at least 1 m (:data:`FREE_CLEARANCE`) from every
    obstacle and wall, the heading uniform in [-pi, pi), the robot at rest; the goal is the
    start plus an isotropic Gaussian offset of sigma (:class:`GoalCurriculum`, Sec. III-E:
    growing linearly from ``goal_sigma[0]`` to ``goal_sigma[1]`` over
    ``curriculum_episodes`` episodes, counted by this env's resets), redrawn until it is as
    free and at least 1 m away (after 2000 draws: any free point). The previous action is 0.

    ## Episode End
    Terminated when the robot's centre comes within 0.5 m of the goal (``is_success``,
    Sec. III-D), within 0.7 m of an obstacle or wall (``collision``, the distance from the
    lidar at the centre, Sec. III-D), or when the body tilts more than 75 degrees
    (``flipped``, the Husky only). Truncated after 500 steps (Cimurs' ``max_ep``: a time-out
    is not terminal). ``info`` adds ``clearance`` (m from the robot's centre to the nearest
    obstacle) and ``goal_sigma`` (sigma of this episode's goal draw; also in the reset's
    ``info``), beside ``stuck`` (always False), ``distance`` (m) and ``goals_reached``.

    ## Arguments
    * ``world``: ``"A"``, ``"B"`` or ``"C"`` (default and registration: ``"B"``).
    * ``robot``: one of :data:`ROBOTS` (default ``"husky"``).
    * ``goal_sigma``: (sigma_start, sigma_end) of the goal curriculum (m, default (1.5, 3.5)).
    * ``curriculum_episodes``: episodes over which sigma grows; 0 (the default) draws every
      goal at sigma_end (the test distribution).
    * ``icr_model``: the ICR parameters of ``robot="icr"`` (default chi = 1 / 1.875 on the
      Husky's track).
    * ``physics_hz``: physics rate of the Husky (Hz, default 120; round(physics_hz * 0.1)
      substeps per action); the kinematic robots take one step per action.
    * ``render_mode``: ``"rgb_array"`` or ``"human"``.
    """

    def __init__(
        self,
        *,
        world: str = "B",
        robot: str = "husky",
        goal_sigma: tuple[float, float] = GOAL_SIGMA,
        curriculum_episodes: int = 0,
        icr_model: IcrKinematicModel | None = None,
        physics_hz: float = 120.0,
        render_mode: str | None = None,
    ) -> None:
        if world not in WORLD_SPECS:
            raise ValueError(f"world: unknown {world!r}; allowed: {', '.join(WORLD_SPECS)}")
        if robot not in ROBOTS:
            raise ValueError(f"robot: unknown {robot!r}; allowed: {', '.join(ROBOTS)}")
        substeps = round(physics_hz * CONTROL_DT)
        if robot == "husky" and substeps < 1:
            raise ValueError(f"physics_hz must be >= {1 / CONTROL_DT:g}, got {physics_hz!r}")
        self.curriculum = GoalCurriculum(goal_sigma[0], goal_sigma[1], curriculum_episodes)
        physics = (
            PhysicsSpec(physics_hz=physics_hz, substeps=substeps, solver_iterations=10)
            if robot == "husky"
            else PhysicsSpec(physics_hz=1.0 / CONTROL_DT, substeps=1)
        )
        super().__init__(
            arena=WORLD_SPECS[world],
            layout_seed=WORLD_LAYOUT_SEEDS[world],
            robot=functools.partial(make_robot, robot=robot, icr_model=icr_model),
            lidar=functools.partial(
                Lidar2D, n_beams=SCAN_BEAMS, max_range=MAX_RANGE, height=LIDAR_HEIGHT
            ),
            task=GoalTask(
                goal_radius=GOAL_RADIUS,
                min_goal_distance=MIN_GOAL_DISTANCE,
                collision_margin=COLLISION_DISTANCE,
                reward=Td3Reward(),
            ),
            physics=physics,
            start_clearance=0.0,
            distance_scale=MAX_RANGE,
            render_mode=render_mode,
        )
        EzPickle.__init__(
            self,
            world=world,
            robot=robot,
            goal_sigma=goal_sigma,
            curriculum_episodes=curriculum_episodes,
            icr_model=icr_model,
            physics_hz=physics_hz,
            render_mode=render_mode,
        )
        self.world_name = world
        self.robot_name = robot
        low = np.concatenate([np.zeros(N_SECTORS), [0.0, -1.0, -1.0, -1.0]]).astype(np.float32)
        self.observation_space = gym.spaces.Box(low, np.ones(N_SECTORS + 4, np.float32))
        self._sectors = np.full(N_SECTORS, MAX_RANGE, dtype=np.float32)
        self.episode = -1
        self._sigma = self.curriculum.sigma(0)

    # -- the paper's parts ------------------------------------------------------------------

    def _sample_start_goal(
        self, rng: np.random.Generator
    ) -> tuple[tuple[float, float, float], tuple[float, float]]:
        assert self.arena is not None
        self.episode += 1
        self._sigma = self.curriculum.sigma(self.episode)
        start = self.arena.sample_free(rng, FREE_CLEARANCE)
        goal = self._sample_goal(rng, *start)
        return (start[0], start[1], float(rng.uniform(-math.pi, math.pi))), goal

    def _sample_goal(self, rng: np.random.Generator, x: float, y: float) -> tuple[float, float]:
        assert self.arena is not None
        for _ in range(2000):
            gx, gy = rng.normal((x, y), self._sigma)
            if math.hypot(gx - x, gy - y) >= MIN_GOAL_DISTANCE and self.arena.is_free(
                float(gx), float(gy), FREE_CLEARANCE
            ):
                return float(gx), float(gy)
        return self.arena.sample_free(rng, FREE_CLEARANCE)

    def _clearance(self, state: RobotState) -> float:
        """Distance from the robot's centre (the lidar) to the nearest obstacle (m); the last
        one computed is kept for ``step``'s info."""
        assert self.arena is not None
        self._last_clearance = float(self.arena.distance(state.x, state.y))
        return self._last_clearance

    def _min_range(self) -> float:
        return float(self._ranges.min())

    def _observe(self, state: RobotState) -> np.ndarray:
        assert self.robot is not None
        self._ranges = self.lidar.observe(self.robot)
        self._sectors = sector_min(self._ranges, N_SECTORS)
        distance, bearing = self.goal_polar(state)
        obs = np.empty(N_SECTORS + 4, dtype=np.float32)
        obs[:N_SECTORS] = self._sectors / MAX_RANGE
        obs[N_SECTORS] = min(distance / MAX_RANGE, 1.0)
        obs[N_SECTORS + 1] = bearing / math.pi
        obs[N_SECTORS + 2 :] = self._last_action
        return obs

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        obs, info = super().reset(seed=seed, options=options)
        info["goal_sigma"] = self._sigma
        return obs, info

    def _outcome(
        self, state: RobotState, action: Any, command: np.ndarray
    ) -> tuple[dict[str, float], bool, dict[str, Any]]:
        terms, terminated, info = super()._outcome(state, action, command)
        info["clearance"] = self._last_clearance  # computed once, by the step itself
        info["goal_sigma"] = self._sigma
        return terms, terminated, info


@dataclass(frozen=True)
class WorldInfo:
    """Size and contents of one environment, for the notebook's layout table."""

    world: str
    size: tuple[float, float]
    obstacles: int
    partitions: int
    free_share: float
    extra: dict[str, Any] = field(default_factory=dict)


def world_info(world: str, resolution: float = 0.1) -> WorldInfo:
    """The layout of ``world``: its size, obstacle count and the share of the floor where the
    robot's centre may be (≥ 0.7 m from every obstacle and wall)."""
    spec = WORLD_SPECS[world]
    layout = generate_layout(spec, np.random.default_rng(WORLD_LAYOUT_SEEDS[world]))
    xs = np.arange(-0.5 * spec.size_x, 0.5 * spec.size_x, resolution) + 0.5 * resolution
    ys = np.arange(-0.5 * spec.size_y, 0.5 * spec.size_y, resolution) + 0.5 * resolution
    gx, gy = np.meshgrid(xs, ys)
    free = np.asarray(layout.distance(gx.ravel(), gy.ravel())) >= COLLISION_DISTANCE
    partitions = 2 * spec.n_passages  # each partition is two wall pieces around its gap
    return WorldInfo(
        world,
        (spec.size_x, spec.size_y),
        len(layout.obstacles) - partitions,
        spec.n_passages,
        float(free.mean()),
    )
