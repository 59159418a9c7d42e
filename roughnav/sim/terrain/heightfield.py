"""The :class:`Heightfield` grid and its compiled reads: bilinear heights, normals, elevation maps.

Also the argument checks shared by the terrain modules. The compiled kernels take plain
arrays; :func:`elevation_map` is the heightfield-level form of :func:`elevation_map_array`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Self

import numpy as np
from numba import njit
from pybullet_utils.bullet_client import BulletClient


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
