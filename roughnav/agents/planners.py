"""A map-aware baseline: OMPL's RRT* on the arena geometry, followed by pure pursuit.

Yuan's DDPG paper compares its mapless agent with "RRT* as a baseline if agent knows the prior
obstacle map beforehand" on unseen env 1, visiting numbered targets in order (Fig. 5). Here
:func:`plan_rrt_star` plans with OMPL's RRT* (Karaman & Frazzoli 2011, ``og.RRTstar``) in the
plane, using the same signed-distance geometry the simulation is built from
(:meth:`roughnav.sim.arenas.Layout.distance`), :class:`PurePursuit` (Coulter 1992) turns the
path into (v, omega) commands within the robot's limits, and :func:`follow_path` /
:func:`plan_and_follow_sequence` drive a :class:`~roughnav.envs.base.NavEnv` with them.

Determinism: :func:`plan_rrt_star` reseeds OMPL's global seed generator
(``ou.RNG.setSeed``) before it creates the planner and stops RRT* after a fixed number of
iterations, so the same seed and query give the same path, on any machine speed, as long as
the planner reaches ``max_iterations`` before the ``time_limit`` cap (``Path.iterations`` says
whether it did); the path simplifier then runs to convergence, not against a clock. Following a
path in the simulation is deterministic given the env's state.
"""

from __future__ import annotations

import itertools
import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any, TypedDict

import gymnasium as gym
import numpy as np
from ompl import base as ob
from ompl import geometric as og
from ompl import util as ou

from roughnav.sim.sensors import wrap_angle

__all__ = [
    "CHECK_STEP",
    "FollowResult",
    "LegRecord",
    "Path",
    "PurePursuit",
    "follow_path",
    "min_clearance",
    "plan_and_follow_sequence",
    "plan_rrt_star",
]

DistanceField = Callable[[Any, Any], Any]
"""Signed distance (m) to the nearest obstacle at (x, y), negative inside; called with floats
by the planner and with equal-shaped arrays by :func:`min_clearance`, as
:meth:`~roughnav.sim.arenas.Layout.distance` and :meth:`~roughnav.sim.arenas.Arena.distance`
accept."""

CHECK_STEP = 0.01
"""Spacing (m) at which a returned path is checked against the clearance."""


@dataclass(frozen=True, eq=False)
class Path:
    """A planned 2-D path.

    Attributes:
        waypoints: (N, 2) vertices from the start to the goal (m), read-only.
        solved_exact: whether the path ends at the goal (False only for an approximate
            solution, see ``allow_approximate`` of :func:`plan_rrt_star`).
        iterations: RRT* iterations run; the plan is reproducible from its seed when this
            equals the ``max_iterations`` asked for (the time cap did not cut it short).
    """

    waypoints: np.ndarray
    solved_exact: bool
    iterations: int

    def __post_init__(self) -> None:
        points = np.array(self.waypoints, dtype=float)
        if points.ndim != 2 or points.shape[1] != 2 or len(points) < 1:
            raise ValueError(f"waypoints must have shape (N, 2), N >= 1, got {points.shape}")
        points.setflags(write=False)
        object.__setattr__(self, "waypoints", points)

    @property
    def length(self) -> float:
        """Total length of the polyline (m)."""
        return float(np.hypot(*np.diff(self.waypoints, axis=0).T).sum())


def _densify(waypoints: np.ndarray, step: float) -> np.ndarray:
    """Points along the polyline at most ``step`` apart, every vertex included."""
    pieces = [waypoints[:1]]
    for a, b in itertools.pairwise(waypoints):
        n = max(1, math.ceil(math.dist(a, b) / step))
        t = np.arange(1, n + 1)[:, None] / n
        pieces.append(a + t * (b - a))
    return np.vstack(pieces)


def min_clearance(
    distance: DistanceField, waypoints: np.ndarray, step: float = CHECK_STEP
) -> float:
    """The smallest ``distance`` along a polyline, sampled at most ``step`` apart (m)."""
    points = _densify(np.asarray(waypoints, dtype=float), step)
    return float(np.min(distance(points[:, 0], points[:, 1])))


def plan_rrt_star(
    distance: DistanceField,
    bounds: tuple[float, float, float, float],
    start: tuple[float, float],
    goal: tuple[float, float],
    clearance: float,
    *,
    time_limit: float = 0.5,
    max_iterations: int = 3000,
    seed: int = 0,
    max_edge: float = 0.3,
    resolution: float = 0.01,
    simplify: bool = True,
    allow_approximate: bool = False,
) -> Path | None:
    """Plan a shortest collision-free path for a disc robot with OMPL's RRT*.

    The state space is the plane within ``bounds``; a state is valid when
    ``distance(x, y) >= clearance`` (pass the arena's ``distance`` and the robot's collision
    distance plus a margin, e.g. ``COLLISION_RANGE + 0.05``). OMPL checks motions at
    ``resolution`` times the space's extent; since a point between two samples ``h`` apart,
    both at least ``c`` from every obstacle, is at least ``sqrt(c**2 - h**2 / 4)`` from them,
    states other than the start and the goal are held to ``sqrt(clearance**2 + h**2 / 4)``
    (a millimetre or two more), so checked motions keep ``clearance`` everywhere. The
    objective is path length; RRT* runs ``max_iterations`` iterations (or until
    ``time_limit`` seconds, whichever comes first), then, with ``simplify``, OMPL's
    ``PathSimplifier`` shortcuts and smooths the path to convergence. The result is checked
    against ``clearance`` every :data:`CHECK_STEP` metres before it is returned.

    Args:
        distance: signed distance to the nearest obstacle, see :data:`DistanceField`.
        bounds: (x_min, x_max, y_min, y_max) of the planning space (m).
        start, goal: (x, y) of the start and the goal (m).
        clearance: smallest allowed ``distance`` along the path (m).
        time_limit: cap on the RRT* run (s).
        max_iterations: RRT* iterations; the run is reproducible when they finish in time.
        seed: seed of this plan (>= 0); OMPL's generators get ``seed + 1`` (it rejects 0).
        max_edge: RRT*'s range, the longest edge it adds to the tree (m).
        resolution: motion-check step as a fraction of the space's extent.
        simplify: shortcut and smooth the path with ``og.PathSimplifier``.
        allow_approximate: return RRT*'s approximate solution (the path to the tree vertex
            nearest the goal, ``solved_exact=False``) instead of None when the goal is not
            reached.

    Returns:
        The path, or None when the start or the goal is closer than ``clearance`` to an
        obstacle, when no exact path was found (unless ``allow_approximate``), or in the
        unlikely case that the dense check finds the path closer than ``clearance``.

    Raises:
        ValueError: for empty bounds, a start or goal outside them, a negative ``seed``, or
            a non-positive ``clearance``, ``time_limit``, ``max_iterations``, ``max_edge`` or
            ``resolution``.
    """
    x_min, x_max, y_min, y_max = (float(b) for b in bounds)
    if not (x_min < x_max and y_min < y_max):
        raise ValueError(f"bounds must be (x_min, x_max, y_min, y_max) non-empty, got {bounds}")
    for name, (px, py) in (("start", start), ("goal", goal)):
        if not (x_min <= px <= x_max and y_min <= py <= y_max):
            raise ValueError(f"{name} {(px, py)} lies outside bounds {bounds}")
    for name, value in (
        ("clearance", clearance),
        ("time_limit", time_limit),
        ("max_iterations", max_iterations),
        ("max_edge", max_edge),
        ("resolution", resolution),
    ):
        if not value > 0:
            raise ValueError(f"{name} must be > 0, got {value!r}")
    if seed < 0:
        raise ValueError(f"seed must be >= 0, got {seed!r}")
    sx, sy = float(start[0]), float(start[1])
    gx, gy = float(goal[0]), float(goal[1])
    if distance(sx, sy) < clearance or distance(gx, gy) < clearance:
        return None

    log_level = ou.getLogLevel()
    # LOG_NONE: reseeding after the first plan logs an error that does not apply here (each
    # plan reseeds before it creates its generators), and planner chatter clutters notebooks.
    ou.setLogLevel(ou.LOG_NONE)
    try:
        ou.RNG.setSeed(seed + 1)
        space = ob.RealVectorStateSpace(2)
        space_bounds = ob.RealVectorBounds(2)
        space_bounds.setLow(0, x_min)
        space_bounds.setHigh(0, x_max)
        space_bounds.setLow(1, y_min)
        space_bounds.setHigh(1, y_max)
        space.setBounds(space_bounds)
        si = ob.SpaceInformation(space)
        step = resolution * space.getMaximumExtent()
        inflated = math.sqrt(clearance**2 + 0.25 * step**2)

        def is_valid(state: ob.State) -> bool:
            x, y = state[0], state[1]
            if (x == sx and y == sy) or (x == gx and y == gy):
                return distance(x, y) >= clearance
            return distance(x, y) >= inflated

        si.setStateValidityChecker(is_valid)
        si.setStateValidityCheckingResolution(resolution)
        si.setup()
        start_state, goal_state = space.allocState(), space.allocState()
        start_state[0], start_state[1] = sx, sy
        goal_state[0], goal_state[1] = gx, gy
        pdef = ob.ProblemDefinition(si)
        pdef.setStartAndGoalStates(start_state, goal_state, 1e-9)
        pdef.setOptimizationObjective(ob.PathLengthOptimizationObjective(si))
        planner = og.RRTstar(si)
        planner.setRange(max_edge)
        planner.setProblemDefinition(pdef)
        planner.setup()
        deadline = time.perf_counter() + time_limit
        planner.solve(
            ob.PlannerTerminationCondition(
                lambda: planner.numIterations() >= max_iterations or time.perf_counter() > deadline
            )
        )
        exact = pdef.hasExactSolution()
        if not (exact or (allow_approximate and pdef.hasApproximateSolution())):
            return None
        solution = pdef.getSolutionPath()
        if simplify:
            og.PathSimplifier(si).simplifyMax(solution)
        waypoints = np.array([[s[0], s[1]] for s in solution.getStates()])
        iterations = planner.numIterations()
    finally:
        ou.setLogLevel(log_level)
    if min_clearance(distance, waypoints) < clearance:
        return None
    return Path(waypoints, solved_exact=exact, iterations=iterations)


class PurePursuit:
    """Pure-pursuit path following for a unicycle that never reverses (Coulter 1992).

    The robot steers towards the point ``lookahead`` metres along the path past the path
    point nearest to it, on the arc of curvature ``2 sin(alpha) / L`` through that point
    (``alpha`` its bearing in the robot frame, ``L`` its distance). The speed is
    ``v_max cos(alpha)``, lowered further where the arc would need more than ``omega_max``;
    above ``turn_in_place`` radians of heading error the robot turns in place at
    ``omega_max``. Stateless: the nearest path point is found afresh at each call, so a path
    that doubles back on itself closer than ``lookahead`` may be cut short.

    Args:
        lookahead: lookahead distance along the path (m).
        v_max: top forward speed (m/s; the DDPG paper's TurtleBot: 0.5).
        omega_max: top yaw rate (rad/s; the DDPG paper: 0.5).
        goal_tolerance: the path is done within this distance of its end (m; the DDPG
            paper's c_d: 0.2).
        turn_in_place: heading error above which the robot turns without driving (rad).
    """

    def __init__(
        self,
        lookahead: float = 0.3,
        v_max: float = 0.5,
        omega_max: float = 0.5,
        goal_tolerance: float = 0.2,
        turn_in_place: float = math.radians(60.0),
    ) -> None:
        for name, value in (
            ("lookahead", lookahead),
            ("v_max", v_max),
            ("omega_max", omega_max),
            ("goal_tolerance", goal_tolerance),
        ):
            if not value > 0.0:
                raise ValueError(f"{name} must be > 0, got {value!r}")
        if not 0.0 < turn_in_place <= math.pi:
            raise ValueError(f"turn_in_place must be in (0, pi], got {turn_in_place!r}")
        self.lookahead = lookahead
        self.v_max = v_max
        self.omega_max = omega_max
        self.goal_tolerance = goal_tolerance
        self.turn_in_place = turn_in_place

    def target(self, x: float, y: float, path: Path) -> tuple[float, float]:
        """The lookahead point on ``path`` for a robot at (x, y)."""
        points = path.waypoints
        if len(points) == 1:
            return float(points[0, 0]), float(points[0, 1])
        a, seg = points[:-1], np.diff(points, axis=0)
        seg_len2 = np.einsum("ij,ij->i", seg, seg)
        t = np.einsum("ij,ij->i", np.array([x, y]) - a, seg) / np.maximum(seg_len2, 1e-18)
        t = np.clip(t, 0.0, 1.0)
        gap = np.hypot(*(a + t[:, None] * seg - (x, y)).T)
        i = int(np.argmin(gap))
        seg_len = np.sqrt(seg_len2)
        arc = np.concatenate([[0.0], np.cumsum(seg_len)])
        s = min(arc[i] + t[i] * seg_len[i] + self.lookahead, arc[-1])
        j = min(int(np.searchsorted(arc, s, side="right")) - 1, len(seg) - 1)
        frac = (s - arc[j]) / seg_len[j] if seg_len[j] > 0.0 else 0.0
        p = points[j] + frac * seg[j]
        return float(p[0]), float(p[1])

    def done(self, x: float, y: float, path: Path) -> bool:
        """Whether (x, y) is within ``goal_tolerance`` of the path's end."""
        end = path.waypoints[-1]
        return math.hypot(end[0] - x, end[1] - y) < self.goal_tolerance

    def command(self, x: float, y: float, yaw: float, path: Path) -> tuple[float, float]:
        """(v, omega) in m/s and rad/s for a robot at (x, y) heading ``yaw``; (0, 0) once
        :meth:`done`."""
        if self.done(x, y, path):
            return 0.0, 0.0
        tx, ty = self.target(x, y, path)
        alpha = wrap_angle(math.atan2(ty - y, tx - x) - yaw)
        if abs(alpha) > self.turn_in_place:
            return 0.0, math.copysign(self.omega_max, alpha)
        v = self.v_max * math.cos(alpha)
        omega = v * 2.0 * math.sin(alpha) / max(math.hypot(tx - x, ty - y), 1e-9)
        if abs(omega) > self.omega_max:
            v *= self.omega_max / abs(omega)
            omega = math.copysign(self.omega_max, omega)
        return v, omega


class FollowResult(TypedDict):
    """What :func:`follow_path` returns."""

    trajectory: np.ndarray
    """(steps + 1, 2) robot positions, the first before any step (m)."""
    steps: int
    """Control steps taken."""
    time: float
    """steps times the env's control period (s)."""
    driven_length: float
    """Length of the trajectory (m)."""
    reached: bool
    """The env reported the goal (the path's end) reached, ``info["is_success"]``."""
    collision: bool
    """The env reported a collision."""


def follow_path(
    env: gym.Env, path: Path, controller: PurePursuit, max_steps: int = 1000
) -> FollowResult:
    """Drive a :class:`~roughnav.envs.base.NavEnv` (or a wrapper of one) along ``path``.

    The env's goal is set to the path's end first. Each step reads the robot's pose, asks
    ``controller`` for (v, omega) and sends it as the env's normalised action,
    ``a = 2 (u - low) / (high - low) - 1`` with the robot's ``command_low`` and
    ``command_high``. Steps go to ``env.unwrapped``, so a registration's time limit does not
    cut a long sequence of targets short; ``max_steps`` bounds each call instead. Driving
    stops when the env reports ``is_success`` (an env that respawns goals on arrival has
    already drawn its next one), a collision or another termination, when the controller is
    done (keep its ``goal_tolerance`` at most the env's goal radius, or it stops short), or
    after ``max_steps``.
    """
    base = env.unwrapped
    robot = base.robot
    if robot is None:
        raise ValueError("env: call reset() before follow_path")
    end = path.waypoints[-1]
    state = robot.state()
    base.set_goal((float(end[0]), float(end[1])))
    low = robot.command_low.astype(float)
    span = robot.command_high.astype(float) - low
    trajectory = [(state.x, state.y)]
    reached = collision = False
    steps = 0
    while steps < max_steps:
        u = np.array(controller.command(state.x, state.y, state.yaw, path))
        action = np.clip(2.0 * (u - low) / span - 1.0, -1.0, 1.0).astype(np.float32)
        _, _, terminated, _, info = base.step(action)
        steps += 1
        state = robot.state()
        trajectory.append((state.x, state.y))
        reached, collision = bool(info["is_success"]), bool(info["collision"])
        if reached or terminated or controller.done(state.x, state.y, path):
            break
    points = np.array(trajectory)
    return FollowResult(
        trajectory=points,
        steps=steps,
        time=steps * base.world.control_dt,
        driven_length=float(np.hypot(*np.diff(points, axis=0).T).sum()),
        reached=reached,
        collision=collision,
    )


class LegRecord(TypedDict):
    """One target of :func:`plan_and_follow_sequence`."""

    target: tuple[float, float]
    """The target (x, y) (m)."""
    path: Path | None
    """The RRT* path from the robot's pose, or None when planning failed."""
    trajectory: np.ndarray
    """(steps + 1, 2) driven positions (m)."""
    planned_length: float
    """Length of the path (m; nan without a path)."""
    driven_length: float
    """Length of the trajectory (m)."""
    steps: int
    """Control steps taken."""
    time: float
    """Driving time (s)."""
    reached: bool
    """The target was reached."""
    collision: bool
    """The robot collided on the way."""


def plan_and_follow_sequence(
    env: gym.Env,
    targets: Sequence[tuple[float, float]],
    *,
    seed: int = 0,
    clearance: float | None = None,
    controller: PurePursuit | None = None,
    max_steps: int = 1000,
    time_limit: float = 0.5,
    max_iterations: int = 3000,
) -> list[LegRecord]:
    """Visit ``targets`` in order from the robot's current pose: the RRT* side of Fig. 5.

    For each target, RRT* plans from where the robot is on the env's arena geometry
    (``env.unwrapped.arena.distance``, moving obstacles where they are at planning time)
    with seed ``seed + k`` for the k-th target, and :func:`follow_path` drives the path.
    A target RRT* finds no path to is recorded as not reached and the next one is tried from
    the same pose; a collision ends the sequence (the env's episode is over).

    Args:
        env: a reset :class:`~roughnav.envs.flat.FlatNavEnv`, or a wrapper of one.
        targets: (x, y) targets in visiting order (m).
        seed: base seed of the plans.
        clearance: planning clearance (m); None: the env's collision distance from the
            robot's centre (robot radius plus the task's collision margin; 0.2 m in
            ``MaplessNav-v0``) plus 0.05 m.
        controller: the path follower; None: a :class:`PurePursuit` at the robot's limits.
        max_steps: step budget per target.
        time_limit, max_iterations: RRT*'s budget per target, see :func:`plan_rrt_star`.
    """
    base = env.unwrapped
    robot, arena = base.robot, base.arena
    if robot is None or arena is None:
        raise ValueError("env: call reset() before plan_and_follow_sequence")
    if clearance is None:
        clearance = robot.radius + base.task.collision_margin + 0.05
    if controller is None:
        controller = PurePursuit(
            v_max=robot.v_max, omega_max=robot.omega_max, goal_tolerance=base.task.goal_radius
        )
    hx, hy = 0.5 * arena.layout.size_x, 0.5 * arena.layout.size_y
    records: list[LegRecord] = []
    for k, (tx, ty) in enumerate(targets):
        state = robot.state()
        path = plan_rrt_star(
            arena.distance,
            (-hx, hx, -hy, hy),
            (state.x, state.y),
            (tx, ty),
            clearance,
            time_limit=time_limit,
            max_iterations=max_iterations,
            seed=seed + k,
        )
        if path is None:
            result = FollowResult(
                trajectory=np.array([(state.x, state.y)]),
                steps=0,
                time=0.0,
                driven_length=0.0,
                reached=False,
                collision=False,
            )
        else:
            result = follow_path(env, path, controller, max_steps)
        records.append(
            LegRecord(
                target=(float(tx), float(ty)),
                path=path,
                trajectory=result["trajectory"],
                planned_length=path.length if path is not None else math.nan,
                driven_length=result["driven_length"],
                steps=result["steps"],
                time=result["time"],
                reached=result["reached"],
                collision=result["collision"],
            )
        )
        if result["collision"]:
            break
    return records
