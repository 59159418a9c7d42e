"""Sensing for off-road driving on classed ground (Manderson et al., hindsight paper).

* :class:`SampledWorld` -- a :class:`~roughnav.sim.world.World` that calls hooks every few
  physics steps inside a control period, so an IMU can be read at its own rate (60 Hz in the
  paper) while the controller acts once per window.
* :func:`rms_acceleration` and :class:`RoughnessLabeler` -- the paper's self-supervised label:
  the RMS linear acceleration over a window of IMU samples (Sec. III-C), cut by thresholds
  into smooth / medium / rough.
* :class:`GroundCamera` -- a forward camera whose grey image shows the ground's appearance:
  every pixel's ray is marched over the height array (:class:`~roughnav.sim.sensors.DepthCamera`
  with the compiled ray march) and takes the albedo of the terrain class it hits, times a
  fixed texture and a Lambert shading; the sky reads 1. The class is seen, never given.
* :class:`BumpSensor` -- the lidar used only as a bump sensor (Sec. III-C): a few short rays
  ahead of the bumper; an obstacle within reach is a collision.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence

import numpy as np
import pybullet
from scipy import ndimage

from roughnav.sim.robots import Robot
from roughnav.sim.sensors import DepthCamera
from roughnav.sim.terrain import ClassedTerrain, TerrainClass
from roughnav.sim.world import World

SampleHook = Callable[[], None]


class SampledWorld(World):
    """A world whose control period is split into windows of ``sample_every`` physics steps;
    after each window every sample hook is called (``substeps`` must be a multiple of
    ``sample_every``). Everything else is :class:`~roughnav.sim.world.World`'s."""

    def __init__(self, *, sample_every: int, **kwargs: object) -> None:
        super().__init__(**kwargs)  # type: ignore[arg-type]
        if not (isinstance(sample_every, int) and sample_every >= 1):
            raise ValueError(f"sample_every must be an int >= 1, got {sample_every!r}")
        if self.substeps % sample_every:
            raise ValueError(
                f"substeps ({self.substeps}) must be a multiple of sample_every ({sample_every})"
            )
        self.sample_every = sample_every
        self._hooks: list[SampleHook] = []

    def add_sample_hook(self, hook: SampleHook) -> None:
        """Call ``hook()`` after every ``sample_every`` physics steps."""
        self._hooks.append(hook)

    def clear(self) -> None:
        super().clear()
        self._hooks = []

    def step(self) -> None:
        dt = self.control_dt
        for callback in self._callbacks:
            callback(dt)
        cid = self.client_id
        chunk = self.sample_every * self.physics_dt
        for _ in range(self.substeps // self.sample_every):
            for _ in range(self.sample_every):
                pybullet.stepSimulation(physicsClientId=cid)
            self.time += chunk
            for hook in self._hooks:
                hook()


def rms_acceleration(samples: np.ndarray) -> float:
    """RMS linear acceleration (m/s²) of a window of accelerometer samples ``(n, 3)``: of its
    vertical (body z) axis, about the window's mean.

    The accelerometer reads specific force, gravity included; over a short window the
    vehicle's attitude hardly changes, so gravity is the window's mean. The paper says "RMS
    linear acceleration"; we take the vertical axis, which the ground's bumps shake, and leave
    out the lateral and longitudinal ones, which the steering and the throttle shake
    (measured while building the env: 75 % agreement with the generator's classes against
    72 % for all three axes).
    """
    a = np.asarray(samples, dtype=np.float64)
    if a.ndim != 2 or a.shape[1] != 3 or len(a) < 2:
        raise ValueError(f"samples: need shape (n >= 2, 3), got {a.shape}")
    z = a[:, 2]
    return float(np.sqrt(((z - z.mean()) ** 2).mean()))


class RoughnessLabeler:
    """Thresholds RMS acceleration into the roughness classes (Sec. III-C), and a bump into
    the obstacle class: ``label(rms, bumped)``.

    Args:
        thresholds: (smooth/medium, medium/rough) boundaries in m/s², increasing.
    """

    def __init__(self, thresholds: Sequence[float]) -> None:
        t = tuple(float(x) for x in thresholds)
        if len(t) != 2 or not 0.0 < t[0] < t[1]:
            raise ValueError(f"thresholds: need two increasing values > 0, got {thresholds!r}")
        self.thresholds = t

    def label(self, rms: float, bumped: bool = False) -> TerrainClass:
        """The class of one window: obstacle when bumped, else by the RMS's thresholds."""
        if bumped:
            return TerrainClass.OBSTACLE
        return TerrainClass(int(np.searchsorted(self.thresholds, rms, side="right")))


CLASS_ALBEDO = np.array([0.85, 0.62, 0.40, 0.15], dtype=np.float32)
"""Grey level of each :class:`~roughnav.sim.terrain.TerrainClass` in the camera (smooth ground
light like dry earth, rough ground darker like scrub, obstacles dark like rock): our choice; the
paper's camera sees real ground."""


class GroundCamera:
    """A forward grey camera over classed ground; ``observe(robot)`` -> ``(height, width)``
    float32 in [0, 1].

    Each pixel's ray is marched over the heightfield (``depth``, a
    :class:`~roughnav.sim.sensors.DepthCamera` whose ``raymarch`` is set by :meth:`attach`); its
    hit point takes ``CLASS_ALBEDO`` of the class there times a fixed texture (1 ± ``texture``,
    smooth noise of 0.2 m, one per terrain) times a Lambert term for a light from above; rays
    that reach ``far`` read 1 (sky). Other bodies are not seen.

    Args:
        depth: the ray-marched depth camera this image is made from.
        texture: amplitude of the ground texture (0 for flat class colours).
    """

    def __init__(self, depth: DepthCamera, texture: float = 0.15) -> None:
        if depth.raymarch is None:
            depth.raymarch = _unattached
        self.depth = depth
        self.texture = float(texture)
        self.shape = depth.shape
        self._terrain: ClassedTerrain | None = None
        self._albedo = np.zeros((1, 1), dtype=np.float32)
        self._normals = np.zeros((1, 1, 3), dtype=np.float32)
        h, w = depth.shape
        tan_v = math.tan(0.5 * depth.vfov)
        tan_u = tan_v * w / h
        self._v = (1.0 - 2.0 * (np.arange(h) + 0.5) / h)[:, None] * tan_v
        self._u = (2.0 * (np.arange(w) + 0.5) / w - 1.0)[None, :] * tan_u

    def attach(
        self, terrain: ClassedTerrain, raymarch: Callable[..., np.ndarray], rng: np.random.Generator
    ) -> None:
        """Look at ``terrain`` (its depth through ``raymarch``; its texture drawn from ``rng``)."""
        hf = terrain.heightfield
        self._terrain = terrain
        self.depth.raymarch = raymarch
        noise = ndimage.gaussian_filter(
            rng.standard_normal(hf.shape), 0.2 / hf.resolution, mode="wrap"
        )
        noise /= max(float(noise.std()), 1e-9)
        self._albedo = (CLASS_ALBEDO[terrain.class_map] * (1.0 + self.texture * noise)).astype(
            np.float32
        )
        gy, gx = np.gradient(hf.heights.astype(np.float64), hf.resolution)
        n = np.stack([-gx, -gy, np.ones_like(gx)], axis=-1)
        self._normals = (n / np.linalg.norm(n, axis=-1, keepdims=True)).astype(np.float32)

    def observe(self, robot: Robot) -> np.ndarray:
        """The grey image, row 0 at the top, column 0 on the left."""
        terrain = self._terrain
        if terrain is None:
            raise RuntimeError("GroundCamera: attach() a terrain first")
        depth = self.depth.observe(robot).astype(np.float64)
        eye, axes = self.depth.pose(robot)
        fwd, left, up = axes[:, 0], axes[:, 1], axes[:, 2]
        # the ray through a pixel is forward - u left + v up; z-depth d puts its hit at eye + d ray
        ray = fwd[None, None] - self._u[..., None] * left + self._v[..., None] * up
        hit = eye[None, None] + depth[..., None] * ray
        hf = terrain.heightfield
        ny, nx = terrain.class_map.shape
        i = np.clip(np.rint((hit[..., 0] - hf.origin[0]) / hf.resolution), 0, nx - 1).astype(int)
        j = np.clip(np.rint((hit[..., 1] - hf.origin[1]) / hf.resolution), 0, ny - 1).astype(int)
        shade = 0.55 + 0.45 * self._normals[j, i, 2]
        grey = self._albedo[j, i] * shade
        sky = depth >= self.depth.far - 1e-6
        return np.clip(np.where(sky, 1.0, grey), 0.0, 1.0).astype(np.float32)


def _unattached(*_: object) -> np.ndarray:
    raise RuntimeError("GroundCamera: attach() a terrain first")


class BumpSensor:
    """Short rays ahead of the bumper, parallel to the chassis: ``bumped(robot)`` is True when
    one of them hits something within ``reach`` (the paper's lidar, used only as a bump sensor).

    Args:
        reach: ray length beyond the bumper (m).
        front: distance of the bumper ahead of the base origin (m).
        height: ray height above the base origin (m), above the small bumps of rough ground.
        half_width: the rays span ±``half_width`` across the bumper (m); three rays.
    """

    def __init__(
        self,
        *,
        reach: float = 0.25,
        front: float = 0.4,
        height: float = 0.1,
        half_width: float = 0.15,
    ) -> None:
        if not reach > 0.0:
            raise ValueError(f"reach must be > 0, got {reach!r}")
        self.reach = float(reach)
        self._starts = np.array([[front, y, height] for y in (-half_width, 0.0, half_width)])
        self._ends = self._starts + np.array([reach, 0.0, 0.0])

    def bumped(self, robot: Robot) -> bool:
        pos, orn = pybullet.getBasePositionAndOrientation(
            robot.body_id, physicsClientId=robot.world.client_id
        )
        rot = np.array(pybullet.getMatrixFromQuaternion(orn)).reshape(3, 3)
        origin = np.asarray(pos)
        starts = origin + self._starts @ rot.T
        ends = origin + self._ends @ rot.T
        hits = pybullet.rayTestBatch(
            starts.tolist(), ends.tolist(), physicsClientId=robot.world.client_id
        )
        return any(h[0] >= 0 and h[0] != robot.body_id for h in hits)
