"""Lee & Yusuf's target-object search (DQN vs Double DQN): world, detection logic, reward.

``roughnav/ObjectSearch-v0`` is :class:`ObjectSearchEnv`: a TurtleBot-like robot at a fixed
0.15 m/s with five yaw rates (Table 1) in a 6 x 6 m arena with static and moving obstacles
(Sec. 4), a 24-beam laser, and an RGB-D camera whose object detector finds a small red
cylinder (the paper's Coke can). The agent sees the 29-D state of eq. 7; the goal it steers to
is the *assumed* goal of Sec. 3.4 (1), kept by :class:`GoalTracker`; the reward is
:class:`SearchReward` (eqs. 10-13 plus the arrival, detection and collision terms).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from typing import Any, ClassVar, SupportsFloat

import gymnasium as gym
import numpy as np
from gymnasium.utils import EzPickle

from roughnav.envs.actions import DiscreteTable
from roughnav.envs.base import GoalTask, PhysicsSpec
from roughnav.envs.flat import FlatNavEnv
from roughnav.sim.arenas import Arena, Layout, MovingObstacle, Obstacle
from roughnav.sim.robots import DiffDrive, RobotState
from roughnav.sim.sensors import Detection, GeometricDetector, Lidar2D, ObjectDetector, wrap_angle

ARENA_SIZE = 6.0
"""Side of the square arena (m), Sec. 4 ("6 m x 6 m")."""
LINEAR_SPEED = 0.15
"""Fixed forward speed (m/s), Sec. 3.4 (2)."""
YAW_RATES = (1.5, 0.75, 0.0, -0.75, -1.5)
"""Yaw rate (rad/s) of actions 0-4, Table 1. Fig. 3 calls action 0 "left"; Table 1 writes its
rate as -1.5 in a clockwise-positive convention. Here yaw is counter-clockwise positive (ROS),
so action 0 turns left at +1.5 rad/s — the convention under which eq. 10 rewards action 0
for a goal on the left."""
CONTROL_DT = 0.36
"""Control period (s). Unstated; the paper's 150,000 steps took about 15 h in Gazebo at real
time (Sec. 4), i.e. 0.36 s per step."""
EPISODE_STEPS = 100
"""Step limit of an episode, Sec. 4."""
N_BEAMS, MAX_RANGE = 24, 3.5
"""24 laser values (eq. 7); 3.5 m is the TurtleBot3 LDS-01's range (unstated in the paper)."""
COLLISION_RANGE = 0.13
"""A laser range below 0.13 m from the robot's centre is a collision (unstated; the ROBOTIS
TurtleBot3 DQN stages whose reward the paper uses)."""
GOAL_RADIUS = 0.2
"""The target is reached within 0.2 m (unstated; ROBOTIS TurtleBot3 DQN stages)."""
NO_GOAL_DISTANCE = 5.0
"""Goal distance in the state before anything is detected (m), Sec. 3.4 (1)."""
CAN_RADIUS, CAN_HEIGHT = 0.033, 0.122
"""The target object: a Coke can, 66 mm across, 122 mm tall, red."""
CAN_RGBA = (0.8, 0.05, 0.05, 1.0)
MOVING_RGBA = (0.2, 0.35, 0.8, 1.0)
"""Moving obstacles are blue here, so that only the can is red for the pixel detector."""
CAMERA_MOUNT = (0.07, 0.0, 0.2)
"""RGB-D camera position (x, y, height) on the robot (m); a TurtleBot3 Waffle's RealSense."""

STEP_LIMITS = ("episode", "target")
"""Where the 100-step limit counts from (:class:`SearchReading`)."""
SPAWNS = ("arena", "box", "near")
"""Where a new can is drawn (:class:`SearchReading`)."""
REWARDS = ("paper", "robotis1", "robotis4")
"""The reward constants (:data:`REWARD_CONSTANTS`)."""
SPAWN_BOX = 2.0
"""Half-side (m) of the ``box`` spawn square around the origin: ROBOTIS stage 4 draws its
goals from 13 fixed spots within +-2 m of the origin (stages 1-3 from a grid within +-1.2 m of
a 4 x 4 m world); our arena is 6 x 6 m like stage 4's."""
NEAR_DISTANCE = 2.0
"""Largest robot-to-can distance (m) of the ``near`` spawn (our choice, for the reading in
which targets are drawn a bounded distance from the robot)."""
TARGET_CAP = 1000
"""Steps after which an episode is cut under the ``target`` step limit, where a robot that
keeps reaching cans would never stop (ours; the paper states no such cap)."""
NEAR_OBSTACLE_RANGE = 0.5
"""ROBOTIS stage 4 pays its near-obstacle term while the nearest laser range is under 0.5 m."""


@dataclass(frozen=True)
class RewardConstants:
    """The constant terms of a search reward: collision, arrival, and a near-obstacle term
    paid every step the nearest obstacle is within :data:`NEAR_OBSTACLE_RANGE`."""

    collision: float
    goal: float
    near_obstacle: float = 0.0


REWARD_CONSTANTS = {
    "paper": RewardConstants(-100.0, 100.0),
    "robotis1": RewardConstants(-200.0, 200.0),
    "robotis4": RewardConstants(-500.0, 1000.0, -5.0),
}
"""``paper``: Sec. 3.4 (3), +-100; ``robotis1`` / ``robotis4``: the ROBOTIS TurtleBot3 DQN
stage 1 and stage 4 environments (collision -200 / goal +200; -500 / +1000 and -5 near an
obstacle). The paper's +500 detection reward and its heading term are kept in all three."""


@dataclass(frozen=True)
class SearchReading:
    """One reading of what Lee & Yusuf leave open about an episode (issue #18).

    The defaults are the registered env's reading (the paper's sentences read literally as
    "100 steps from the episode start" and "a random location").

    Attributes:
        step_limit: ``"episode"``: the 100-step limit counts from the episode start (Sec. 4's
            "within 100 time-step limits" read per episode; ROBOTIS counts its 500 steps so);
            ``"target"``: it counts from the last can reached, so an episode ends only on a
            collision or when a can is not reached within 100 steps (Sec. 4: after a target
            the robot "continues from the last state"), cut after :data:`TARGET_CAP` steps.
        spawn: ``"arena"``: a new can anywhere free in the 6 x 6 m arena, at least 1 m from
            the robot (Sec. 4 "random location"); ``"box"``: the same within
            :data:`SPAWN_BOX` of the origin (ROBOTIS); ``"near"``: the same within
            :data:`NEAR_DISTANCE` of the robot.
        keep_target: the can stays where it was across a reset, a new one only when reached
            (ROBOTIS keeps its goal across the collision reset); else each episode draws one.
        control_dt: seconds per step: 0.36 (the paper's 15 h for 150,000 steps) or 0.2 (the
            5 Hz of the LDS-01 laser on which ROBOTIS steps).
        reward: the constants of :data:`REWARD_CONSTANTS`.
    """

    step_limit: str = "episode"
    spawn: str = "arena"
    keep_target: bool = False
    control_dt: float = 0.36
    reward: str = "paper"

    def __post_init__(self) -> None:
        for name, allowed in (("step_limit", STEP_LIMITS), ("spawn", SPAWNS), ("reward", REWARDS)):
            if getattr(self, name) not in allowed:
                raise ValueError(
                    f"{name}: unknown {getattr(self, name)!r}; allowed: {', '.join(allowed)}"
                )
        if not 0.0 < self.control_dt <= 1.0:
            raise ValueError(f"control_dt: {self.control_dt} s is outside (0, 1]")

    @property
    def max_episode_steps(self) -> int:
        """The time limit the env is made with: 100, or :data:`TARGET_CAP` under ``target``."""
        return EPISODE_STEPS if self.step_limit == "episode" else TARGET_CAP


def search_layout() -> Layout:
    """The 6 x 6 m arena: four static obstacles and two moving ones, the start (0, 0) free.

    The paper shows its world only in Fig. 7; this one keeps its ingredients (static and
    moving obstacles around a start at the origin), not its exact geometry.
    """
    static = (
        Obstacle.box(1.5, 1.5, (0.6, 0.6, 0.5)),
        Obstacle.box(-1.5, -1.5, (0.6, 0.6, 0.5)),
        Obstacle.cylinder(-1.5, 1.4, radius=0.25, height=0.5),
        Obstacle.box(1.6, -1.3, (0.4, 1.0, 0.5), yaw=0.3),
    )
    moving = (
        MovingObstacle(
            Obstacle.cylinder(0.0, 0.0, radius=0.15, height=0.5),
            waypoints=((-2.4, 0.75), (2.4, 0.75)),
            speed=0.1,
        ),
        MovingObstacle(
            Obstacle.cylinder(0.0, 0.0, radius=0.15, height=0.5),
            waypoints=((-0.75, -2.4), (-0.75, 2.4)),
            speed=0.1,
        ),
    )
    return Layout(ARENA_SIZE, ARENA_SIZE, obstacles=static, moving=moving)


def nearest_kind(arena: Arena, x: float, y: float) -> str:
    """What is nearest to the point (x, y) in ``arena``: ``wall`` (the arena edge), ``static``
    or ``moving`` (a moving obstacle where it is now); the wall, then the static, on a tie."""
    layout = arena.layout
    hx, hy = 0.5 * layout.size_x, 0.5 * layout.size_y
    edge = min(x + hx, hx - x, y + hy, hy - y)
    fixed = float(layout.distance(float(x), float(y)))
    if float(arena.distance(float(x), float(y))) < fixed:
        return "moving"
    return "static" if fixed < edge else "wall"


def heading_reward(action: int, heading_error: float) -> float:
    """R_theta of eqs. 10-11, in the ROBOTIS TurtleBot3 form the paper adopts.

    theta = pi/2 + a pi/8 + phi - pi/4 with phi the goal's bearing in the robot frame
    (counter-clockwise positive) and R_theta = 5 (1 - 4 |0.5 - frac(0.25 + theta / 2 pi)|):
    +5 for the action that turns the robot onto the goal (a = 2 when it is straight ahead,
    a = 0 when it is 45 degrees to the left), 0 a quarter turn off, -5 facing away.
    """
    theta = 0.5 * math.pi + action * math.pi / 8.0 + heading_error - 0.25 * math.pi
    x = 0.25 + theta / (2.0 * math.pi)
    return 5.0 * (1.0 - 4.0 * abs(0.5 - (x - math.floor(x))))


def distance_factor(distance: float, start_distance: float) -> float:
    """R_d of eq. 12: 2^(D_c / D_g), D_c the current and D_g the initial goal distance.

    As in the ROBOTIS code the paper adopts, it is 2 at the start and grows with distance, so
    it weighs the heading term more while the goal is far.
    """
    return 2.0 ** (distance / max(start_distance, 1e-6))


@dataclass(frozen=True)
class SearchReward:
    """The reward of Sec. 3.4 (3), terms ``collision``, ``goal``, ``detection``, ``heading``.

    -100 on a collision (which ends the episode; no other term that step); +100 on reaching
    the target; +500 on the first step with the target detected (confidence >= 0.70) and
    assumed as the goal — once per target, not again after a discarded goal; otherwise, while
    a goal is assumed, R = R_d R_theta (eq. 13); 0 while searching. ``near_obstacle`` (0 in the
    paper, -5 in ROBOTIS stage 4) is added on every step that is not a collision with the
    nearest obstacle within :data:`NEAR_OBSTACLE_RANGE` (term ``near_obstacle``).
    """

    collision: float = -100.0
    goal: float = 100.0
    detection: float = 500.0
    near_obstacle: float = 0.0

    @classmethod
    def of(cls, name: str) -> SearchReward:
        """The reward with the constants ``name`` of :data:`REWARD_CONSTANTS`."""
        c = REWARD_CONSTANTS[name]
        return cls(collision=c.collision, goal=c.goal, near_obstacle=c.near_obstacle)

    def __call__(
        self,
        *,
        action: int,
        collided: bool,
        reached: bool,
        first_detection: bool,
        assumed: bool,
        heading_error: float,
        distance: float,
        start_distance: float,
        near: bool = False,
    ) -> dict[str, float]:
        terms = {"collision": 0.0, "goal": 0.0, "detection": 0.0, "heading": 0.0,
                 "near_obstacle": 0.0}  # fmt: skip
        if collided:
            terms["collision"] = self.collision
            return terms
        if reached:
            terms["goal"] = self.goal
        if first_detection:
            terms["detection"] = self.detection
        elif assumed and not reached:
            terms["heading"] = distance_factor(distance, start_distance) * heading_reward(
                action, heading_error
            )
        if near:
            terms["near_obstacle"] = self.near_obstacle
        return terms


@dataclass
class GoalTracker:
    """The detection logic of Sec. 3.4 (1): an assumed goal, confirmed or discarded.

    A detection with confidence >= ``assume_at`` sets the assumed goal (world x, y); later
    detections at that confidence refine its position. It is confirmed once a detection's
    confidence exceeds ``confirm_above``; an unconfirmed goal is discarded when the robot comes
    within ``confirm_radius`` of it, and the search resumes. A detection inside that radius
    that is not surer than ``confirm_above`` assumes nothing (it would be discarded at once),
    so a goal cannot flicker between assumed and discarded.
    """

    assume_at: float = 0.70
    confirm_above: float = 0.85
    confirm_radius: float = 1.0
    goal: tuple[float, float] | None = None
    start_distance: float = 0.0
    confirmed: bool = False

    def reset(self) -> None:
        self.goal, self.start_distance, self.confirmed = None, 0.0, False

    def update(
        self, confidence: float, position: tuple[float, float] | None, robot_xy: tuple[float, float]
    ) -> str:
        """Take one detection (world position or None); return ``"assumed"``, ``"discarded"``
        or ``""``."""
        seen = position is not None and confidence >= self.assume_at
        if self.goal is None:
            if not seen:
                return ""
            assert position is not None
            confirmed = confidence > self.confirm_above
            if not confirmed and math.dist(robot_xy, position) <= self.confirm_radius:
                return ""  # it would be discarded at once: wait for a surer detection
            self.goal = position
            self.start_distance = math.dist(robot_xy, position)
            self.confirmed = confirmed
            return "assumed"
        if seen:
            assert position is not None
            self.goal = position
            self.confirmed = self.confirmed or confidence > self.confirm_above
        if not self.confirmed and math.dist(robot_xy, self.goal) <= self.confirm_radius:
            self.reset()
            return "discarded"
        return ""


class ObjectSearchEnv(FlatNavEnv):
    """Search a 6 x 6 m arena for a red can, then drive to it (Lee & Yusuf, Processes 2022).

    ## Description
    The robot (``roughnav/ObjectSearch-v0``; a TurtleBot-like kinematic diff drive, radius
    0.105 m) starts at (0, 0) with a random heading; the can stands at a random free spot at
    least 1 m away, in :func:`search_layout` (four static obstacles, two moving ones). Before
    the detector has seen it, the agent knows nothing of where it is; once the detector
    reports it with confidence >= 0.70 it becomes the assumed goal (:class:`GoalTracker`,
    Sec. 3.4 (1)). Reaching the can counts a goal and a new can appears elsewhere; the
    episode goes on.

    ## Action Space
    ``Discrete(5)`` (:class:`~roughnav.envs.actions.DiscreteTable`, Table 1): a yaw rate at
    a fixed 0.15 m/s, held for 0.36 s. Yaw is counter-clockwise positive, so action 0 turns
    left (Fig. 3; Table 1 writes -1.5 in a clockwise-positive convention).

    | Action | v (m/s) | omega (rad/s) |
    |---|---|---|
    | 0 | 0.15 | 1.5 |
    | 1 | 0.15 | 0.75 |
    | 2 | 0.15 | 0 |
    | 3 | 0.15 | -0.75 |
    | 4 | 0.15 | -1.5 |

    ## Observation Space
    ``Box((29,), float32)`` in physical units, the state of eq. 7. Beam angles are in the
    robot frame, counter-clockwise from straight ahead; ranges are clipped to [0.12, 3.5] m
    (3.5 m: nothing hit). The space's bounds are [0, 3.5] for the ranges and index 27.

    | Index | Observation | Unit | Range |
    |---|---|---|---|
    | 0 | beam 0 range, at -180°, straight back | m | [0.12, 3.5] |
    | 1 | beam 1 range, at -165° | m | [0.12, 3.5] |
    | 2 | beam 2 range, at -150° | m | [0.12, 3.5] |
    | 3 | beam 3 range, at -135° | m | [0.12, 3.5] |
    | 4 | beam 4 range, at -120° | m | [0.12, 3.5] |
    | 5 | beam 5 range, at -105° | m | [0.12, 3.5] |
    | 6 | beam 6 range, at -90°, right | m | [0.12, 3.5] |
    | 7 | beam 7 range, at -75° | m | [0.12, 3.5] |
    | 8 | beam 8 range, at -60° | m | [0.12, 3.5] |
    | 9 | beam 9 range, at -45° | m | [0.12, 3.5] |
    | 10 | beam 10 range, at -30° | m | [0.12, 3.5] |
    | 11 | beam 11 range, at -15° | m | [0.12, 3.5] |
    | 12 | beam 12 range, at 0°, straight ahead | m | [0.12, 3.5] |
    | 13 | beam 13 range, at +15° | m | [0.12, 3.5] |
    | 14 | beam 14 range, at +30° | m | [0.12, 3.5] |
    | 15 | beam 15 range, at +45° | m | [0.12, 3.5] |
    | 16 | beam 16 range, at +60° | m | [0.12, 3.5] |
    | 17 | beam 17 range, at +75° | m | [0.12, 3.5] |
    | 18 | beam 18 range, at +90°, left | m | [0.12, 3.5] |
    | 19 | beam 19 range, at +105° | m | [0.12, 3.5] |
    | 20 | beam 20 range, at +120° | m | [0.12, 3.5] |
    | 21 | beam 21 range, at +135° | m | [0.12, 3.5] |
    | 22 | beam 22 range, at +150° | m | [0.12, 3.5] |
    | 23 | beam 23 range, at +165° | m | [0.12, 3.5] |
    | 24 | the detector's confidence in the can this step (0: not seen) | 1 | [0, 1] |
    | 25 | distance to the assumed goal (5 while there is none) | m | [0, 8.49] |
    | 26 | bearing of the assumed goal, left positive (0 while there is none) | rad | (-pi, pi] |
    | 27 | the smallest of the 24 ranges | m | [0.12, 3.5] |
    | 28 | the angle of the beam reading it (the first such beam) | rad | [-pi, 11 pi / 12] |

    ## Rewards
    :class:`SearchReward`, Sec. 3.4 (3); terms in ``info``:

    * ``reward_collision``: -100 on a collision, and then no other term;
    * ``reward_goal``: +100 on reaching the can;
    * ``reward_detection``: +500 on the first step with the can assumed as the goal, once
      per can (not again after a discarded goal);
    * ``reward_heading``: otherwise, while a goal is assumed (and not reached), R_d R_theta
      (eq. 13) with R_theta of eqs. 10-11 (:func:`heading_reward`: +5 for the action that
      turns onto the goal, -5 facing away) and R_d = 2^(D_c / D_g) of eq. 12
      (:func:`distance_factor`); 0 while searching.

    ## Starting State
    The robot at (0, 0) at rest, its heading uniform in [-pi, pi); the can at a uniformly
    drawn point at least 0.305 m (the radius plus 0.2 m) from every obstacle and wall and at
    least 1 m from the robot; the moving obstacles at the start of their paths; no goal
    assumed (the detector runs at the reset, so a can already in view may be assumed from
    the start).

    ## Episode End
    Terminated on a collision: the robot's centre within ``COLLISION_RANGE`` (0.13 m) of an
    obstacle or wall, checked on the exact geometry (``collision``; ``hit`` names what was
    nearest then, ``wall``, ``static`` or ``moving``, and is ``""`` on every other step).
    Reaching the can (the centre within 0.2 m, not in a colliding step) sets ``is_success``, counts
    ``goals_reached`` and respawns the can; it does not end the episode. Truncated after
    100 steps (Sec. 4): from the episode start under the default reading, from the last can
    reached under ``SearchReading(step_limit="target")`` (then wrap it in :class:`AttemptLimit`
    and make it with ``max_episode_steps=reading.max_episode_steps``, as the paper's
    ``make_env`` does). ``info`` also has
    ``distance`` (m, to the can), ``confidence``, ``assumed_goal``, ``event``
    (``"assumed"``, ``"discarded"`` or ``""``), ``target``, ``pose`` and ``attempt_steps``
    (steps since the episode start or the last can reached).

    ## Arguments
    * ``detector``: an :class:`~roughnav.sim.sensors.ObjectDetector` factory (default the
      geometric detector with confidence noise 0.05, mounted at :data:`CAMERA_MOUNT`).
    * ``layout``: the arena (default :func:`search_layout`).
    * ``reading``: a :class:`SearchReading`: step limit, spawn rule, whether the can survives
      a reset, control period, reward constants (default: the literal reading above).
    * ``solid``: False makes a ghost robot that collisions neither stop nor penalise, for the
      kinematic ceilings of the oracle (:mod:`roughnav.papers.dqn_object_search.oracle`).
    * ``render_mode``: ``"rgb_array"``.
    """

    metadata: ClassVar[dict[str, Any]] = {"render_modes": ["rgb_array"], "render_fps": 3}

    def __init__(
        self,
        *,
        detector: functools.partial | type | None = None,
        layout: Layout | None = None,
        reading: SearchReading | None = None,
        solid: bool = True,
        render_mode: str | None = None,
    ) -> None:
        radius = 0.105
        self.reading = reading = reading or SearchReading()
        self.solid = solid
        super().__init__(
            arena=layout or search_layout(),
            robot=functools.partial(
                DiffDrive, radius=radius, v_max=LINEAR_SPEED, omega_max=max(YAW_RATES)
            ),
            lidar=functools.partial(Lidar2D, n_beams=N_BEAMS, max_range=MAX_RANGE),
            task=GoalTask(
                goal_radius=GOAL_RADIUS,
                min_goal_distance=1.0,
                max_goal_distance=NEAR_DISTANCE if reading.spawn == "near" else math.inf,
                collision_margin=COLLISION_RANGE - radius,
                continue_after_goal=True,
            ),
            physics=PhysicsSpec(physics_hz=1.0 / reading.control_dt, substeps=1),
            start_clearance=0.2,
            action_map=DiscreteTable([(LINEAR_SPEED, rate) for rate in YAW_RATES]),
            render_mode=render_mode,
        )
        EzPickle.__init__(
            self, detector=detector, layout=layout, reading=reading, solid=solid,
            render_mode=render_mode,
        )  # fmt: skip
        factory = detector or functools.partial(
            GeometricDetector, mount=CAMERA_MOUNT, noise_std=0.05
        )
        self.detector: ObjectDetector = factory()
        self.reward_fn = SearchReward.of(reading.reward)
        self.tracker = GoalTracker()
        low = np.concatenate([np.zeros(N_BEAMS), [0.0, 0.0, -math.pi, 0.0, -math.pi]]).astype(
            np.float32
        )
        top = [1.0, ARENA_SIZE * math.sqrt(2.0), math.pi, MAX_RANGE, math.pi]
        high = np.concatenate([np.full(N_BEAMS, MAX_RANGE), top]).astype(np.float32)
        self.observation_space = gym.spaces.Box(low, high, dtype=np.float32)
        self.target_id: int | None = None
        self.detection = Detection(0.0, None)
        self._detection_rewarded = False
        self._attempt_steps = 0
        self._kept_target: tuple[float, float] | None = None

    # -- scene ----------------------------------------------------------------------------------

    def _build_scene(self, rng: np.random.Generator) -> None:
        fresh = self.arena is None
        super()._build_scene(rng)
        assert self.arena is not None
        if fresh:
            c = self.world.client
            for body in self.arena.moving_ids:
                c.changeVisualShape(body, -1, rgbaColor=MOVING_RGBA)
            col = c.createCollisionShape(c.GEOM_CYLINDER, radius=CAN_RADIUS, height=CAN_HEIGHT)
            vis = c.createVisualShape(
                c.GEOM_CYLINDER, radius=CAN_RADIUS, length=CAN_HEIGHT, rgbaColor=CAN_RGBA
            )
            self.target_id = c.createMultiBody(
                baseMass=0.0, baseCollisionShapeIndex=col, baseVisualShapeIndex=vis
            )
        if hasattr(self.detector, "rng"):
            self.detector.rng = rng

    def _sample_start_goal(
        self, rng: np.random.Generator
    ) -> tuple[tuple[float, float, float], tuple[float, float]]:
        start = (0.0, 0.0, float(rng.uniform(-math.pi, math.pi)))
        goal = self._sample_goal(rng, 0.0, 0.0)  # drawn in every reading: the same stream
        if self._kept_target is not None:
            goal = self._kept_target
        return start, goal

    def _sample_goal(self, rng: np.random.Generator, x: float, y: float) -> tuple[float, float]:
        """A new can for a robot at (x, y) under the reading's ``spawn``."""
        if self.reading.spawn != "box":
            return super()._sample_goal(rng, x, y)
        for _ in range(1000):
            goal = super()._sample_goal(rng, x, y)
            if max(abs(goal[0]), abs(goal[1])) <= SPAWN_BOX:
                return goal
        raise RuntimeError(f"no free spot within {SPAWN_BOX} m of the origin")

    @property
    def target(self) -> np.ndarray:
        """Where the can stands (world x, y)."""
        return self.goal

    def _place_target(self, xy: tuple[float, float]) -> None:
        self.goal = xy
        self.world.client.resetBasePositionAndOrientation(
            self.target_id, (xy[0], xy[1], 0.5 * CAN_HEIGHT), (0.0, 0.0, 0.0, 1.0)
        )

    # -- gymnasium API --------------------------------------------------------------------------

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        self.tracker.reset()
        self._detection_rewarded = False
        self.detection = Detection(0.0, None)
        self._attempt_steps = 0
        if seed is not None or not self.reading.keep_target or self.target_id is None:
            self._kept_target = None  # a seeded reset starts afresh
        else:
            self._kept_target = (float(self.goal[0]), float(self.goal[1]))
        _, info = super().reset(seed=seed, options=options)
        self._place_target((float(self.goal[0]), float(self.goal[1])))
        assert self.robot is not None
        state = self.robot.state()
        self._detect(state)
        info.update(self._info(state, ""))
        return self._observe(state), info

    def _outcome(
        self, state: RobotState, action: Any, command: np.ndarray
    ) -> tuple[dict[str, float], bool, dict[str, Any]]:
        """The search task of Sec. 3.4: arrival respawns the can, detection feeds the tracker,
        :class:`SearchReward` pays; only a collision ends the episode."""
        assert self.robot is not None
        clearance = self._clearance(state)
        collided = self.solid and clearance < self.task.collision_margin
        reached = not collided and (
            math.hypot(self.goal[0] - state.x, self.goal[1] - state.y) < GOAL_RADIUS
        )
        self._attempt_steps += 1
        if reached:
            self._goals_reached += 1
            self._attempt_steps = 0
            self.tracker.reset()
            self._detection_rewarded = False
            self._place_target(self._sample_goal(self.np_random, state.x, state.y))
        event = self._detect(state)
        # paid on the first step with a goal assumed for this can (also when the camera
        # already saw it at reset or right after the last arrival)
        first = self.tracker.goal is not None and not self._detection_rewarded
        self._detection_rewarded = self._detection_rewarded or first
        distance, bearing = self._assumed_polar(state)
        terms = self.reward_fn(
            action=int(action),
            collided=collided,
            reached=reached,
            first_detection=first,
            assumed=self.tracker.goal is not None,
            heading_error=bearing,
            distance=distance,
            start_distance=self.tracker.start_distance,
            near=self.solid and clearance + self.robot.radius < NEAR_OBSTACLE_RANGE,
        )
        info = {"is_success": reached, "collision": collided, **self._info(state, event)}
        info["attempt_steps"] = self._attempt_steps
        info["hit"] = nearest_kind(self.arena, state.x, state.y) if collided else ""
        return terms, collided, info

    def place(
        self, pose: tuple[float, float, float], target: tuple[float, float] | None = None
    ) -> np.ndarray:
        """Put the robot at ``pose`` (x, y, yaw) and the can at ``target`` (where it is if
        None), forget any assumed goal, detect, and return the observation there. For scripted
        probes and tests; call :meth:`reset` first."""
        assert self.robot is not None, "call reset() before place()"
        self.robot.reset(*pose)
        if target is not None:
            self._place_target(target)
        self.tracker.reset()
        self._detection_rewarded = False
        state = self.robot.state()
        self._detect(state)
        return self._observe(state)

    # -- sensing --------------------------------------------------------------------------------

    def _detect(self, state: RobotState) -> str:
        """Run the detector and feed the tracker; return the tracker's event."""
        assert self.robot is not None and self.target_id is not None
        self.detection = self.detector.detect(self.robot, self.target_id)
        position = None
        if self.detection.position is not None:
            bx, by = self.detection.position[0], self.detection.position[1]
            c, s = math.cos(state.yaw), math.sin(state.yaw)
            position = (state.x + c * bx - s * by, state.y + s * bx + c * by)
        return self.tracker.update(self.detection.confidence, position, (state.x, state.y))

    def _assumed_polar(self, state: RobotState) -> tuple[float, float]:
        """Distance and bearing of the assumed goal; (5, 0) while there is none."""
        goal = self.tracker.goal
        if goal is None:
            return NO_GOAL_DISTANCE, 0.0
        bearing = math.atan2(goal[1] - state.y, goal[0] - state.x)
        return math.hypot(goal[0] - state.x, goal[1] - state.y), wrap_angle(bearing - state.yaw)

    def _observe(self, state: RobotState) -> np.ndarray:
        assert self.robot is not None
        self._ranges = ranges = self.lidar.observe(self.robot)
        distance, bearing = self._assumed_polar(state)
        nearest = int(np.argmin(ranges))
        obs = np.empty(N_BEAMS + 5, dtype=np.float32)
        obs[:N_BEAMS] = ranges
        obs[N_BEAMS:] = (
            self.detection.confidence,
            distance,
            bearing,
            ranges[nearest],
            self.lidar.angles[nearest],
        )
        return obs

    def _info(self, state: RobotState, event: str) -> dict[str, Any]:
        return {
            "distance": math.hypot(self.goal[0] - state.x, self.goal[1] - state.y),
            "goals_reached": self._goals_reached,
            "confidence": self.detection.confidence,
            "assumed_goal": self.tracker.goal,
            "event": event,
            "target": (float(self.goal[0]), float(self.goal[1])),
            "pose": (state.x, state.y, state.yaw),
        }


class AttemptLimit(gym.Wrapper):
    """The ``target`` step limit of :class:`SearchReading`: truncate an episode whose current
    can has not been reached within ``limit`` steps (``info["attempt_steps"]``, which the env
    restarts at every can reached). A wrapper, as gymnasium's ``TimeLimit`` is, so that every
    env keeps the one ``step`` of :class:`~roughnav.envs.base.NavEnv`; ``make_env`` of the
    paper applies it (with the cap :data:`TARGET_CAP` as the time limit)."""

    def __init__(self, env: gym.Env, limit: int = EPISODE_STEPS) -> None:
        super().__init__(env)
        self.limit = int(limit)

    def step(self, action: Any) -> tuple[Any, SupportsFloat, bool, bool, dict[str, Any]]:
        obs, reward, terminated, truncated, info = self.env.step(action)
        out_of_steps = info["attempt_steps"] >= self.limit and not terminated
        return obs, reward, terminated, truncated or out_of_steps, info
