"""Robot-mounted sensors: 2-D lidar, depth and RGB cameras, orientation, IMU, object detector.

Each sensor is a small object configured by its constructor, with ``observe(robot, ...)``
returning a NumPy array (or a dataclass for multi-part outputs) and ``low`` / ``high`` /
``shape`` / ``dtype`` describing that array, so an environment can build its observation
space from them. Mounting positions are in the robot's body frame (x forward, y left) with
heights above flat ground when the robot rests on it. Noise comes only from the
``np.random.Generator`` in a sensor's ``rng`` attribute; an environment should assign its
own ``np_random`` to it on every ``reset`` so that a seed fixes the rollout.

Rays are cast with :data:`~roughnav.sim.robots.RAY_MASK`, so no sensor sees the robot that
carries it; cameras hide the robot's visual shapes while they render.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Protocol, runtime_checkable

import numpy as np
import pybullet

from roughnav.sim.robots import RAY_MASK, Robot

__all__ = [
    "ColourDetector",
    "DepthBackend",
    "DepthCamera",
    "Detection",
    "GeometricDetector",
    "Imu",
    "Lidar2D",
    "ObjectDetector",
    "Orientation",
    "RgbCamera",
    "sector_min",
    "wrap_angle",
]


def wrap_angle(angle: float) -> float:
    """Wrap an angle (rad) to (-pi, pi]."""
    return math.pi - (math.pi - angle) % (2.0 * math.pi)


def sector_min(ranges: np.ndarray, n_sectors: int) -> np.ndarray:
    """Reduce a scan to ``n_sectors`` contiguous sectors, each the minimum of its beams.

    Sectors hold ``len(ranges) // n_sectors`` or one more beams, in beam order; e.g. a 360°
    scan to the 20 readings of Júnior et al. (TD3 paper, Sec. III-B).
    """
    n = len(ranges)
    if not 1 <= n_sectors <= n:
        raise ValueError(f"n_sectors must be in [1, {n}] for {n} beams, got {n_sectors!r}")
    return np.minimum.reduceat(ranges, (np.arange(n_sectors) * n) // n_sectors)


def _require_rng(rng: np.random.Generator | None, sensor: str) -> np.random.Generator:
    """Return ``rng``, or fail with a message saying how to provide one."""
    if rng is None:
        raise RuntimeError(f"{sensor} has noise_std > 0 but no rng: set {sensor}.rng first")
    return rng


def _base_pose(robot: Robot) -> tuple[np.ndarray, np.ndarray]:
    """World position (3,) and rotation matrix (3, 3) of the robot's base frame."""
    pos, orn = pybullet.getBasePositionAndOrientation(
        robot.body_id, physicsClientId=robot.world.client_id
    )
    rotation = np.array(pybullet.getMatrixFromQuaternion(orn)).reshape(3, 3)
    return np.array(pos), rotation


class Lidar2D:
    """A planar scanning range finder: one ``rayTestBatch`` per observation.

    Beams fan out in the body's x-y plane from the mounting point; with a full circle
    (``fov = 2 pi``) beam i points at -pi + 2 pi i / n (beam 0 straight back), otherwise the
    beams span [-fov / 2, fov / 2] with both edges included. The ray table is built once per
    robot, in the body frame, and PyBullet transforms it by the body's pose, so the scan
    tilts with the body. A beam that hits nothing reads ``max_range``; Gaussian noise of
    ``noise_std`` is added to the others; all readings are clipped to [min_range, max_range].

    Args:
        n_beams: number of beams.
        fov: angular field of view (rad), at most 2 pi.
        min_range: smallest reported range (m).
        max_range: ray length and largest reported range (m).
        noise_std: standard deviation of the range noise (m).
        height: mounting height above flat ground (m).
        x_offset: mounting position ahead of the base origin (m).
        rng: noise generator (required when ``noise_std > 0``).
    """

    def __init__(
        self,
        *,
        n_beams: int = 24,
        fov: float = 2.0 * math.pi,
        min_range: float = 0.12,
        max_range: float = 3.5,
        noise_std: float = 0.0,
        height: float = 0.2,
        x_offset: float = 0.0,
        rng: np.random.Generator | None = None,
    ) -> None:
        if not (isinstance(n_beams, int) and n_beams >= 1):
            raise ValueError(f"n_beams must be an int >= 1, got {n_beams!r}")
        if not 0.0 < fov <= 2.0 * math.pi + 1e-9:
            raise ValueError(f"fov must be in (0, 2 pi], got {fov!r}")
        if not 0.0 <= min_range < max_range:
            raise ValueError(f"need 0 <= min_range < max_range, got {min_range!r}, {max_range!r}")
        if noise_std < 0.0:
            raise ValueError(f"noise_std must be >= 0, got {noise_std!r}")
        self.n_beams = n_beams
        self.fov = float(fov)
        self.min_range = float(min_range)
        self.max_range = float(max_range)
        self.noise_std = float(noise_std)
        self.height = float(height)
        self.x_offset = float(x_offset)
        self.rng = rng
        if self.fov >= 2.0 * math.pi - 1e-9:
            self.angles = -math.pi + 2.0 * math.pi * np.arange(n_beams) / n_beams
        elif n_beams == 1:
            self.angles = np.zeros(1)
        else:
            self.angles = np.linspace(-0.5 * self.fov, 0.5 * self.fov, n_beams)
        self.shape = (n_beams,)
        self.dtype = np.float32
        self.low = np.full(self.shape, self.min_range, dtype=np.float32)
        self.high = np.full(self.shape, self.max_range, dtype=np.float32)
        self._rays_for: Robot | None = None
        self._rays: tuple[list[list[float]], list[list[float]]] = ([], [])

    def ray_table(self, robot: Robot) -> tuple[list[list[float]], list[list[float]]]:
        """Ray start and end points in the robot's base frame, rebuilt when the robot changes."""
        if robot is not self._rays_for:
            z = self.height - robot.base_height
            start = [self.x_offset, 0.0, z]
            ends = np.stack(
                [
                    self.x_offset + self.max_range * np.cos(self.angles),
                    self.max_range * np.sin(self.angles),
                    np.full(self.n_beams, z),
                ],
                axis=1,
            )
            self._rays_for, self._rays = robot, ([start] * self.n_beams, ends.tolist())
        return self._rays

    def observe(self, robot: Robot) -> np.ndarray:
        """Ranges (m) of all beams, float32, in beam order."""
        starts, ends = self.ray_table(robot)
        hits = pybullet.rayTestBatch(
            starts,
            ends,
            parentObjectUniqueId=robot.body_id,
            parentLinkIndex=-1,
            numThreads=1,
            collisionFilterMask=RAY_MASK,
            physicsClientId=robot.world.client_id,
        )
        ranges = np.fromiter((h[2] for h in hits), dtype=np.float64, count=self.n_beams)
        ranges *= self.max_range
        if self.noise_std > 0.0:
            noise = _require_rng(self.rng, "Lidar2D").normal(0.0, self.noise_std, self.n_beams)
            ranges += np.where(ranges < self.max_range, noise, 0.0)
        np.clip(ranges, self.min_range, self.max_range, out=ranges)
        return ranges.astype(np.float32)


class DepthBackend(Protocol):
    """A renderer a :class:`DepthCamera` can use instead of TinyRenderer.

    Called with the camera position (3,), its axes (3, 3; columns forward, left, up in the
    world frame), the image size, the vertical field of view in degrees and the depth range;
    returns a z-depth image (distance along the optical axis through pixel centres), shape
    (height, width), ``far`` where nothing is hit. The compiled height-array ray march of
    :mod:`roughnav.sim.terrain` fits: ``functools.partial(raymarch_depth, heightfield)``.
    """

    def __call__(
        self,
        cam_pos: np.ndarray,
        cam_rot: np.ndarray,
        width: int,
        height: int,
        fov_deg: float,
        near: float,
        far: float,
    ) -> np.ndarray: ...


class _Camera:
    """A pinhole camera mounted on a robot, rendered with TinyRenderer.

    ``mount`` is (x, y, height above ground) in the body frame; ``pitch`` tilts the optical
    axis down (rad). The vertical field of view follows from ``hfov`` and the aspect ratio.
    """

    def __init__(
        self,
        *,
        width: int,
        height: int,
        hfov: float,
        near: float,
        far: float,
        mount: Sequence[float],
        pitch: float,
        hide_robot: bool,
    ) -> None:
        if not (isinstance(width, int) and isinstance(height, int) and width > 0 and height > 0):
            raise ValueError(f"width and height must be positive ints, got {width!r}, {height!r}")
        if not 0.0 < hfov < math.pi:
            raise ValueError(f"hfov must be in (0, pi), got {hfov!r}")
        if not 0.0 < near < far:
            raise ValueError(f"need 0 < near < far, got {near!r}, {far!r}")
        self.width, self.height = width, height
        self.hfov = float(hfov)
        self.vfov = 2.0 * math.atan(math.tan(0.5 * hfov) * height / width)
        self.near, self.far = float(near), float(far)
        self.mount = tuple(float(m) for m in mount)
        self.pitch = float(pitch)
        self.hide_robot = hide_robot
        cp, sp = math.cos(self.pitch), math.sin(self.pitch)
        self._forward = np.array([cp, 0.0, -sp])
        self._up = np.array([sp, 0.0, cp])
        self._projection = pybullet.computeProjectionMatrixFOV(
            fov=math.degrees(self.vfov), aspect=width / height, nearVal=self.near, farVal=self.far
        )

    def pose(self, robot: Robot) -> tuple[np.ndarray, np.ndarray]:
        """Camera position (3,) and axes (3, 3): columns forward, left, up, in the world frame."""
        base, rotation = _base_pose(robot)
        local = np.array([self.mount[0], self.mount[1], self.mount[2] - robot.base_height])
        forward, up = rotation @ self._forward, rotation @ self._up
        return base + rotation @ local, np.stack([forward, np.cross(up, forward), up], axis=1)

    def _render(self, robot: Robot) -> tuple[np.ndarray, np.ndarray]:
        """TinyRenderer RGBA (H, W, 4) and z-buffer (H, W) from the robot's camera."""
        eye, axes = self.pose(robot)
        cid = robot.world.client_id
        view = pybullet.computeViewMatrix(
            cameraEyePosition=eye.tolist(),
            cameraTargetPosition=(eye + axes[:, 0]).tolist(),
            cameraUpVector=axes[:, 2].tolist(),
            physicsClientId=cid,
        )
        if self.hide_robot:
            robot.set_visible(False)
        try:
            _, _, rgba, zbuffer, _ = pybullet.getCameraImage(
                self.width,
                self.height,
                viewMatrix=view,
                projectionMatrix=self._projection,
                renderer=pybullet.ER_TINY_RENDERER,
                flags=pybullet.ER_NO_SEGMENTATION_MASK,
                physicsClientId=cid,
            )
        finally:
            if self.hide_robot:
                robot.set_visible(True)
        shape = (self.height, self.width)
        return np.reshape(rgba, (*shape, 4)), np.reshape(zbuffer, shape)


class DepthCamera(_Camera):
    """Metric depth image (distance along the optical axis), float32, shape (H, W).

    By default rendered with TinyRenderer and linearised from its z-buffer,
    depth = far near / (far - (far - near) z); pixels that see nothing read ``far``. A
    ``raymarch`` backend (see :class:`DepthBackend`) replaces TinyRenderer, e.g. a compiled
    ray march over a terrain's height array. Gaussian noise of ``noise_std`` (m) is
    optional; values are clipped to [near, far].

    Args:
        width, height: image size in pixels (the A3C paper downsamples to 84 x 84).
        hfov: horizontal field of view (rad).
        near, far: depth range (m).
        mount: (x, y, height above ground) of the camera in the body frame (m).
        pitch: downward tilt of the optical axis (rad).
        noise_std: standard deviation of the depth noise (m).
        raymarch: optional ray-casting backend replacing TinyRenderer.
        hide_robot: hide the carrying robot's visuals while rendering.
        rng: noise generator (required when ``noise_std > 0``).
    """

    def __init__(
        self,
        *,
        width: int = 84,
        height: int = 84,
        hfov: float = math.radians(60.0),
        near: float = 0.1,
        far: float = 10.0,
        mount: Sequence[float] = (0.0, 0.0, 0.4),
        pitch: float = 0.0,
        noise_std: float = 0.0,
        raymarch: DepthBackend | None = None,
        hide_robot: bool = True,
        rng: np.random.Generator | None = None,
    ) -> None:
        super().__init__(
            width=width,
            height=height,
            hfov=hfov,
            near=near,
            far=far,
            mount=mount,
            pitch=pitch,
            hide_robot=hide_robot,
        )
        self.noise_std = float(noise_std)
        self.raymarch = raymarch
        self.rng = rng
        self.shape = (height, width)
        self.dtype = np.float32
        self.low = np.full(self.shape, self.near, dtype=np.float32)
        self.high = np.full(self.shape, self.far, dtype=np.float32)

    def observe(self, robot: Robot) -> np.ndarray:
        """Depth image (m), float32, shape (height, width)."""
        if self.raymarch is None:
            _, zbuffer = self._render(robot)
            near, far = self.near, self.far
            depth = far * near / (far - (far - near) * np.asarray(zbuffer, dtype=np.float64))
        else:
            eye, axes = self.pose(robot)
            depth = np.asarray(
                self.raymarch(
                    eye,
                    axes,
                    self.width,
                    self.height,
                    math.degrees(self.vfov),
                    self.near,
                    self.far,
                ),
                dtype=np.float64,
            )
        if self.noise_std > 0.0:
            depth = depth + _require_rng(self.rng, "DepthCamera").normal(
                0.0, self.noise_std, self.shape
            )
        return np.clip(depth, self.near, self.far).astype(np.float32)


class RgbCamera(_Camera):
    """Colour image, uint8, shape (H, W, 3), rendered with TinyRenderer.

    Args:
        width, height: image size in pixels.
        hfov: horizontal field of view (rad).
        near, far: clipping planes (m).
        mount: (x, y, height above ground) of the camera in the body frame (m).
        pitch: downward tilt of the optical axis (rad).
        hide_robot: hide the carrying robot's visuals while rendering.
    """

    def __init__(
        self,
        *,
        width: int = 84,
        height: int = 84,
        hfov: float = math.radians(60.0),
        near: float = 0.05,
        far: float = 20.0,
        mount: Sequence[float] = (0.0, 0.0, 0.4),
        pitch: float = 0.0,
        hide_robot: bool = True,
    ) -> None:
        super().__init__(
            width=width,
            height=height,
            hfov=hfov,
            near=near,
            far=far,
            mount=mount,
            pitch=pitch,
            hide_robot=hide_robot,
        )
        self.shape = (height, width, 3)
        self.dtype = np.uint8
        self.low = np.zeros(self.shape, dtype=np.uint8)
        self.high = np.full(self.shape, 255, dtype=np.uint8)

    def observe(self, robot: Robot) -> np.ndarray:
        """RGB image, uint8, shape (height, width, 3)."""
        rgba, _ = self._render(robot)
        return np.ascontiguousarray(rgba[:, :, :3], dtype=np.uint8)


class Orientation:
    """Roll, pitch and heading to a goal: (α, β, γ) of Zhang et al. (A3C paper, Sec. III-B).

    ``observe(robot, goal)`` returns float32 [roll, pitch, heading], where heading is the
    angle from the robot's forward axis to the direction of the goal, counter-clockwise
    positive (goal to the left), wrapped to (-pi, pi].
    """

    def __init__(self) -> None:
        self.shape = (3,)
        self.dtype = np.float32
        self.low = np.array([-math.pi, -0.5 * math.pi, -math.pi], dtype=np.float32)
        self.high = np.array([math.pi, 0.5 * math.pi, math.pi], dtype=np.float32)

    def observe(self, robot: Robot, goal: Sequence[float]) -> np.ndarray:
        """[roll, pitch, heading to ``goal`` (x, y)] in rad, float32."""
        s = robot.state()
        heading = wrap_angle(math.atan2(goal[1] - s.y, goal[0] - s.x) - s.yaw)
        return np.array([s.roll, s.pitch, heading], dtype=np.float32)


class Imu:
    """Accelerometer: specific force in the body frame, sampled at ``rate_hz``.

    Like a real accelerometer it measures acceleration minus gravity, so a robot at rest on
    flat ground reads (0, 0, +g). Acceleration is the finite difference of the base's linear
    velocity between samples; between samples the last reading is held. Samples are taken
    only when :meth:`observe` is called, so the effective rate is at most the call rate. The
    first reading after :meth:`reset` assumes zero acceleration.

    Args:
        rate_hz: sampling rate (Hz).
        noise_std: standard deviation of the noise on each axis (m/s²).
        max_accel: measurement range; readings are clipped to ±max_accel (m/s²).
        rng: noise generator (required when ``noise_std > 0``).
    """

    def __init__(
        self,
        *,
        rate_hz: float = 50.0,
        noise_std: float = 0.0,
        max_accel: float = 8.0 * 9.81,
        rng: np.random.Generator | None = None,
    ) -> None:
        if not rate_hz > 0.0:
            raise ValueError(f"rate_hz must be > 0, got {rate_hz!r}")
        self.period = 1.0 / float(rate_hz)
        self.noise_std = float(noise_std)
        self.max_accel = float(max_accel)
        self.rng = rng
        self.shape = (3,)
        self.dtype = np.float32
        self.low = np.full(self.shape, -self.max_accel, dtype=np.float32)
        self.high = np.full(self.shape, self.max_accel, dtype=np.float32)
        self.reset()

    def reset(self) -> None:
        """Forget the velocity history (call when the robot is placed anew)."""
        self._last_time: float | None = None
        self._last_velocity = np.zeros(3)
        self._reading = np.zeros(3, dtype=np.float32)

    def observe(self, robot: Robot) -> np.ndarray:
        """Specific force (m/s²) on the body x, y, z axes, float32."""
        now = robot.world.time
        if self._last_time is not None and now - self._last_time < self.period - 1e-9:
            return self._reading.copy()
        velocity = np.array(robot.state().lin_vel)
        if self._last_time is None or now <= self._last_time:
            acceleration = np.zeros(3)
        else:
            acceleration = (velocity - self._last_velocity) / (now - self._last_time)
        self._last_time, self._last_velocity = now, velocity
        _, rotation = _base_pose(robot)
        acceleration[2] += robot.world.gravity
        reading = rotation.T @ acceleration
        if self.noise_std > 0.0:
            reading += _require_rng(self.rng, "Imu").normal(0.0, self.noise_std, 3)
        self._reading = np.clip(reading, -self.max_accel, self.max_accel).astype(np.float32)
        return self._reading.copy()


@dataclass(frozen=True)
class Detection:
    """Output of an :class:`ObjectDetector`.

    Attributes:
        confidence: detection confidence in [0, 1]; 0 when the object is not seen.
        position: object position (x forward, y left, z up) in the robot's base frame (m),
            or None when not seen.
    """

    confidence: float
    position: tuple[float, float, float] | None


@runtime_checkable
class ObjectDetector(Protocol):
    """Anything that reports whether, and how surely, a robot sees a target object."""

    def detect(self, robot: Robot, target: int) -> Detection:
        """Detect the body ``target`` from ``robot``."""
        ...


class GeometricDetector:
    """Stand-in for a learned detector on an RGB-D camera, from geometry alone.

    Lee & Yusuf (DQN object-search paper) run SSD MobileNet V2 on an RGB-D camera; here the
    target is seen when its base position is within ``hfov`` / 2 of the camera's forward axis
    (horizontally), between ``min_range`` and ``max_range`` from the camera, and one ray from
    the camera to it hits the target or nothing else first. Its confidence then is

        c = clip((1 - δ²) (1 - 0.5 β²) + ε, 0, 1),
        δ = (d - min_range) / (max_range - min_range),  β = bearing / (hfov / 2),

    with ε ~ N(0, noise_std²): 1 up close on the optical axis, falling with distance d and
    with bearing off-axis (to half at the image edge). Outside the FOV or range, or
    occluded, the confidence is 0 and the position None.

    Args:
        hfov: horizontal field of view (rad).
        min_range, max_range: range of the depth camera (m).
        noise_std: standard deviation of the confidence noise.
        mount: (x, y, height above ground) of the camera in the body frame (m).
        rng: noise generator (required when ``noise_std > 0``).
    """

    def __init__(
        self,
        *,
        hfov: float = math.radians(90.0),
        min_range: float = 0.5,
        max_range: float = 5.0,
        noise_std: float = 0.0,
        mount: Sequence[float] = (0.0, 0.0, 0.3),
        rng: np.random.Generator | None = None,
    ) -> None:
        if not 0.0 < hfov < 2.0 * math.pi:
            raise ValueError(f"hfov must be in (0, 2 pi), got {hfov!r}")
        if not 0.0 <= min_range < max_range:
            raise ValueError(f"need 0 <= min_range < max_range, got {min_range!r}, {max_range!r}")
        self.hfov = float(hfov)
        self.min_range = float(min_range)
        self.max_range = float(max_range)
        self.noise_std = float(noise_std)
        self.mount = tuple(float(m) for m in mount)
        self.rng = rng

    def confidence_model(self, distance: float, bearing: float) -> float:
        """Noise-free confidence for a visible object at ``distance`` (m) and ``bearing``."""
        delta = (distance - self.min_range) / (self.max_range - self.min_range)
        beta = bearing / (0.5 * self.hfov)
        return (1.0 - delta * delta) * (1.0 - 0.5 * beta * beta)

    def detect(self, robot: Robot, target: int) -> Detection:
        """Detect the body ``target``: confidence and its position in the robot frame."""
        cid = robot.world.client_id
        base, rotation = _base_pose(robot)
        target_world = np.array(
            pybullet.getBasePositionAndOrientation(target, physicsClientId=cid)[0]
        )
        in_body = rotation.T @ (target_world - base)
        camera = np.array([self.mount[0], self.mount[1], self.mount[2] - robot.base_height])
        rel = in_body - camera
        distance = float(np.linalg.norm(rel))
        bearing = math.atan2(rel[1], rel[0])
        if not (self.min_range <= distance <= self.max_range and abs(bearing) <= 0.5 * self.hfov):
            return Detection(0.0, None)
        eye = base + rotation @ camera
        hit = pybullet.rayTest(
            eye.tolist(),
            target_world.tolist(),
            collisionFilterMask=RAY_MASK,
            physicsClientId=cid,
        )[0]
        if hit[0] not in (-1, target):
            return Detection(0.0, None)
        confidence = self.confidence_model(distance, bearing)
        if self.noise_std > 0.0:
            confidence += _require_rng(self.rng, "GeometricDetector").normal(0.0, self.noise_std)
        return Detection(
            float(min(max(confidence, 0.0), 1.0)),
            (float(in_body[0]), float(in_body[1]), float(in_body[2])),
        )


class ColourDetector(_Camera):
    """A pixel detector: finds the target by its colour in a rendered RGB-D frame.

    The stand-in for the paper's SSD MobileNet V2 that works on images rather than geometry
    (used to check :class:`GeometricDetector`, which trains the agents). A pixel belongs to the
    target when it is red — red channel >= ``min_red`` and more than ``dominance`` times each
    of green and blue. With at least ``min_pixels`` such pixels, the target's pixel is their
    centroid (u, v) and its depth d the median of their depths; the pinhole model (Lee &
    Yusuf eqs. 14-16, X = d x / f, Y = d y / f, Z = d with x, y from the image centre and f the
    focal length in pixels) gives its position in the camera frame, then in the robot frame.
    Its confidence is :meth:`GeometricDetector.confidence_model` at the measured distance and
    bearing, times the visible fraction min(1, pixels / expected pixels of an unoccluded
    ``target_size`` object at that distance). ``target`` in :meth:`detect` is not used: the
    detector only knows the colour.

    Args:
        width, height: image size (pixels).
        hfov: horizontal field of view (rad).
        min_range, max_range: detection range (m).
        mount: (x, y, height above ground) of the camera in the body frame (m).
        target_size: (width, height) of the target object (m).
        min_pixels: smallest blob that counts as a detection.
        min_red, dominance: the colour rule (see above).
    """

    def __init__(
        self,
        *,
        width: int = 320,
        height: int = 240,
        hfov: float = math.radians(90.0),
        min_range: float = 0.5,
        max_range: float = 5.0,
        mount: Sequence[float] = (0.0, 0.0, 0.3),
        target_size: tuple[float, float] = (0.066, 0.122),
        min_pixels: int = 4,
        min_red: int = 60,
        dominance: float = 2.5,
    ) -> None:
        super().__init__(
            width=width,
            height=height,
            hfov=hfov,
            near=0.05,
            far=2.0 * max_range,
            mount=mount,
            pitch=0.0,
            hide_robot=True,
        )
        self.model = GeometricDetector(hfov=hfov, min_range=min_range, max_range=max_range)
        self.focal = 0.5 * width / math.tan(0.5 * hfov)
        self.target_size = target_size
        self.min_pixels = int(min_pixels)
        self.min_red = int(min_red)
        self.dominance = float(dominance)

    def segment(self, rgb: np.ndarray) -> np.ndarray:
        """Boolean mask (H, W) of the pixels the colour rule calls the target."""
        r, g, b = (rgb[..., i].astype(np.int32) for i in range(3))
        return (r >= self.min_red) & (r > self.dominance * g) & (r > self.dominance * b)

    def detect(self, robot: Robot, target: int | None = None) -> Detection:
        """Render, segment, back-project; the target's confidence and robot-frame position."""
        rgba, zbuffer = self._render(robot)
        mask = self.segment(rgba[..., :3])
        n = int(mask.sum())
        if n < self.min_pixels:
            return Detection(0.0, None)
        rows, cols = np.nonzero(mask)
        z = np.asarray(zbuffer, dtype=np.float64)[rows, cols]
        depth = float(np.median(self.far * self.near / (self.far - (self.far - self.near) * z)))
        x = (cols.mean() + 0.5 - 0.5 * self.width) / self.focal  # right of the optical axis
        y = (rows.mean() + 0.5 - 0.5 * self.height) / self.focal  # below it
        eye, axes = self.pose(robot)
        point = eye + depth * (axes[:, 0] - x * axes[:, 1] - y * axes[:, 2])
        rel = point - eye
        distance = float(np.linalg.norm(rel))
        bearing = math.atan2(-x, 1.0)
        if not self.model.min_range <= distance <= self.model.max_range:
            return Detection(0.0, None)
        w, h = self.target_size
        expected = (w * self.focal / depth) * (h * self.focal / depth)
        confidence = self.model.confidence_model(distance, bearing) * min(1.0, n / expected)
        base, rotation = _base_pose(robot)
        in_body = rotation.T @ (point - base)
        return Detection(
            float(min(max(confidence, 0.0), 1.0)),
            (float(in_body[0]), float(in_body[1]), float(in_body[2])),
        )
