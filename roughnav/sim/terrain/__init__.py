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

Modules: ``heightfield`` (:class:`Heightfield`, its compiled reads, :func:`elevation_map`),
``raymarch`` (the compiled depth ray march), ``generation`` (A3C ground and traversability)
and ``classes`` (terrain classes and classed ground); import the names from this package.
"""

from __future__ import annotations

from roughnav.sim.terrain.classes import (
    DEFAULT_CLASS_SHARES,
    NOMINAL_ROUGHNESS_M,
    ClassedTerrain,
    TerrainClass,
    class_shares,
    generate_class_map,
    generate_classed_terrain,
    local_roughness,
    nominal_roughness,
    roughness_field,
)
from roughnav.sim.terrain.generation import (
    TerrainSpec,
    generate_terrain,
    generate_with_traversability,
    traversability_map,
    traversable_fraction,
)
from roughnav.sim.terrain.heightfield import Heightfield, elevation_map, elevation_map_array
from roughnav.sim.terrain.raymarch import raymarch_depth, raymarch_depth_array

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
