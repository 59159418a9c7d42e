"""The generic registered envs, each a short composition of parts.

Paper presets live beside their paper's reward (e.g. :mod:`roughnav.envs.mapless`).
Registration names these functions by string, so importing roughnav does not import PyBullet.
"""

from __future__ import annotations

import functools
from typing import Any

from roughnav.envs.base import GoalTask, PhysicsSpec
from roughnav.envs.flat import FlatNavEnv
from roughnav.sim.arenas import ArenaSpec
from roughnav.sim.robots import DiffDrive, Husky
from roughnav.sim.sensors import Lidar2D


def flat_lidar_nav(**overrides: Any) -> FlatNavEnv:
    """TurtleBot3-like kinematic diff drive, 6x6 m random arena, 24-beam 360 degree lidar."""
    parts: dict[str, Any] = {
        "arena": ArenaSpec(size_x=6.0, size_y=6.0, n_obstacles=6, size_range=(0.3, 0.8)),
        "robot": functools.partial(DiffDrive, v_max=0.5, omega_max=1.5),
        "lidar": functools.partial(Lidar2D, n_beams=24, max_range=3.5),
        # the kinematic robot needs no physics substeps: one step per 0.1 s control period
        "physics": PhysicsSpec(physics_hz=10.0, substeps=1),
    }
    return FlatNavEnv(**{**parts, **overrides})


def husky_lidar_nav(**overrides: Any) -> FlatNavEnv:
    """Clearpath Husky with wheel-ground contact (skid-steer), 10x10 m arena, 20-beam lidar."""
    parts: dict[str, Any] = {
        "arena": ArenaSpec(size_x=10.0, size_y=10.0, n_obstacles=8, size_range=(0.4, 1.2)),
        "robot": functools.partial(Husky, v_max=1.0, omega_max=1.0),
        "lidar": functools.partial(Lidar2D, n_beams=20, max_range=10.0, height=0.45),
        "task": GoalTask(
            goal_radius=0.5, min_goal_distance=2.0, collision_margin=0.05, stuck_steps=60
        ),
        # 120 Hz physics: the mean yaw rate stays within 6 % of 240 Hz at 2.7x less cost
        "physics": PhysicsSpec(physics_hz=120.0, substeps=6, solver_iterations=10),
    }
    return FlatNavEnv(**{**parts, **overrides})
