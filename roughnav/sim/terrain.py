"""Rough-terrain heightfields: generation, traversability, terrain classes and fast sensors.

Two papers of the workbook drive on generated ground:

* Zhang et al. (A3C over unknown rough terrain) train on 10 m x 10 m worlds with hills, valleys
  and irregular rubble piles whose traversable share is 70-90 % (Sec. IV, Table I). Build them
  with :func:`generate_terrain` and :func:`generate_with_traversability`.
* Manderson et al. (hindsight goal-conditioned off-road driving) label the ground with four
  classes of increasing roughness, smooth to obstacle (Sec. III-A, Table I). Build such ground
  with :func:`generate_classed_terrain`.

Conventions used throughout:

* A :class:`Heightfield` stores heights as a ``float32`` array of shape ``(ny, nx)``: row ``j``
  runs along world ``y`` and column ``i`` along world ``x``, so ``heights[j, i]`` is the height
  of the sample at ``x = origin[0] + i * resolution``, ``y = origin[1] + j * resolution``
  (``plt.imshow(heights, origin="lower", extent=hf.extent)`` draws it the right way up).
  Samples are grid vertices; heights between them are bilinear.
* Heights are metres above the ``z = 0`` datum (valleys are negative). Outside the grid,
  :meth:`Heightfield.height_at` and the elevation map repeat the edge samples, while the ray
  march (like PyBullet) sees no ground there.
* Depth images are z-depth: the distance along the camera's optical axis, clamped to
  ``[near, far]``, with ``far`` where the ray hits nothing.

The sensors (:func:`elevation_map`, :func:`raymarch_depth`) read the height array through
numba-compiled kernels instead of casting PyBullet rays; their ``*_array`` forms take plain
arrays so that sensor classes can use them as backends.
"""

from __future__ import annotations

import enum
import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Self

import numpy as np
from numba import njit
from pybullet_utils.bullet_client import BulletClient
from scipy import ndimage

__all__ = [
    "DEFAULT_CLASS_SHARES",
    "NOMINAL_ROUGHNESS_M",
    "ClassedTerrain",
    "Heightfield",
    "TerrainClass",
    "TerrainSpec",
    "class_shares",
    "elevation_map",
    "elevation_map_array",
    "generate_class_map",
    "generate_classed_terrain",
    "generate_terrain",
    "generate_with_traversability",
    "local_roughness",
    "nominal_roughness",
    "raymarch_depth",
    "raymarch_depth_array",
    "roughness_field",
    "traversability_map",
    "traversable_fraction",
]

_RAY_BLOCK = 8
"""Cells per side of the coarse max-height blocks the ray march skips over."""


def _require_positive(name: str, value: float) -> None:
    """Raise ``ValueError`` naming ``name`` unless ``value > 0``."""
    if not value > 0:
        raise ValueError(f"{name}: must be > 0, got {value!r}")


def _require_non_negative(name: str, value: float) -> None:
    """Raise ``ValueError`` naming ``name`` unless ``value >= 0``."""
    if not value >= 0:
        raise ValueError(f"{name}: must be >= 0, got {value!r}")


# --------------------------------------------------------------------------------------------
# Compiled kernels (plain arrays and floats only)
# --------------------------------------------------------------------------------------------


@njit(cache=True)
def _bilinear(
    heights: np.ndarray, x0: float, y0: float, inv_res: float, x: float, y: float
) -> float:
    """Bilinear height at world ``(x, y)``; points outside the grid take the edge value."""
    ny, nx = heights.shape
    fx = min(max((x - x0) * inv_res, 0.0), nx - 1.0)
    fy = min(max((y - y0) * inv_res, 0.0), ny - 1.0)
    i = min(int(fx), nx - 2)
    j = min(int(fy), ny - 2)
    tx = fx - i
    ty = fy - j
    low = heights[j, i] * (1.0 - tx) + heights[j, i + 1] * tx
    high = heights[j + 1, i] * (1.0 - tx) + heights[j + 1, i + 1] * tx
    return low * (1.0 - ty) + high * ty


@njit(cache=True)
def _sample_heights(
    heights: np.ndarray, x0: float, y0: float, resolution: float, xs: np.ndarray, ys: np.ndarray
) -> np.ndarray:
    """Bilinear heights at the 1-D point arrays ``xs``, ``ys``."""
    inv_res = 1.0 / resolution
    out = np.empty(xs.shape[0])
    for k in range(xs.shape[0]):
        out[k] = _bilinear(heights, x0, y0, inv_res, xs[k], ys[k])
    return out


@njit(cache=True)
def _sample_gradients(
    heights: np.ndarray, x0: float, y0: float, resolution: float, xs: np.ndarray, ys: np.ndarray
) -> np.ndarray:
    """Gradient ``(dh/dx, dh/dy)`` of the bilinear surface at each point, shape ``(n, 2)``."""
    ny, nx = heights.shape
    inv_res = 1.0 / resolution
    out = np.empty((xs.shape[0], 2))
    for k in range(xs.shape[0]):
        fx = min(max((xs[k] - x0) * inv_res, 0.0), nx - 1.0)
        fy = min(max((ys[k] - y0) * inv_res, 0.0), ny - 1.0)
        i = min(int(fx), nx - 2)
        j = min(int(fy), ny - 2)
        tx = fx - i
        ty = fy - j
        h00 = heights[j, i]
        h01 = heights[j, i + 1]
        h10 = heights[j + 1, i]
        h11 = heights[j + 1, i + 1]
        out[k, 0] = ((h01 - h00) * (1.0 - ty) + (h11 - h10) * ty) * inv_res
        out[k, 1] = ((h10 - h00) * (1.0 - tx) + (h11 - h01) * tx) * inv_res
    return out


@njit(cache=True)
def elevation_map_array(
    heights: np.ndarray,
    x0: float,
    y0: float,
    resolution: float,
    x: float,
    y: float,
    yaw: float,
    size_m: float,
    cells: int,
    z_ref: float,
) -> np.ndarray:
    """Robot-centred, heading-aligned elevation grid read from a height array (compiled).

    Plain-array form of :func:`elevation_map`; ``heights``, ``x0``, ``y0`` and ``resolution``
    are a :class:`Heightfield`'s ``heights``, ``origin`` and ``resolution``. Returns a
    ``float32`` array ``(cells, cells)`` of bilinear heights minus ``z_ref``; row 0 is the row
    farthest ahead of the robot and column 0 the leftmost, cell centres spaced
    ``size_m / cells`` apart around ``(x, y)``.
    """
    out = np.empty((cells, cells), dtype=np.float32)
    inv_res = 1.0 / resolution
    step = size_m / cells
    half = 0.5 * (cells - 1)
    c = math.cos(yaw)
    s = math.sin(yaw)
    for r in range(cells):
        ahead = (half - r) * step
        for q in range(cells):
            left = (half - q) * step
            wx = x + c * ahead - s * left
            wy = y + s * ahead + c * left
            out[r, q] = _bilinear(heights, x0, y0, inv_res, wx, wy) - z_ref
    return out


@njit(cache=True)
def _block_max(heights: np.ndarray, block: int) -> np.ndarray:
    """Max height of the bilinear surface over each group of ``block`` x ``block`` cells."""
    ny, nx = heights.shape
    out = np.full(((ny - 2) // block + 1, (nx - 2) // block + 1), -np.inf)
    for j in range(ny - 1):
        for i in range(nx - 1):
            top = max(heights[j, i], heights[j, i + 1], heights[j + 1, i], heights[j + 1, i + 1])
            out[j // block, i // block] = max(out[j // block, i // block], top)
    return out


@njit(cache=True)
def _slab(t0: float, t1: float, p: float, d: float, lo: float, hi: float) -> tuple[float, float]:
    """Clip the ray interval ``[t0, t1]`` to the slab ``lo <= p + t d <= hi``."""
    if abs(d) < 1e-12:
        if p < lo or p > hi:
            return 1.0, 0.0
        return t0, t1
    ta = (lo - p) / d
    tb = (hi - p) / d
    return max(t0, min(ta, tb)), min(t1, max(ta, tb))


@njit(cache=True)
def _dda_start(p: float, d: float, lo: float, size: float, index: int) -> tuple[int, float, float]:
    """Step direction, first boundary crossing and crossing interval of a 1-D DDA."""
    if d > 0.0:
        return 1, (lo + (index + 1) * size - p) / d, size / d
    if d < 0.0:
        return -1, (lo + index * size - p) / d, -size / d
    return 0, np.inf, np.inf


@njit(cache=True)
def _hit_in_cell(
    heights: np.ndarray,
    i: int,
    j: int,
    x0: float,
    y0: float,
    resolution: float,
    px: float,
    py: float,
    pz: float,
    dx: float,
    dy: float,
    dz: float,
    ta: float,
    tb: float,
) -> float:
    """First ``t`` in ``[ta, tb]`` where the ray meets cell ``(i, j)``'s bilinear patch, or -1.

    Along the ray the patch height is quadratic in ``t``, so the gap ``g(ta + s)`` is a
    quadratic ``q0 + q1 s + q2 s²`` solved in closed form: rays that only graze a peak between
    two samples are not missed.
    """
    h00 = heights[j, i]
    b_x = heights[j, i + 1] - h00
    b_y = heights[j + 1, i] - h00
    c = heights[j + 1, i + 1] - heights[j + 1, i] - b_x
    u = min(max((px + ta * dx - x0) / resolution - i, 0.0), 1.0)
    v = min(max((py + ta * dy - y0) / resolution - j, 0.0), 1.0)
    du = dx / resolution
    dv = dy / resolution
    q0 = pz + ta * dz - (h00 + b_x * u + b_y * v + c * u * v)
    if q0 <= 0.0:
        return ta
    q1 = dz - (b_x * du + b_y * dv + c * (u * dv + v * du))
    q2 = -c * du * dv
    span = tb - ta
    if abs(q2) * span < 1e-12 * (abs(q1) + 1e-12):
        s = -q0 / q1 if q1 < 0.0 else np.inf
        return ta + s if s <= span else -1.0
    disc = q1 * q1 - 4.0 * q2 * q0
    if disc < 0.0:
        return -1.0
    q = -0.5 * (q1 + math.copysign(math.sqrt(disc), q1))
    r1 = q / q2
    r2 = q0 / q if q != 0.0 else np.inf
    s = np.inf
    if 0.0 <= r1 <= span:
        s = r1
    if 0.0 <= r2 <= span and r2 < s:
        s = r2
    return ta + s if s <= span else -1.0


@njit(cache=True)
def _march_ray(
    heights: np.ndarray,
    x0: float,
    y0: float,
    resolution: float,
    bmax: np.ndarray,
    hmin: float,
    hmax: float,
    px: float,
    py: float,
    pz: float,
    dx: float,
    dy: float,
    dz: float,
    near: float,
    far: float,
) -> float:
    """First ``t`` in ``[near, far]`` where the ray ``p + t d`` meets the ground, else ``far``.

    The ray is clipped to the grid's box and height range, then walked by a 2-D DDA over the
    coarse blocks of ``bmax`` (block max heights): a block the ray passes above is skipped
    whole; in any other a second DDA visits the ray's cells and intersects each exactly.
    """
    ny, nx = heights.shape
    x1 = x0 + (nx - 1) * resolution
    y1 = y0 + (ny - 1) * resolution
    t0, t1 = _slab(near, far, px, dx, x0, x1)
    t0, t1 = _slab(t0, t1, py, dy, y0, y1)
    t0, t1 = _slab(t0, t1, pz, dz, hmin - 1e-6, hmax + 1e-6)
    if t0 > t1:
        return far

    bsize = _RAY_BLOCK * resolution
    nby, nbx = bmax.shape
    bx = min(max(int((px + t0 * dx - x0) / bsize), 0), nbx - 1)
    by = min(max(int((py + t0 * dy - y0) / bsize), 0), nby - 1)
    step_bx, tmax_bx, tdelta_bx = _dda_start(px, dx, x0, bsize, bx)
    step_by, tmax_by, tdelta_by = _dda_start(py, dy, y0, bsize, by)
    t = t0
    while True:
        t_exit = min(tmax_bx, tmax_by, t1)
        if min(pz + t * dz, pz + t_exit * dz) <= bmax[by, bx]:
            i_lo, i_hi = bx * _RAY_BLOCK, min((bx + 1) * _RAY_BLOCK, nx - 1) - 1
            j_lo, j_hi = by * _RAY_BLOCK, min((by + 1) * _RAY_BLOCK, ny - 1) - 1
            i = min(max(int((px + t * dx - x0) / resolution), i_lo), i_hi)
            j = min(max(int((py + t * dy - y0) / resolution), j_lo), j_hi)
            step_i, tmax_i, tdelta_i = _dda_start(px, dx, x0, resolution, i)
            step_j, tmax_j, tdelta_j = _dda_start(py, dy, y0, resolution, j)
            ta = t
            while True:
                tb = min(tmax_i, tmax_j, t_exit)
                hit = _hit_in_cell(
                    heights, i, j, x0, y0, resolution, px, py, pz, dx, dy, dz, ta, tb
                )
                if hit >= 0.0:
                    return hit
                if tb >= t_exit:
                    break
                if tmax_i < tmax_j:
                    i += step_i
                    tmax_i += tdelta_i
                else:
                    j += step_j
                    tmax_j += tdelta_j
                if i < i_lo or i > i_hi or j < j_lo or j > j_hi:
                    break
                ta = tb
        if t_exit >= t1:
            return far
        if tmax_bx < tmax_by:
            bx += step_bx
            tmax_bx += tdelta_bx
        else:
            by += step_by
            tmax_by += tdelta_by
        if bx < 0 or bx >= nbx or by < 0 or by >= nby:
            return far
        t = t_exit


@njit(cache=True)
def raymarch_depth_array(
    heights: np.ndarray,
    x0: float,
    y0: float,
    resolution: float,
    cam_pos: np.ndarray,
    cam_rot: np.ndarray,
    width: int,
    height: int,
    fov_deg: float,
    near: float,
    far: float,
) -> np.ndarray:
    """Metric z-depth image of a height array, ray-cast by compiled code.

    Plain-array form of :func:`raymarch_depth` (same arguments after the heightfield's
    ``heights``, ``origin`` = ``(x0, y0)`` and ``resolution``). Returns ``float32``
    ``(height, width)``.
    """
    bmax = _block_max(heights, _RAY_BLOCK)
    hmin = heights.min()
    hmax = heights.max()
    tan_v = math.tan(math.radians(fov_deg) * 0.5)
    tan_u = tan_v * width / height
    px, py, pz = cam_pos[0], cam_pos[1], cam_pos[2]
    out = np.empty((height, width), dtype=np.float32)
    for r in range(height):
        v = (1.0 - 2.0 * (r + 0.5) / height) * tan_v
        for q in range(width):
            u = (2.0 * (q + 0.5) / width - 1.0) * tan_u
            # forward + u * right + v * up, where right = -left = -cam_rot[:, 1]
            dx = cam_rot[0, 0] - u * cam_rot[0, 1] + v * cam_rot[0, 2]
            dy = cam_rot[1, 0] - u * cam_rot[1, 1] + v * cam_rot[1, 2]
            dz = cam_rot[2, 0] - u * cam_rot[2, 1] + v * cam_rot[2, 2]
            out[r, q] = _march_ray(
                heights, x0, y0, resolution, bmax, hmin, hmax, px, py, pz, dx, dy, dz, near, far
            )
    return out


# --------------------------------------------------------------------------------------------
# Heightfield
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class Heightfield:
    """A regular grid of ground heights (see the module docstring for the conventions).

    Attributes:
        heights: ``float32`` ``(ny, nx)``, row = y, column = x, metres; stored read-only.
        resolution: spacing of the samples in metres.
        origin: world ``(x, y)`` of sample ``heights[0, 0]``.
    """

    heights: np.ndarray
    resolution: float
    origin: tuple[float, float]

    def __post_init__(self) -> None:
        heights = np.array(self.heights, dtype=np.float32, order="C")
        if heights.ndim != 2 or min(heights.shape) < 2:
            raise ValueError(f"heights: must be a 2-D array of at least 2x2, got {heights.shape}")
        if not np.all(np.isfinite(heights)):
            raise ValueError("heights: must be finite")
        _require_positive("resolution", self.resolution)
        heights.setflags(write=False)
        object.__setattr__(self, "heights", heights)
        object.__setattr__(self, "resolution", float(self.resolution))
        object.__setattr__(self, "origin", (float(self.origin[0]), float(self.origin[1])))

    @classmethod
    def centred(cls, heights: np.ndarray, resolution: float) -> Self:
        """A heightfield whose grid is centred on the world origin."""
        ny, nx = np.shape(heights)
        return cls(
            heights, resolution, (-0.5 * (nx - 1) * resolution, -0.5 * (ny - 1) * resolution)
        )

    @classmethod
    def flat(cls, size_x: float, size_y: float, resolution: float, height: float = 0.0) -> Self:
        """A level heightfield of about ``size_x`` x ``size_y`` m centred on the origin."""
        shape = (_samples(size_y, resolution, "size_y"), _samples(size_x, resolution, "size_x"))
        return cls.centred(np.full(shape, height, dtype=np.float32), resolution)

    @property
    def shape(self) -> tuple[int, int]:
        """``(ny, nx)``: samples along y and along x."""
        return self.heights.shape

    @property
    def extent(self) -> tuple[float, float, float, float]:
        """``(x_min, x_max, y_min, y_max)`` of the samples, in metres."""
        ny, nx = self.shape
        x0, y0 = self.origin
        return (x0, x0 + (nx - 1) * self.resolution, y0, y0 + (ny - 1) * self.resolution)

    @property
    def xs(self) -> np.ndarray:
        """World x of each column."""
        return self.origin[0] + self.resolution * np.arange(self.shape[1])

    @property
    def ys(self) -> np.ndarray:
        """World y of each row."""
        return self.origin[1] + self.resolution * np.arange(self.shape[0])

    def height_at(self, x: float | np.ndarray, y: float | np.ndarray) -> float | np.ndarray:
        """Bilinear ground height at world ``(x, y)`` (scalars or broadcastable arrays)."""
        xs, ys = np.broadcast_arrays(
            np.asarray(x, dtype=np.float64), np.asarray(y, dtype=np.float64)
        )
        z = _sample_heights(self.heights, *self.origin, self.resolution, xs.ravel(), ys.ravel())
        return float(z[0]) if xs.ndim == 0 else z.reshape(xs.shape)

    def normal_at(self, x: float | np.ndarray, y: float | np.ndarray) -> np.ndarray:
        """Unit upward surface normal at world ``(x, y)``, shape ``(..., 3)``."""
        xs, ys = np.broadcast_arrays(
            np.asarray(x, dtype=np.float64), np.asarray(y, dtype=np.float64)
        )
        grad = _sample_gradients(
            self.heights, *self.origin, self.resolution, xs.ravel(), ys.ravel()
        )
        normal = np.column_stack([-grad, np.ones(len(grad))])
        normal /= np.linalg.norm(normal, axis=1, keepdims=True)
        return normal.reshape((*xs.shape, 3))

    def slope_at(self, x: float | np.ndarray, y: float | np.ndarray) -> float | np.ndarray:
        """Ground slope at world ``(x, y)`` in radians (0 on level ground)."""
        slope = np.arccos(np.clip(self.normal_at(x, y)[..., 2], -1.0, 1.0))
        return float(slope) if slope.ndim == 0 else slope

    def add_to(
        self, client: BulletClient, rgba: tuple[float, float, float, float] = (0.55, 0.5, 0.42, 1.0)
    ) -> int:
        """Create the heightfield as a static PyBullet body and return its body id.

        PyBullet centres a heightfield shape on its bounding box, mid-way between the lowest and
        highest sample, so the body is placed such that world ``z`` at ``(x, y)`` equals
        :meth:`height_at` (exactly at the samples; PyBullet splits each cell into two triangles,
        which differ from bilinear by at most a quarter of the cell's twist). The collision
        shape doubles as the visual, coloured ``rgba``; TinyRenderer draws it.
        """
        ny, nx = self.shape
        x_min, x_max, y_min, y_max = self.extent
        h_lo, h_hi = float(self.heights.min()), float(self.heights.max())
        shape = client.createCollisionShape(
            shapeType=client.GEOM_HEIGHTFIELD,
            meshScale=[self.resolution, self.resolution, 1.0],
            heightfieldData=self.heights.ravel().tolist(),
            numHeightfieldRows=nx,
            numHeightfieldColumns=ny,
        )
        body = client.createMultiBody(
            baseMass=0.0,
            baseCollisionShapeIndex=shape,
            basePosition=[0.5 * (x_min + x_max), 0.5 * (y_min + y_max), 0.5 * (h_lo + h_hi)],
        )
        client.changeVisualShape(body, -1, rgbaColor=list(rgba))
        return body


def _samples(size: float, resolution: float, name: str) -> int:
    """Number of grid samples spanning ``size`` metres at ``resolution`` (at least 2)."""
    _require_positive(name, size)
    _require_positive("resolution", resolution)
    return max(2, round(size / resolution) + 1)


# --------------------------------------------------------------------------------------------
# Generation: hills, valleys, rubble
# --------------------------------------------------------------------------------------------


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


# --------------------------------------------------------------------------------------------
# Terrain classes (hindsight / off-road paper)
# --------------------------------------------------------------------------------------------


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


# --------------------------------------------------------------------------------------------
# Sensors over the height array
# --------------------------------------------------------------------------------------------


def elevation_map(
    hf: Heightfield,
    x: float,
    y: float,
    yaw: float,
    size_m: float,
    cells: int,
    z_ref: float | None = None,
) -> np.ndarray:
    """Robot-centred, heading-aligned elevation map, ``float32`` ``(cells, cells)``.

    The grid covers ``size_m`` x ``size_m`` around the robot at ``(x, y)`` facing ``yaw``
    (radians, from world +x): row 0 is farthest ahead, column 0 leftmost, so the robot looks
    "up" the image. Values are bilinear ground heights minus ``z_ref``; by default ``z_ref`` is
    the ground height under the robot, so level ground reads 0 and a hill ahead is positive
    (pass the robot base's ``z`` to measure from the body instead). The A3C paper's map is a
    single-channel 84 x 84 array (Sec. III-C).
    """
    _require_positive("size_m", size_m)
    if cells < 1:
        raise ValueError(f"cells: must be >= 1, got {cells!r}")
    if z_ref is None:
        z_ref = hf.height_at(x, y)
    x0, y0 = hf.origin
    return elevation_map_array(
        hf.heights, x0, y0, hf.resolution, float(x), float(y), float(yaw), float(size_m),
        int(cells), float(z_ref),
    )  # fmt: skip


def raymarch_depth(
    hf: Heightfield,
    cam_pos: np.ndarray,
    cam_rot: np.ndarray,
    width: int,
    height: int,
    fov_deg: float,
    near: float,
    far: float,
) -> np.ndarray:
    """Depth image of the heightfield by a compiled ray march, ``float32`` ``(height, width)``.

    Args:
        hf: the ground.
        cam_pos: camera position in the world, ``(3,)``.
        cam_rot: camera orientation, ``(3, 3)``, columns = the camera's forward (optical axis),
            left and up axes in world coordinates; this is the body convention, so
            ``np.reshape(client.getMatrixFromQuaternion(q), (3, 3))`` of a forward-looking
            link can be passed as is.
        width: image columns (column 0 on the left).
        height: image rows (row 0 at the top).
        fov_deg: vertical field of view in degrees, as in ``computeProjectionMatrixFOV``;
            the horizontal one follows from ``width / height``.
        near: nearest depth; closer ground reads ``near``.
        far: farthest depth; rays that hit nothing, or nothing before ``far``, read ``far``.

    Returns z-depth (distance along the optical axis) through pixel centres, the convention of
    a linearised OpenGL depth buffer; only the ground is seen, not other bodies.
    """
    for name, value in (("width", width), ("height", height)):
        if value < 1:
            raise ValueError(f"{name}: must be >= 1, got {value!r}")
    if not 0.0 < fov_deg < 180.0:
        raise ValueError(f"fov_deg: must be in (0, 180), got {fov_deg!r}")
    _require_positive("near", near)
    if not far > near:
        raise ValueError(f"far: must be > near ({near!r}), got {far!r}")
    pos = np.ascontiguousarray(cam_pos, dtype=np.float64).reshape(3)
    rot = np.ascontiguousarray(cam_rot, dtype=np.float64).reshape(3, 3)
    x0, y0 = hf.origin
    return raymarch_depth_array(
        hf.heights, x0, y0, hf.resolution, pos, rot, int(width), int(height), float(fov_deg),
        float(near), float(far),
    )  # fmt: skip
