"""The shared goal-reaching navigation env: robot + world + sensors + task.

:class:`NavEnv` owns the episode logic every navigation task shares — seeding, placing the robot
and the goal, turning the action into the robot's command (an
:class:`~roughnav.envs.actions.ActionMap`), advancing the world, the reward terms, termination —
and leaves the scene and the observation to thin subclasses
(:class:`~roughnav.envs.flat.FlatNavEnv`, :class:`~roughnav.envs.rough.RoughTerrainNavEnv`).
A paper's env is a registered preset of one of those with its own parts.
"""

from __future__ import annotations

import math
from abc import abstractmethod
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, ClassVar

import gymnasium as gym
import numpy as np
from gymnasium.utils import EzPickle

from roughnav.envs.actions import ActionMap, ContinuousAffine
from roughnav.envs.rewards import ProgressReward, RewardFunction, StepContext
from roughnav.sim.robots import Robot, RobotState
from roughnav.sim.sensors import wrap_angle
from roughnav.sim.world import World


@dataclass(frozen=True)
class PhysicsSpec:
    """How the world is stepped: physics rate, physics steps per action, solver iterations."""

    physics_hz: float = 240.0
    substeps: int = 24
    solver_iterations: int = 10


@dataclass(frozen=True)
class GoalTask:
    """Where goals are, when they count as reached, and what ends an episode.

    Attributes:
        goal_radius: the goal is reached when the robot's base is closer than this (m).
        min_goal_distance, max_goal_distance: range of start-to-goal distances sampled (m).
        collision_margin: a collision is a footprint closer than this to an obstacle (m).
        continue_after_goal: draw a new goal instead of ending the episode on arrival.
        stuck_steps: end the episode as stuck when the robot has moved less than
            ``stuck_distance`` over this many steps (0 disables it).
        stuck_distance: see ``stuck_steps`` (m).
        reward: the reward function; its terms are reported in ``info``.
    """

    goal_radius: float = 0.3
    min_goal_distance: float = 1.0
    max_goal_distance: float = math.inf
    collision_margin: float = 0.0
    continue_after_goal: bool = False
    stuck_steps: int = 0
    stuck_distance: float = 0.05
    reward: RewardFunction = ProgressReward()


RobotFactory = Callable[[World], Robot]


class NavEnv(EzPickle, gym.Env):
    """Drive a robot to a goal; subclasses build the scene and the observation.

    The action becomes the robot's command through ``action_map`` (an
    :class:`~roughnav.envs.actions.ActionMap`; default
    :class:`~roughnav.envs.actions.ContinuousAffine`: two numbers in [-1, 1] mapped linearly
    onto the robot's command range ``command_low`` .. ``command_high``, e.g. (v, omega)); its
    ``space`` is the ``action_space``. ``terminated`` is set on reaching the goal (unless
    ``continue_after_goal``), on a collision, a flip or when stuck; ``truncated`` only comes
    from the time limit given at registration. A task with other rules overrides
    :meth:`_outcome`, not :meth:`step`.

    ``info`` carries ``reward_<term>`` for every reward term (they sum to the reward),
    ``is_success``, ``collision``, ``flipped``, ``stuck``, ``distance``, ``goals_reached``.

    Pickling (and ``copy.deepcopy``) goes through :class:`~gymnasium.utils.EzPickle`, which
    re-creates the env by its constructor: every concrete subclass calls
    ``EzPickle.__init__(self, **its own constructor arguments)`` after ``super().__init__``,
    so the outermost class's arguments are the ones recorded.
    """

    metadata: ClassVar[dict[str, Any]] = {"render_modes": ["rgb_array", "human"], "render_fps": 10}

    def __init__(
        self,
        *,
        robot: RobotFactory,
        task: GoalTask,
        physics: PhysicsSpec,
        action_map: ActionMap | None = None,
        render_mode: str | None = None,
    ) -> None:
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(
                f"render_mode: {render_mode!r} not allowed; allowed: "
                f"{', '.join(self.metadata['render_modes'])}"
            )
        self.render_mode = render_mode
        self.task = task
        self.physics = physics
        self._robot_factory = robot
        self.world = World(
            physics_hz=physics.physics_hz,
            substeps=physics.substeps,
            solver_iterations=physics.solver_iterations,
            render_mode="human" if render_mode == "human" else None,
        )
        self.robot: Robot | None = None
        self._goal = (0.0, 0.0)
        self.action_map: ActionMap = ContinuousAffine() if action_map is None else action_map
        self.action_space = self.action_map.space
        self._last_action = self.action_map.no_action()
        self._distance = 0.0
        self._goals_reached = 0
        self._recent: list[tuple[float, float]] = []

    # -- scene and observation: the subclass's part -------------------------------------------

    @abstractmethod
    def _build_scene(self, rng: np.random.Generator) -> None:
        """(Re)build what the robot drives in; called by :meth:`reset`."""

    @abstractmethod
    def _sample_start_goal(
        self, rng: np.random.Generator
    ) -> tuple[tuple[float, float, float], tuple[float, float]]:
        """A start pose (x, y, yaw) and a goal (x, y)."""

    @abstractmethod
    def _sample_goal(self, rng: np.random.Generator, x: float, y: float) -> tuple[float, float]:
        """A new goal for a robot at (x, y), for ``continue_after_goal``."""

    @abstractmethod
    def _clearance(self, state: RobotState) -> float:
        """Distance from the robot's footprint to the nearest obstacle (m)."""

    @abstractmethod
    def _observe(self, state: RobotState) -> Any:
        """The observation for the robot in ``state``."""

    def _ground_z(self, x: float, y: float) -> float:
        """Ground height under (x, y), where the robot is placed."""
        return 0.0

    def _min_range(self) -> float:
        """The smallest range the range sensor read at the last observation."""
        return math.inf

    # -- gymnasium API --------------------------------------------------------------------------

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[Any, dict[str, Any]]:
        super().reset(seed=seed)
        rng = self.np_random
        self._build_scene(rng)
        if self.robot is None:
            self.robot = self._robot_factory(self.world)
            self.action_map = self.action_map.bind(self.robot)
        (x, y, yaw), goal = self._sample_start_goal(rng)
        self.robot.reset(x, y, yaw, z=self._ground_z(x, y))
        self.goal = goal
        self._last_action = self.action_map.no_action()
        self._goals_reached = 0
        state = self.robot.state()
        self._distance = self._goal_distance(state)
        self._recent = [(state.x, state.y)]
        obs = self._observe(state)
        return obs, {"distance": self._distance, "goal": self.goal.copy()}

    def step(self, action: Any) -> tuple[Any, float, bool, bool, dict[str, Any]]:
        assert self.robot is not None, "call reset() before step()"
        command = self.action_map.command(action)
        self.robot.apply(*command.tolist())
        self._last_action = self.action_map.normalise(action)
        self.world.step()
        state = self.robot.state()
        terms, terminated, extra = self._outcome(state, action, command)
        obs = self._observe(state)
        info: dict[str, Any] = {f"reward_{name}": value for name, value in terms.items()}
        info.update(extra)
        return obs, float(sum(terms.values())), bool(terminated), False, info

    def _outcome(
        self, state: RobotState, action: Any, command: np.ndarray
    ) -> tuple[dict[str, float], bool, dict[str, Any]]:
        """Judge one step: its reward terms, whether it ends the episode, and ``info``'s
        entries beside the terms.

        Called by :meth:`step` after the world advanced to ``state`` under ``command`` (the
        action map's command for ``action``) and before the observation is taken, so a goal
        drawn here is the one observed. This is the goal task of :class:`GoalTask`.
        """
        robot = self.robot
        assert robot is not None
        u0, u1 = float(command[0]), float(command[1])
        prev_distance, distance = self._distance, self._goal_distance(state)
        clearance = self._clearance(state)
        reached = distance < self.task.goal_radius
        collided = clearance < self.task.collision_margin
        flipped = robot.is_flipped(state=state)
        stuck = self._is_stuck(state)
        ctx = StepContext(
            distance=distance,
            prev_distance=prev_distance,
            heading_error=self._heading_error(state),
            min_range=self._min_range(),
            clearance=clearance,
            reached=reached,
            collided=collided,
            flipped=flipped,
            v=u0,
            omega=u1,
            v_max=robot.v_max,
            omega_max=robot.omega_max,
            dt=self.world.control_dt,
        )
        terms = self.task.reward(ctx)
        if reached:
            self._goals_reached += 1
        terminated = collided or flipped or stuck or (reached and not self.task.continue_after_goal)
        if reached and self.task.continue_after_goal and not terminated:
            self.goal = self._sample_goal(self.np_random, state.x, state.y)
            distance = self._goal_distance(state)
        self._distance = distance
        info = {
            "is_success": bool(reached),
            "collision": bool(collided),
            "flipped": bool(flipped),
            "stuck": bool(stuck),
            "distance": float(distance),
            "goals_reached": self._goals_reached,
        }
        return terms, bool(terminated), info

    def render(self) -> np.ndarray | None:
        if self.render_mode != "rgb_array":
            return None
        return self._render_frame()

    def _render_frame(self) -> np.ndarray:
        return self.world.rgb_top_down(extent=10.0)

    def close(self) -> None:
        self.world.close()

    # -- helpers --------------------------------------------------------------------------------

    @property
    def goal(self) -> np.ndarray:
        """The current goal (x, y) in the world frame (m)."""
        return np.array(self._goal)

    @goal.setter
    def goal(self, xy: tuple[float, float] | np.ndarray) -> None:
        self._goal = (float(xy[0]), float(xy[1]))

    def set_goal(self, goal: tuple[float, float] | None = None) -> Any:
        """Give the robot a new goal from where it stands and return the matching observation.

        ``None`` draws one the way a respawned goal is drawn. The progress reward counts from
        the current distance, as after an arrival. For scripted evaluations and probes.
        """
        assert self.robot is not None, "call reset() before set_goal()"
        state = self.robot.state()
        self.goal = self._sample_goal(self.np_random, state.x, state.y) if goal is None else goal
        self._distance = self._goal_distance(state)
        return self._observe(state)

    def _goal_distance(self, state: RobotState) -> float:
        return math.hypot(self._goal[0] - state.x, self._goal[1] - state.y)

    def _heading_error(self, state: RobotState) -> float:
        bearing = math.atan2(self._goal[1] - state.y, self._goal[0] - state.x)
        return wrap_angle(bearing - state.yaw)

    def _is_stuck(self, state: RobotState) -> bool:
        n = self.task.stuck_steps
        if n <= 0:
            return False
        self._recent.append((state.x, state.y))
        if len(self._recent) > n + 1:
            self._recent.pop(0)
        if len(self._recent) <= n:
            return False
        x0, y0 = self._recent[0]
        return math.hypot(state.x - x0, state.y - y0) < self.task.stuck_distance

    def goal_polar(self, state: RobotState) -> tuple[float, float]:
        """Goal distance (m) and bearing in the robot frame (rad, (-pi, pi])."""
        return self._goal_distance(state), self._heading_error(state)
