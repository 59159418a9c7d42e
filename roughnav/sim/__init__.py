"""PyBullet building blocks: worlds, flat arenas, robots and sensors (no gymnasium in here).

An environment composes them: a :class:`World`, an :class:`Arena` (or a terrain from
:mod:`roughnav.sim.terrain`), a :class:`Robot` and a few sensors.
"""

from __future__ import annotations

from typing import Any

from roughnav.sim.quiet import native_output_silenced

with native_output_silenced():
    import pybullet  # noqa: F401  (first import prints its build time; the submodules reuse it)

from roughnav.sim.arenas import (
    Arena,
    ArenaSpec,
    Layout,
    MovingObstacle,
    MovingSpec,
    Obstacle,
    OccupancyGrid,
    generate_layout,
    named_layout,
)
from roughnav.sim.robots import (
    CarLike,
    DiffDrive,
    Husky,
    IcrKinematicModel,
    Jaguar4x4,
    KinematicSkidSteer,
    Robot,
    RobotState,
    estimate_icr_parameters,
)
from roughnav.sim.sensors import (
    DepthCamera,
    Detection,
    GeometricDetector,
    Imu,
    Lidar2D,
    ObjectDetector,
    Orientation,
    RgbCamera,
    sector_min,
    wrap_angle,
)
from roughnav.sim.world import World

__all__ = [
    "Arena",
    "ArenaSpec",
    "CarLike",
    "DepthCamera",
    "Detection",
    "DiffDrive",
    "GeometricDetector",
    "Heightfield",
    "Husky",
    "IcrKinematicModel",
    "Imu",
    "Jaguar4x4",
    "KinematicSkidSteer",
    "Layout",
    "Lidar2D",
    "MovingObstacle",
    "MovingSpec",
    "ObjectDetector",
    "Obstacle",
    "OccupancyGrid",
    "Orientation",
    "RgbCamera",
    "Robot",
    "RobotState",
    "World",
    "estimate_icr_parameters",
    "generate_layout",
    "named_layout",
    "sector_min",
    "wrap_angle",
]


def __getattr__(name: str) -> Any:
    """Import :class:`~roughnav.sim.terrain.Heightfield` on first use (numba compiles lazily)."""
    if name == "Heightfield":
        from roughnav.sim.terrain import Heightfield  # lazy: its numba kernels compile on import

        return Heightfield
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
