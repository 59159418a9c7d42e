"""gymnasium environments assembled from roughnav.sim parts, registered as ``roughnav/...-v0``.

``import roughnav`` registers them, so ``gymnasium.make("roughnav/FlatLidarNav-v0")`` works;
registering again (re-running a notebook cell) is a no-op. Entry points are named by string,
so registering imports neither PyBullet nor the env modules.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import gymnasium as gym


@dataclass(frozen=True)
class EnvPreset:
    """A registered env: its id, what it instantiates, and the keyword arguments it gets."""

    env_id: str
    entry_point: str
    max_episode_steps: int
    kwargs: dict[str, Any] = field(default_factory=dict)
    description: str = ""


PRESETS: tuple[EnvPreset, ...] = (
    EnvPreset(
        "roughnav/FlatLidarNav-v0",
        "roughnav.envs.presets:flat_lidar_nav",
        500,
        description="TurtleBot3-like kinematic diff drive, 6x6 m random arena, 24-beam lidar",
    ),
    EnvPreset(
        "roughnav/HuskyLidarNav-v0",
        "roughnav.envs.presets:husky_lidar_nav",
        500,
        description="Clearpath Husky with wheel-ground contact, 10x10 m arena, 20-beam lidar",
    ),
    EnvPreset(
        "roughnav/MaplessNav-v0",
        "roughnav.envs.mapless:MaplessNavEnv",
        250,
        {"world": "a"},
        "Yuan / Tai et al. mapless navigation: 4x4 m arena, 10 front ranges, polar target, "
        "previous action; world=a|b|unseen1|unseen2|moving",
    ),
    EnvPreset(
        "roughnav/ObjectSearch-v0",
        "roughnav.envs.object_search:ObjectSearchEnv",
        100,
        description="Lee & Yusuf target-object search: 6x6 m arena with static and moving "
        "obstacles, 24-beam laser, RGB-D object detector, 5 yaw-rate actions; 29-D state",
    ),
    EnvPreset(
        "roughnav/SkidSteerNav-v0",
        "roughnav.envs.skid_steer:SkidSteerNavEnv",
        500,
        {"world": "B"},
        "Junior et al. TD3 skid-steer navigation: Husky (PyBullet contact) or ICR / ideal "
        "kinematics; world=A (24x28 m) | B (20x20 m) | C (14x14 m); 24-D state, eq. 11",
    ),
    EnvPreset(
        "roughnav/RoughTerrainNav-v0",
        "roughnav.envs.rough:RoughTerrainNavEnv",
        500,
        description="Jaguar-4x4-sized vehicle on a 12.7 m heightfield at 80 % traversability; "
        "84x84 depth, 84x84 elevation map, orientation",
    ),
    EnvPreset(
        "roughnav/TerrainA3C-v0",
        "roughnav.envs.terrain_a3c:TerrainA3CEnv",
        600,
        description="Zhang et al. A3C rough-terrain navigation: Jaguar on a new 10x10 m "
        "heightfield each episode at 70-90 % traversability; 4 primitives, eq. 4, flips, "
        "stuck and time-out as terminal states",
    ),
    EnvPreset(
        "roughnav/OffRoadNav-v0",
        "roughnav.envs.offroad:OffRoadNavEnv",
        300,
        description="Manderson et al. off-road driving: a 1:5 buggy on a 20 m terrain of "
        "smooth, medium, rough and obstacle patches; 4 grey camera frames and the waypoint; "
        "steering at a fixed throttle; IMU-measured terrain classes",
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
