"""One PyBullet simulation per environment: physics rate, control period, ground and rendering.

A :class:`World` owns its own :class:`~pybullet_utils.bullet_client.BulletClient`, so any number
of worlds coexist in one process (and in subprocesses) without touching PyBullet's global
default client. Time advances only through :meth:`World.step`, which runs the registered
per-control-step callbacks (kinematic robots, moving obstacles) and then ``substeps`` physics
steps of ``1 / physics_hz`` seconds each.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Literal

import numpy as np
import pybullet
import pybullet_data
from pybullet_utils.bullet_client import BulletClient

from roughnav.sim.quiet import native_output_silenced

__all__ = ["RENDER_MODES", "World"]

RENDER_MODES: tuple[str | None, ...] = (None, "human", "rgb_array")
"""Accepted values of ``render_mode``: headless, PyBullet's GUI window, or off-screen images."""

StepCallback = Callable[[float], None]
"""Called once per control step, before physics, with the control period in seconds."""


class World:
    """A PyBullet simulation with a fixed physics rate and a control period of several steps.

    Args:
        physics_hz: physics rate; each physics step lasts ``1 / physics_hz`` seconds.
        substeps: physics steps per control period (per call of :meth:`step`).
        solver_iterations: constraint-solver iterations per physics step (PyBullet default 50;
            10 is plenty for wheeled robots and about half the cost).
        gravity: magnitude of gravity in m/s², pointing along -z.
        render_mode: ``None`` or ``"rgb_array"`` for a headless ``DIRECT`` client, ``"human"``
            for PyBullet's GUI window.

    Example:
        >>> world = World(physics_hz=240.0, substeps=24)  # 10 Hz control
        >>> ground = world.add_ground()
        >>> world.step()
        >>> world.close()
    """

    def __init__(
        self,
        *,
        physics_hz: float = 240.0,
        substeps: int = 4,
        solver_iterations: int = 10,
        gravity: float = 9.81,
        render_mode: Literal["human", "rgb_array"] | None = None,
    ) -> None:
        if not physics_hz > 0.0:
            raise ValueError(f"physics_hz must be > 0, got {physics_hz!r}")
        if not (isinstance(substeps, int) and substeps >= 1):
            raise ValueError(f"substeps must be an int >= 1, got {substeps!r}")
        if not (isinstance(solver_iterations, int) and solver_iterations >= 1):
            raise ValueError(f"solver_iterations must be an int >= 1, got {solver_iterations!r}")
        if render_mode not in RENDER_MODES:
            raise ValueError(f"render_mode must be one of {RENDER_MODES}, got {render_mode!r}")
        self.physics_hz = float(physics_hz)
        self.substeps = substeps
        self.solver_iterations = solver_iterations
        self.gravity = float(gravity)
        self.render_mode = render_mode
        self.physics_dt = 1.0 / self.physics_hz
        self.control_dt = self.substeps * self.physics_dt
        self.time = 0.0
        self._callbacks: list[StepCallback] = []
        mode = pybullet.GUI if render_mode == "human" else pybullet.DIRECT
        with native_output_silenced():
            self.client = BulletClient(connection_mode=mode)
        self.client_id: int = self.client._client
        self._closed = False
        self.client.setAdditionalSearchPath(pybullet_data.getDataPath())
        self.client.configureDebugVisualizer(pybullet.COV_ENABLE_GUI, 0)
        self.client.configureDebugVisualizer(pybullet.COV_ENABLE_SHADOWS, 0)
        self._configure()

    def _configure(self) -> None:
        """Apply the physics settings (time step, solver, gravity) to the client."""
        self.client.setPhysicsEngineParameter(
            fixedTimeStep=self.physics_dt,
            numSolverIterations=self.solver_iterations,
            numSubSteps=0,
            deterministicOverlappingPairs=1,
        )
        self.client.setGravity(0.0, 0.0, -self.gravity)

    def clear(self) -> None:
        """Remove every body, shape and step callback, keeping the client and its settings.

        The way to rebuild a scene from scratch: PyBullet keeps a heightfield's data (several MB
        for a 10 m field at 0.1 m) after its body is removed and refuses to remove the shape,
        so a world that swapped its terrain every episode grew without bound; only
        ``resetSimulation`` releases it. Bodies created before are gone (their ids are reused).
        """
        self._callbacks.clear()
        self.client.resetSimulation()
        self._configure()

    @property
    def closed(self) -> bool:
        """Whether :meth:`close` has released the PyBullet client."""
        return self._closed

    def add_step_callback(self, callback: StepCallback) -> None:
        """Call ``callback(control_dt)`` at the start of every :meth:`step`, before physics."""
        self._callbacks.append(callback)

    def remove_step_callback(self, callback: StepCallback) -> None:
        """Stop calling a callback registered with :meth:`add_step_callback`."""
        self._callbacks.remove(callback)

    def step(self) -> None:
        """Advance one control period: the step callbacks, then ``substeps`` physics steps."""
        dt = self.control_dt
        for callback in self._callbacks:
            callback(dt)
        cid = self.client_id
        for _ in range(self.substeps):
            pybullet.stepSimulation(physicsClientId=cid)
        self.time += dt

    def add_ground(
        self,
        *,
        size: float = 200.0,
        lateral_friction: float = 1.0,
        rgba: tuple[float, float, float, float] = (0.82, 0.82, 0.78, 1.0),
    ) -> int:
        """Add a flat, static ground: a ``size`` x ``size`` m box whose top face is at z = 0.

        A box rather than ``plane.urdf`` keeps the visual a primitive (cheap for TinyRenderer)
        and gives rays a finite, well-defined surface. Returns the ground's body id.
        """
        c = self.client
        half = (size / 2.0, size / 2.0, 0.05)
        body = c.createMultiBody(
            baseMass=0.0,
            baseCollisionShapeIndex=c.createCollisionShape(pybullet.GEOM_BOX, halfExtents=half),
            baseVisualShapeIndex=c.createVisualShape(
                pybullet.GEOM_BOX, halfExtents=half, rgbaColor=rgba
            ),
            basePosition=(0.0, 0.0, -0.05),
        )
        c.changeDynamics(body, -1, lateralFriction=lateral_friction)
        return body

    def rgb_top_down(
        self,
        *,
        center: tuple[float, float] = (0.0, 0.0),
        extent: float = 10.0,
        width: int = 320,
        height: int = 320,
    ) -> np.ndarray:
        """Render a top-down view (+x to the right, +y up) of an ``extent`` m wide square.

        Returns an ``(height, width, 3)`` uint8 image from TinyRenderer, for notebooks and videos.
        """
        altitude = 3.0 * extent
        fov = math.degrees(2.0 * math.atan(0.5 * extent / altitude))
        view = self.client.computeViewMatrix(
            cameraEyePosition=(center[0], center[1], altitude),
            cameraTargetPosition=(center[0], center[1], 0.0),
            cameraUpVector=(0.0, 1.0, 0.0),
        )
        proj = self.client.computeProjectionMatrixFOV(
            fov=fov, aspect=width / height, nearVal=altitude - 5.0, farVal=altitude + 1.0
        )
        return self._rgb(width, height, view, proj)

    def rgb_chase(
        self,
        target: tuple[float, float, float],
        yaw: float,
        *,
        distance: float = 3.0,
        pitch_deg: float = -30.0,
        width: int = 320,
        height: int = 240,
    ) -> np.ndarray:
        """Render a chase view from behind a point heading ``yaw`` (rad), looking at ``target``.

        Returns an ``(height, width, 3)`` uint8 image from TinyRenderer.
        """
        view = self.client.computeViewMatrixFromYawPitchRoll(
            cameraTargetPosition=target,
            distance=distance,
            yaw=math.degrees(yaw) - 90.0,
            pitch=pitch_deg,
            roll=0.0,
            upAxisIndex=2,
        )
        proj = self.client.computeProjectionMatrixFOV(
            fov=60.0, aspect=width / height, nearVal=0.05, farVal=100.0
        )
        return self._rgb(width, height, view, proj)

    def _rgb(self, width: int, height: int, view: list[float], proj: list[float]) -> np.ndarray:
        """Render RGB with TinyRenderer and drop the alpha channel."""
        _, _, rgba, _, _ = self.client.getCameraImage(
            width,
            height,
            viewMatrix=view,
            projectionMatrix=proj,
            renderer=pybullet.ER_TINY_RENDERER,
            flags=pybullet.ER_NO_SEGMENTATION_MASK,
        )
        return np.asarray(rgba, dtype=np.uint8).reshape(height, width, 4)[:, :, :3].copy()

    def close(self) -> None:
        """Disconnect the PyBullet client; safe to call more than once."""
        if self._closed:
            return
        self._closed = True
        self._callbacks.clear()
        if pybullet.getConnectionInfo(physicsClientId=self.client_id)["isConnected"]:
            self.client.disconnect()

    def __enter__(self) -> World:
        return self

    def __exit__(self, *exc_info: object) -> None:
        self.close()
