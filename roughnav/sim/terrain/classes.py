"""Terrain classes of increasing roughness and the classed off-road ground (hindsight paper)."""

from __future__ import annotations

import enum
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
from scipy import ndimage

from roughnav.sim.terrain.generation import TerrainSpec, _hills_and_valleys, _smooth_noise
from roughnav.sim.terrain.heightfield import Heightfield, _require_non_negative, _require_positive


class TerrainClass(enum.IntEnum):
    """Terrain labels of increasing roughness, 0 smooth to 3 obstacle (Manderson et al. III-A)."""

    SMOOTH = 0
    MEDIUM = 1
    ROUGH = 2
    OBSTACLE = 3


NOMINAL_ROUGHNESS_M: Mapping[TerrainClass, float] = {
    TerrainClass.SMOOTH: 0.0,
    TerrainClass.MEDIUM: 0.01,
    TerrainClass.ROUGH: 0.03,
    TerrainClass.OBSTACLE: 0.15,
}
"""RMS amplitude (m) of the small-scale bumps of each class.

The paper measures roughness as the RMS of IMU acceleration and states no geometry; these are
our choice for a 1:5-scale buggy (wheel radius about 8 cm). Obstacle patches are also raised
(see :func:`generate_classed_terrain`), so they are jagged boulders rather than rough ground.
"""

DEFAULT_CLASS_SHARES: Mapping[TerrainClass, float] = {
    TerrainClass.SMOOTH: 0.3286,
    TerrainClass.MEDIUM: 0.2242,
    TerrainClass.ROUGH: 0.4227,
    TerrainClass.OBSTACLE: 0.0245,
}
"""Area share of each class: the paper's Table I "random" row (ground met by random driving),
our proxy for the composition of its simulated world, which the paper does not state."""


def nominal_roughness(terrain_class: TerrainClass | int) -> float:
    """RMS bump amplitude in metres of a terrain class (:data:`NOMINAL_ROUGHNESS_M`)."""
    return NOMINAL_ROUGHNESS_M[TerrainClass(terrain_class)]


def class_shares(class_map: np.ndarray) -> dict[TerrainClass, float]:
    """Share of the samples in each class, in class order, summing to 1."""
    counts = np.bincount(np.asarray(class_map).ravel(), minlength=len(TerrainClass))
    return {c: float(counts[c] / counts.sum()) for c in TerrainClass}


def generate_class_map(
    shape: tuple[int, int],
    resolution: float,
    rng: np.random.Generator,
    shares: Mapping[TerrainClass, float] = DEFAULT_CLASS_SHARES,
    patch_scale_m: float = 1.5,
) -> np.ndarray:
    """Patches of terrain classes, ``int8`` ``(ny, nx)`` with the requested area shares.

    A smooth Gaussian random field of correlation length ``patch_scale_m`` is cut at its
    quantiles, smooth ground at its lows and obstacles at its highs, so classes come in
    patches that grade from smooth to rough, and the shares hold to one sample.
    """
    _require_positive("resolution", resolution)
    _require_positive("patch_scale_m", patch_scale_m)
    if set(shares) != set(TerrainClass) or any(not s >= 0 for s in shares.values()):
        raise ValueError(f"shares: need a share >= 0 for each of {[c.name for c in TerrainClass]}")
    total = sum(shares.values())
    _require_positive("sum of shares", total)
    field = _smooth_noise(shape, patch_scale_m / resolution, rng).ravel()
    bounds = np.round(np.cumsum([shares[c] / total for c in TerrainClass]) * field.size)
    ranks = np.empty(field.size, dtype=np.int64)
    ranks[np.argsort(field, kind="stable")] = np.arange(field.size)
    labels = np.searchsorted(bounds, ranks, side="right").astype(np.int8)
    return labels.reshape(shape)


def roughness_field(class_map: np.ndarray, resolution: float, blend_m: float = 0.2) -> np.ndarray:
    """Per-sample roughness (m) of a class map, blended over ``blend_m`` across class borders."""
    _require_positive("resolution", resolution)
    _require_non_negative("blend_m", blend_m)
    table = np.array([nominal_roughness(c) for c in TerrainClass])
    rough = table[np.asarray(class_map)]
    return ndimage.gaussian_filter(rough, blend_m / resolution, mode="nearest").astype(np.float32)


def local_roughness(hf: Heightfield, window_m: float = 0.5) -> np.ndarray:
    """Measured roughness: RMS of the heights minus their local mean over ``window_m``.

    This is the geometric stand-in for the paper's RMS IMU acceleration; on a classed terrain it
    follows :func:`roughness_field` (hills are removed by the local mean).
    """
    _require_positive("window_m", window_m)
    sigma = 0.5 * window_m / hf.resolution
    h = hf.heights.astype(np.float64)
    detail = h - ndimage.gaussian_filter(h, sigma, mode="nearest")
    return np.sqrt(ndimage.gaussian_filter(detail**2, sigma, mode="nearest")).astype(np.float32)


@dataclass(frozen=True, eq=False)
class ClassedTerrain:
    """A heightfield with the class map and roughness field it was generated from.

    Attributes:
        heightfield: the ground.
        class_map: :class:`TerrainClass` values, ``int8``, same grid as the heightfield.
        roughness: nominal roughness per sample in metres, same grid.
    """

    heightfield: Heightfield
    class_map: np.ndarray
    roughness: np.ndarray

    def class_at(self, x: float, y: float) -> TerrainClass:
        """Class of the sample nearest to world ``(x, y)`` (edge samples outside the grid)."""
        ny, nx = self.class_map.shape
        x0, y0 = self.heightfield.origin
        i = min(max(round((x - x0) / self.heightfield.resolution), 0), nx - 1)
        j = min(max(round((y - y0) / self.heightfield.resolution), 0), ny - 1)
        return TerrainClass(int(self.class_map[j, i]))

    def shares(self) -> dict[TerrainClass, float]:
        """Area share of each class (compare :data:`DEFAULT_CLASS_SHARES`)."""
        return class_shares(self.class_map)


def generate_classed_terrain(
    spec: TerrainSpec,
    rng: np.random.Generator,
    shares: Mapping[TerrainClass, float] = DEFAULT_CLASS_SHARES,
    patch_scale_m: float = 1.5,
    bump_scale_m: float = 0.1,
    obstacle_height_m: float = 0.4,
) -> ClassedTerrain:
    """Off-road ground whose local roughness follows a class map (Manderson et al. III-A).

    The base is the spec's hills, valleys and undulation (no rubble). On it lie bumps of
    correlation length ``bump_scale_m`` whose amplitude is :func:`roughness_field` of a map from
    :func:`generate_class_map`; obstacle patches are also raised by ``obstacle_height_m``, so
    they stand as jagged boulders with sheer sides that no wheeled robot can drive onto.
    """
    _require_non_negative("obstacle_height_m", obstacle_height_m)
    _require_positive("bump_scale_m", bump_scale_m)
    smooth = _hills_and_valleys(spec, rng)
    noise = spec.noise_amplitude * _smooth_noise(
        spec.shape, spec.noise_scale / spec.resolution, rng
    )
    class_map = generate_class_map(spec.shape, spec.resolution, rng, shares, patch_scale_m)
    roughness = roughness_field(class_map, spec.resolution)
    bumps = roughness * _smooth_noise(spec.shape, bump_scale_m / spec.resolution, rng)
    blocks = obstacle_height_m * (class_map == TerrainClass.OBSTACLE)
    heights = (smooth + noise + bumps + blocks).astype(np.float32)
    class_map.setflags(write=False)
    roughness.setflags(write=False)
    return ClassedTerrain(Heightfield.centred(heights, spec.resolution), class_map, roughness)
