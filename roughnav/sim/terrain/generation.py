"""Generated rough ground (A3C paper): hills, valleys, rubble, and a target traversability."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy import ndimage

from roughnav.sim.terrain.heightfield import (
    Heightfield,
    _require_non_negative,
    _require_positive,
    _samples,
)


@dataclass(frozen=True)
class TerrainSpec:
    """What a generated terrain looks like; the random draw comes from the generator passed in.

    Defaults give a 10 m x 10 m world (the A3C paper's 100 m² training size, Sec. IV) with a
    few hills and valleys and rubble piles; the paper states no heights or counts, so those
    are our choice, sized for a Jaguar-4x4-class robot.

    Attributes:
        size_x: extent along x in metres.
        size_y: extent along y in metres.
        resolution: sample spacing in metres (the grid has ``round(size / resolution) + 1``
            samples a side).
        relief: peak height of a hill and depth of a valley in metres, before the random
            amplitude factor in ``[0.5, 1]``.
        n_hills: number of Gaussian hills.
        n_valleys: number of Gaussian valleys.
        hill_radius: standard deviation of a hill or valley in metres, before the random factor
            in ``[0.5, 1.5]``.
        rubble_density: rubble piles per square metre.
        rubble_pile_radius: standard deviation of the rock positions around a pile centre, m.
        rubble_rocks: rocks per pile.
        rubble_size: base radius of a rock in metres, before the random factor in ``[0.5, 1]``.
        rubble_height: height of a rock in metres, before the random factor in ``[0.5, 1]``.
        noise_amplitude: standard deviation of smooth ground undulation in metres.
        noise_scale: correlation length of that undulation in metres.
    """

    size_x: float = 10.0
    size_y: float = 10.0
    resolution: float = 0.1
    relief: float = 0.8
    n_hills: int = 6
    n_valleys: int = 3
    hill_radius: float = 1.2
    rubble_density: float = 0.04
    rubble_pile_radius: float = 0.5
    rubble_rocks: int = 25
    rubble_size: float = 0.25
    rubble_height: float = 0.2
    noise_amplitude: float = 0.02
    noise_scale: float = 0.5

    def __post_init__(self) -> None:
        for name in ("size_x", "size_y", "resolution", "hill_radius", "rubble_pile_radius"):
            _require_positive(name, getattr(self, name))
        for name in ("rubble_size", "noise_scale"):
            _require_positive(name, getattr(self, name))
        for name in ("relief", "rubble_density", "rubble_height", "noise_amplitude"):
            _require_non_negative(name, getattr(self, name))
        for name in ("n_hills", "n_valleys", "rubble_rocks"):
            value = getattr(self, name)
            if not isinstance(value, int | np.integer) or value < 0:
                raise ValueError(f"{name}: must be an integer >= 0, got {value!r}")

    @property
    def shape(self) -> tuple[int, int]:
        """``(ny, nx)`` of the generated height array."""
        return (
            _samples(self.size_y, self.resolution, "size_y"),
            _samples(self.size_x, self.resolution, "size_x"),
        )


def _grid(spec: TerrainSpec) -> tuple[np.ndarray, np.ndarray]:
    """World ``(X, Y)`` meshes of the centred sample grid."""
    ny, nx = spec.shape
    xs = (np.arange(nx) - 0.5 * (nx - 1)) * spec.resolution
    ys = (np.arange(ny) - 0.5 * (ny - 1)) * spec.resolution
    return np.meshgrid(xs, ys)


def _hills_and_valleys(spec: TerrainSpec, rng: np.random.Generator) -> np.ndarray:
    """Sum of Gaussian hills (positive) and valleys (negative) over the spec's grid."""
    gx, gy = _grid(spec)
    z = np.zeros_like(gx)
    signs = np.r_[np.ones(spec.n_hills), -np.ones(spec.n_valleys)]
    for sign in signs:
        cx = rng.uniform(gx.min(), gx.max())
        cy = rng.uniform(gy.min(), gy.max())
        sigma = spec.hill_radius * rng.uniform(0.5, 1.5)
        amplitude = sign * spec.relief * rng.uniform(0.5, 1.0)
        z += amplitude * np.exp(-((gx - cx) ** 2 + (gy - cy) ** 2) / (2.0 * sigma**2))
    return z


def _smooth_noise(
    shape: tuple[int, int], scale_cells: float, rng: np.random.Generator
) -> np.ndarray:
    """Zero-mean, unit-variance Gaussian random field with correlation length ``scale_cells``."""
    field = ndimage.gaussian_filter(rng.standard_normal(shape), scale_cells, mode="reflect")
    field -= field.mean()
    std = field.std()
    return field / std if std > 0 else field


def _rubble(spec: TerrainSpec, rng: np.random.Generator) -> np.ndarray:
    """Rubble piles: clusters of sharp conical rocks, overlapping rocks merged by their max."""
    ny, nx = spec.shape
    res = spec.resolution
    z = np.zeros((ny, nx))
    n_piles = rng.poisson(spec.rubble_density * spec.size_x * spec.size_y)
    for _ in range(n_piles):
        cx = rng.uniform(0, (nx - 1) * res)
        cy = rng.uniform(0, (ny - 1) * res)
        rocks = rng.normal((cx, cy), spec.rubble_pile_radius, size=(spec.rubble_rocks, 2))
        radii = spec.rubble_size * rng.uniform(0.5, 1.0, spec.rubble_rocks)
        tops = spec.rubble_height * rng.uniform(0.5, 1.0, spec.rubble_rocks)
        stretch = rng.uniform(0.6, 1.0, spec.rubble_rocks)
        angles = rng.uniform(0.0, np.pi, spec.rubble_rocks)
        for (rx, ry), radius, top, k, a in zip(rocks, radii, tops, stretch, angles, strict=True):
            i0, i1 = max(int((rx - radius) / res), 0), min(int((rx + radius) / res) + 2, nx)
            j0, j1 = max(int((ry - radius) / res), 0), min(int((ry + radius) / res) + 2, ny)
            if i0 >= i1 or j0 >= j1:
                continue
            lx, ly = np.meshgrid(np.arange(i0, i1) * res - rx, np.arange(j0, j1) * res - ry)
            u = lx * np.cos(a) + ly * np.sin(a)
            v = (-lx * np.sin(a) + ly * np.cos(a)) / k
            cone = top * np.clip(1.0 - np.hypot(u, v) / radius, 0.0, None)
            np.maximum(z[j0:j1, i0:i1], cone, out=z[j0:j1, i0:i1])
    return z


def generate_terrain(spec: TerrainSpec, rng: np.random.Generator) -> Heightfield:
    """Hills, valleys, smooth undulation and rubble piles, drawn from ``rng`` (A3C Sec. IV).

    The grid is centred on the world origin. Every random number comes from ``rng``, so the
    same spec and generator state give the same heights.
    """
    smooth = _hills_and_valleys(spec, rng)
    noise = spec.noise_amplitude * _smooth_noise(
        spec.shape, spec.noise_scale / spec.resolution, rng
    )
    rubble = _rubble(spec, rng)
    return Heightfield.centred((smooth + noise + rubble).astype(np.float32), spec.resolution)


# --------------------------------------------------------------------------------------------
# Traversability
# --------------------------------------------------------------------------------------------


def _slope_and_step(
    heights: np.ndarray, resolution: float, robot_footprint_m: float
) -> tuple[np.ndarray, np.ndarray]:
    """Per-sample ``tan(slope)`` and height range within the footprint window around it."""
    _require_positive("robot_footprint_m", robot_footprint_m)
    h = np.asarray(heights, dtype=np.float64)
    gy, gx = np.gradient(h, resolution)
    window = 2 * round(0.5 * robot_footprint_m / resolution) + 1
    step = ndimage.maximum_filter(h, window, mode="nearest") - ndimage.minimum_filter(
        h, window, mode="nearest"
    )
    return np.hypot(gx, gy), step


def _check_limits(max_slope_deg: float, max_step_m: float) -> None:
    """Validate the robot's climbing limits."""
    if not 0.0 < max_slope_deg < 90.0:
        raise ValueError(f"max_slope_deg: must be in (0, 90), got {max_slope_deg!r}")
    _require_positive("max_step_m", max_step_m)


def traversability_map(
    hf: Heightfield, max_slope_deg: float, max_step_m: float, robot_footprint_m: float = 0.5
) -> np.ndarray:
    """Which samples a robot with these climbing limits can stand on, ``bool`` ``(ny, nx)``.

    A sample is traversable when the local slope (central differences) is at most
    ``max_slope_deg`` and the height range (max minus min) within the square window of side
    ``robot_footprint_m`` centred on it is at most ``max_step_m``.
    """
    _check_limits(max_slope_deg, max_step_m)
    tan_slope, step = _slope_and_step(hf.heights, hf.resolution, robot_footprint_m)
    return (tan_slope <= math.tan(math.radians(max_slope_deg))) & (step <= max_step_m)


def traversable_fraction(
    hf: Heightfield, max_slope_deg: float, max_step_m: float, robot_footprint_m: float = 0.5
) -> float:
    """Share of samples that :func:`traversability_map` marks traversable, in ``[0, 1]``."""
    return float(traversability_map(hf, max_slope_deg, max_step_m, robot_footprint_m).mean())


def generate_with_traversability(
    spec: TerrainSpec,
    target_fraction: float,
    rng: np.random.Generator,
    max_slope_deg: float,
    max_step_m: float,
    robot_footprint_m: float = 0.5,
) -> Heightfield:
    """A terrain from ``spec`` whose traversable fraction equals ``target_fraction``.

    The A3C paper trains at 70-90 % traversability and tests at 80, 85 and 90 % (Table I).
    One terrain is drawn with :func:`generate_terrain`, then all its heights are scaled by one
    factor: slope and step height grow linearly with it, so each sample stays traversable up
    to its own critical factor, and the factor is set between the critical factors that put
    exactly ``round(target_fraction * n)`` samples on the traversable side. This is the
    closed-form answer a bisection on the relief scale converges to; the spec fixes the shape
    of the ground, the target fixes its overall height.
    """
    if not 0.0 < target_fraction < 1.0:
        raise ValueError(f"target_fraction: must be in (0, 1), got {target_fraction!r}")
    _check_limits(max_slope_deg, max_step_m)
    base = generate_terrain(spec, rng)
    tan_slope, step = _slope_and_step(base.heights, base.resolution, robot_footprint_m)
    with np.errstate(divide="ignore"):
        critical = np.minimum(
            math.tan(math.radians(max_slope_deg)) / tan_slope, max_step_m / step
        ).ravel()
    critical.sort()
    n = critical.size
    blocked = min(max(n - round(target_fraction * n), 1), n - 1)
    low, high = critical[blocked - 1], critical[blocked]
    if not np.isfinite(high):
        raise ValueError(
            "target_fraction: this spec gives ground too flat to block "
            f"{1 - target_fraction:.0%} of it; raise relief, rubble or noise"
        )
    scale = 0.5 * (low + high) if np.isfinite(low) else high
    return Heightfield(base.heights * np.float32(scale), base.resolution, base.origin)
