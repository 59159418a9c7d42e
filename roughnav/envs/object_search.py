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
from typing import Any, ClassVar

import gymnasium as gym
import numpy as np

from roughnav.envs.base import GoalTask, PhysicsSpec
from roughnav.envs.flat import FlatNavEnv
from roughnav.sim.arenas import Layout, MovingObstacle, Obstacle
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
    a goal is assumed, R = R_d R_theta (eq. 13); 0 while searching.
    """

    collision: float = -100.0
    goal: float = 100.0
    detection: float = 500.0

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
    ) -> dict[str, float]:
        terms = {"collision": 0.0, "goal": 0.0, "detection": 0.0, "heading": 0.0}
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
    The robot starts at (0, 0) with a random heading; the can stands at a random free spot at
    least 1 m away. Before the detector has seen it, the agent knows nothing of where it is;
    once the detector reports it with confidence >= 0.70 it becomes the assumed goal
    (:class:`GoalTracker`). Reaching the can (within 0.2 m) counts a goal and a new can
    appears elsewhere; the episode goes on.

    ## Action Space
    ``Discrete(5)``: yaw rate 1.5, 0.75, 0, -0.75, -1.5 rad/s (counter-clockwise positive) at a
    fixed 0.15 m/s, held for 0.36 s.

    ## Observation Space
    ``Box((29,))``, float32, in physical units, eq. 7: 24 laser ranges (m, beam i at
    -pi + 2 pi i / 24 in the robot frame, i.e. beam 0 straight back, counter-clockwise), the
    detector's confidence this step, the distance (m) and bearing (rad) of the assumed goal
    (5 and 0 while there is none), the smallest range (m) and its beam's bearing (rad).

    ## Rewards
    :class:`SearchReward`; terms ``reward_collision``, ``reward_goal``, ``reward_detection``,
    ``reward_heading`` in ``info``.

    ## Starting State
    (0, 0), heading uniform; can uniform over free space >= 1 m from the robot; moving
    obstacles at the start of their paths.

    ## Episode End
    Terminated on a collision (the footprint within ``COLLISION_RANGE`` of the robot's centre
    of an obstacle, checked on the exact geometry); truncated after 100 steps.

    ## Arguments
    ``detector``: an :class:`~roughnav.sim.sensors.ObjectDetector` factory (default the
    geometric detector with confidence noise 0.05); ``layout``; ``render_mode``.
    """

    metadata: ClassVar[dict[str, Any]] = {"render_modes": ["rgb_array"], "render_fps": 3}

    def __init__(
        self,
        *,
        detector: functools.partial | type | None = None,
        layout: Layout | None = None,
        render_mode: str | None = None,
    ) -> None:
        radius = 0.105
        super().__init__(
            arena=layout or search_layout(),
            robot=functools.partial(
                DiffDrive, radius=radius, v_max=LINEAR_SPEED, omega_max=max(YAW_RATES)
            ),
            lidar=functools.partial(Lidar2D, n_beams=N_BEAMS, max_range=MAX_RANGE),
            task=GoalTask(
                goal_radius=GOAL_RADIUS,
                min_goal_distance=1.0,
                collision_margin=COLLISION_RANGE - radius,
                continue_after_goal=True,
            ),
            physics=PhysicsSpec(physics_hz=1.0 / CONTROL_DT, substeps=1),
            start_clearance=0.2,
            render_mode=render_mode,
        )
        self._ezpickle_kwargs = {"detector": detector, "layout": layout, "render_mode": render_mode}
        factory = detector or functools.partial(
            GeometricDetector, mount=CAMERA_MOUNT, noise_std=0.05
        )
        self.detector: ObjectDetector = factory()
        self.reward_fn = SearchReward()
        self.tracker = GoalTracker()
        self.action_space = gym.spaces.Discrete(len(YAW_RATES))
        low = np.concatenate([np.zeros(N_BEAMS), [0.0, 0.0, -math.pi, 0.0, -math.pi]]).astype(
            np.float32
        )
        top = [1.0, ARENA_SIZE * math.sqrt(2.0), math.pi, MAX_RANGE, math.pi]
        high = np.concatenate([np.full(N_BEAMS, MAX_RANGE), top]).astype(np.float32)
        self.observation_space = gym.spaces.Box(low, high, dtype=np.float32)
        self.target_id: int | None = None
        self.detection = Detection(0.0, None)
        self._detection_rewarded = False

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
        return (0.0, 0.0, float(rng.uniform(-math.pi, math.pi))), self._sample_goal(rng, 0.0, 0.0)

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
        _, info = super().reset(seed=seed, options=options)
        self._place_target((float(self.goal[0]), float(self.goal[1])))
        assert self.robot is not None
        state = self.robot.state()
        self._detect(state)
        info.update(self._info(state, ""))
        return self._observe(state), info

    def step(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        assert self.robot is not None, "call reset() before step()"
        a = int(action)
        if not 0 <= a < len(YAW_RATES):
            raise ValueError(f"action must be in 0..{len(YAW_RATES) - 1}, got {action!r}")
        self.robot.apply(LINEAR_SPEED, YAW_RATES[a])
        self._last_action = np.array([1.0, YAW_RATES[a] / max(YAW_RATES)], dtype=np.float32)
        self.world.step()
        state = self.robot.state()
        collided = self._clearance(state) < self.task.collision_margin
        reached = not collided and (
            math.hypot(self.goal[0] - state.x, self.goal[1] - state.y) < GOAL_RADIUS
        )
        if reached:
            self._goals_reached += 1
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
            action=a,
            collided=collided,
            reached=reached,
            first_detection=first,
            assumed=self.tracker.goal is not None,
            heading_error=bearing,
            distance=distance,
            start_distance=self.tracker.start_distance,
        )
        obs = self._observe(state)
        info: dict[str, Any] = {f"reward_{name}": value for name, value in terms.items()}
        info.update(is_success=reached, collision=collided, **self._info(state, event))
        return obs, float(sum(terms.values())), collided, False, info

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
