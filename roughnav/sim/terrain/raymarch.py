"""Depth images of a heightfield by a compiled (numba) ray march over its height array."""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from roughnav.sim.terrain.heightfield import Heightfield, _require_positive

_RAY_BLOCK = 8
"""Cells per side of the coarse max-height blocks the ray march skips over."""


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
