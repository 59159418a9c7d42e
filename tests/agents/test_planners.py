"""RRT* baseline: paths in known layouts, determinism, pure pursuit, driving the DDPG env."""

from __future__ import annotations

import itertools
import math
import time

import gymnasium as gym
import numpy as np
import pytest

import roughnav  # noqa: F401  (registers roughnav/MaplessNav-v0)
from roughnav.agents.planners import (
    Path,
    PurePursuit,
    follow_path,
    min_clearance,
    plan_and_follow_sequence,
    plan_rrt_star,
)
from roughnav.envs.mapless import COLLISION_RANGE
from roughnav.sim.arenas import Layout, Obstacle

BOUNDS = (-2.0, 2.0, -2.0, 2.0)
CLEARANCE = COLLISION_RANGE + 0.05

# A 4 x 4 arena split by a wall along x = 0 from y = -2 to y = 1, leaving a 1 m gap at the top.
WALL = Layout(4.0, 4.0, (Obstacle.box(0.0, -0.5, (0.2, 3.0, 0.5)),))
# The goal (1, 1) enclosed by four walls.
RING = Layout(
    4.0,
    4.0,
    (
        Obstacle.box(1.0, 0.5, (1.2, 0.2, 0.5)),
        Obstacle.box(1.0, 1.5, (1.2, 0.2, 0.5)),
        Obstacle.box(0.5, 1.0, (0.2, 1.2, 0.5)),
        Obstacle.box(1.5, 1.0, (0.2, 1.2, 0.5)),
    ),
)


def test_rrt_star_goes_through_the_gap() -> None:
    start, goal = (-1.5, -1.5), (1.5, -1.5)
    path = plan_rrt_star(WALL.distance, BOUNDS, start, goal, CLEARANCE, seed=3)
    assert path is not None and path.solved_exact
    np.testing.assert_array_equal(path.waypoints[0], start)
    np.testing.assert_array_equal(path.waypoints[-1], goal)
    assert min_clearance(WALL.distance, path.waypoints, step=0.01) >= CLEARANCE
    # x = 0 is only free at y >= 1 + clearance, so the path climbs that high, and is at least
    # as long as the two straight lines through (0, 1.25); the optimum hugs the wall's top
    # corners at about 6.44 m.
    assert path.waypoints[:, 1].max() >= 1.0 + CLEARANCE
    lower = 2.0 * math.hypot(1.5, 2.5 + CLEARANCE)
    assert lower <= path.length <= 1.06 * lower


@pytest.mark.parametrize("simplify", [True, False])
def test_rrt_star_in_an_empty_arena_is_nearly_straight(simplify: bool) -> None:
    start, goal = (-1.5, -1.2), (1.4, 1.5)
    empty = Layout(4.0, 4.0)
    path = plan_rrt_star(empty.distance, BOUNDS, start, goal, CLEARANCE, simplify=simplify)
    assert path is not None
    straight = math.dist(start, goal)
    assert straight - 1e-9 <= path.length <= 1.02 * straight
    assert min_clearance(empty.distance, path.waypoints) >= CLEARANCE


def test_rrt_star_returns_none_for_an_enclosed_goal() -> None:
    assert RING.distance(1.0, 1.0) > CLEARANCE
    began = time.perf_counter()
    assert plan_rrt_star(RING.distance, BOUNDS, (-1.5, -1.5), (1.0, 1.0), CLEARANCE) is None
    assert time.perf_counter() - began < 2.0
    approx = plan_rrt_star(
        RING.distance, BOUNDS, (-1.5, -1.5), (1.0, 1.0), CLEARANCE, allow_approximate=True
    )
    assert approx is not None and not approx.solved_exact
    assert math.dist(approx.waypoints[-1], (1.0, 1.0)) > 0.5 - CLEARANCE
    assert min_clearance(RING.distance, approx.waypoints) >= CLEARANCE


def test_rrt_star_returns_none_when_start_or_goal_is_blocked() -> None:
    assert plan_rrt_star(WALL.distance, BOUNDS, (0.0, 0.0), (1.5, -1.5), CLEARANCE) is None
    assert plan_rrt_star(WALL.distance, BOUNDS, (-1.5, -1.5), (0.2, -1.0), CLEARANCE) is None


def test_rrt_star_rejects_bad_arguments() -> None:
    with pytest.raises(ValueError, match="bounds"):
        plan_rrt_star(WALL.distance, (1.0, -1.0, -2.0, 2.0), (0, 0), (0, 1), CLEARANCE)
    with pytest.raises(ValueError, match="goal"):
        plan_rrt_star(WALL.distance, BOUNDS, (-1.5, -1.5), (3.0, 0.0), CLEARANCE)
    with pytest.raises(ValueError, match="clearance"):
        plan_rrt_star(WALL.distance, BOUNDS, (-1.5, -1.5), (1.5, -1.5), 0.0)
    with pytest.raises(ValueError, match="seed"):
        plan_rrt_star(WALL.distance, BOUNDS, (-1.5, -1.5), (1.5, -1.5), CLEARANCE, seed=-1)


def test_rrt_star_same_seed_same_path() -> None:
    def plan(seed: int) -> Path:
        path = plan_rrt_star(
            WALL.distance, BOUNDS, (-1.5, -1.5), (1.5, -1.5), CLEARANCE, seed=seed, simplify=False
        )
        assert path is not None and path.iterations == 3000
        return path

    first, other, again = plan(7), plan(8), plan(7)
    np.testing.assert_array_equal(first.waypoints, again.waypoints)
    assert first.waypoints.shape != other.waypoints.shape or not np.array_equal(
        first.waypoints, other.waypoints
    )


def test_path_is_read_only_and_measures_its_length() -> None:
    path = Path(np.array([[0.0, 0.0], [3.0, 4.0], [3.0, 5.0]]), solved_exact=True, iterations=1)
    assert path.length == pytest.approx(6.0)
    with pytest.raises(ValueError):
        path.waypoints[0, 0] = 1.0
    with pytest.raises(ValueError, match="shape"):
        Path(np.zeros((3, 3)), solved_exact=True, iterations=1)


STRAIGHT = Path(np.array([[0.0, 0.0], [2.0, 0.0]]), solved_exact=True, iterations=0)


def test_pure_pursuit_drives_straight_at_a_goal_ahead() -> None:
    v, omega = PurePursuit().command(0.0, 0.0, 0.0, STRAIGHT)
    assert v == pytest.approx(0.5)
    assert omega == pytest.approx(0.0, abs=1e-12)


@pytest.mark.parametrize(("y", "sign"), [(0.1, 1.0), (-0.1, -1.0)])
def test_pure_pursuit_turns_in_place_towards_a_goal_behind(y: float, sign: float) -> None:
    behind = Path(np.array([[0.0, 0.0], [-2.0, y]]), solved_exact=True, iterations=0)
    v, omega = PurePursuit().command(0.0, 0.0, 0.0, behind)
    assert v == 0.0
    assert omega == pytest.approx(sign * 0.5)


def test_pure_pursuit_slows_down_to_turn_and_never_reverses() -> None:
    controller = PurePursuit(v_max=0.5, omega_max=0.5)
    v, omega = controller.command(0.0, 0.0, math.radians(-40.0), STRAIGHT)
    assert 0.0 < v < 0.5 and omega == pytest.approx(0.5)
    rng = np.random.default_rng(0)
    for x, y, yaw in rng.uniform([-1.0, -1.0, -math.pi], [1.0, 1.0, math.pi], (200, 3)):
        v, omega = controller.command(x, y, yaw, STRAIGHT)
        assert 0.0 <= v <= 0.5 and abs(omega) <= 0.5 + 1e-12


def test_pure_pursuit_is_done_near_the_end() -> None:
    controller = PurePursuit(goal_tolerance=0.2)
    assert controller.done(1.85, 0.0, STRAIGHT) and not controller.done(1.75, 0.0, STRAIGHT)
    assert controller.command(1.85, 0.0, 0.0, STRAIGHT) == (0.0, 0.0)
    assert controller.target(1.0, 0.1, STRAIGHT) == pytest.approx((1.3, 0.0))
    assert controller.target(1.9, 0.0, STRAIGHT) == pytest.approx((2.0, 0.0))


def test_follow_path_reaches_a_planned_target_in_world_b() -> None:
    env = gym.make("roughnav/MaplessNav-v0", world="b")
    env.reset(seed=0)
    base = env.unwrapped
    state = base.robot.state()
    target = (-state.x, -state.y)  # the opposite corner; the straight line hits a cube
    assert base.arena.distance(*target) >= 0.3
    straight = np.array([(state.x, state.y), target])
    assert min_clearance(base.arena.distance, straight) < COLLISION_RANGE
    path = plan_rrt_star(base.arena.distance, BOUNDS, (state.x, state.y), target, CLEARANCE)
    assert path is not None
    result = follow_path(env, path, PurePursuit(), max_steps=300)
    env.close()
    assert result["reached"] and not result["collision"]
    assert math.dist(result["trajectory"][-1], target) < 0.2
    assert len(result["trajectory"]) == result["steps"] + 1
    assert result["time"] == pytest.approx(0.1 * result["steps"])
    assert result["driven_length"] >= math.dist((state.x, state.y), target) - 0.2 - 1e-9
    assert min_clearance(base.arena.distance, result["trajectory"]) > COLLISION_RANGE


def test_plan_and_follow_sequence_visits_targets_in_order_in_unseen1() -> None:
    env = gym.make("roughnav/MaplessNav-v0", world="unseen1")
    env.reset(seed=5)
    base = env.unwrapped
    rng = np.random.default_rng(11)
    targets = [base.arena.sample_free(rng, 0.3) for _ in range(3)]
    records = plan_and_follow_sequence(env, targets, seed=0)
    env.close()
    assert [r["target"] for r in records] == targets
    for record in records:
        assert record["reached"] and not record["collision"]
        assert math.dist(record["trajectory"][-1], record["target"]) < 0.2
        assert record["path"] is not None
        assert record["planned_length"] == pytest.approx(record["path"].length)
        np.testing.assert_allclose(record["path"].waypoints[0], record["trajectory"][0])
        assert record["planned_length"] >= math.dist(record["trajectory"][0], record["target"])
    straight = [np.array([r["trajectory"][0], r["target"]]) for r in records]
    assert min(min_clearance(base.arena.distance, line) for line in straight) < COLLISION_RANGE
    for before, after in itertools.pairwise(records):
        np.testing.assert_array_equal(before["trajectory"][-1], after["trajectory"][0])
