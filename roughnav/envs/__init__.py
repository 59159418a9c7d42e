"""gymnasium environments assembled from roughnav.sim parts, registered as ``roughnav/...-v0``.

``import roughnav`` registers them, so ``gymnasium.make("roughnav/FlatLidarNav-v0")`` works;
registering again (re-running a notebook cell) is a no-op.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass, field
from typing import Any

import gymnasium as gym

from roughnav.envs.base import GoalTask, PhysicsSpec
from roughnav.sim.arenas import ArenaSpec
from roughnav.sim.robots import DiffDrive, Husky
from roughnav.sim.sensors import Lidar2D


@dataclass(frozen=True)
class EnvPreset:
    """A registered env: its id, the class it instantiates and the parts it is given."""

    env_id: str
    entry_point: str
    max_episode_steps: int
    kwargs: dict[str, Any] = field(default_factory=dict)
    description: str = ""


PRESETS: tuple[EnvPreset, ...] = (
    EnvPreset(
        "roughnav/FlatLidarNav-v0",
        "roughnav.envs.flat:FlatNavEnv",
        500,
        {
            "arena": ArenaSpec(size_x=6.0, size_y=6.0, n_obstacles=6, size_range=(0.3, 0.8)),
            "robot": functools.partial(DiffDrive, v_max=0.5, omega_max=1.5),
            "lidar": functools.partial(Lidar2D, n_beams=24, max_range=3.5),
            # the kinematic robot needs no physics substeps: one step per 0.1 s control period
            "physics": PhysicsSpec(physics_hz=10.0, substeps=1),
        },
        "TurtleBot3-like kinematic diff drive, 6x6 m random arena, 24-beam 360 deg lidar",
    ),
    EnvPreset(
        "roughnav/HuskyLidarNav-v0",
        "roughnav.envs.flat:FlatNavEnv",
        500,
        {
            "arena": ArenaSpec(size_x=10.0, size_y=10.0, n_obstacles=8, size_range=(0.4, 1.2)),
            "robot": functools.partial(Husky, v_max=1.0, omega_max=1.0),
            "lidar": functools.partial(Lidar2D, n_beams=20, max_range=10.0, height=0.45),
            "task": GoalTask(
                goal_radius=0.5, min_goal_distance=2.0, collision_margin=0.05, stuck_steps=60
            ),
            # 120 Hz physics: the mean yaw rate stays within 6 % of 240 Hz at 2.7x less cost
            "physics": PhysicsSpec(physics_hz=120.0, substeps=6, solver_iterations=10),
        },
        "Clearpath Husky with wheel-ground contact (skid-steer), 10x10 m arena, 20-beam lidar",
    ),
    EnvPreset(
        "roughnav/RoughTerrainNav-v0",
        "roughnav.envs.rough:RoughTerrainNavEnv",
        500,
        {},
        "Jaguar-4x4-sized vehicle on a 12.7 m heightfield at 80 % traversability; 84x84 "
        "depth, 84x84 elevation map, orientation",
    ),
)


def register_envs() -> list[str]:
    """Register every preset with gymnasium; ids already registered are left alone."""
    for preset in PRESETS:
        if preset.env_id in gym.registry:
            continue
        gym.register(
            id=preset.env_id,
            entry_point=preset.entry_point,
            max_episode_steps=preset.max_episode_steps,
            kwargs=preset.kwargs,
        )
    return [p.env_id for p in PRESETS]


register_envs()
