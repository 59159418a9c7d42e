"""The TurtleBot3-like differential-drive disc, :class:`DiffDrive`."""

from __future__ import annotations

import math
from typing import Literal

import pybullet

from roughnav.sim.robots.base import (
    Robot,
    RobotState,
    _clip,
    _dynamic_state,
    _integrate_twist,
    _planar_state,
    _Rgba,
    _yaw_quaternion,
)
from roughnav.sim.world import World


class DiffDrive(Robot):
    """A TurtleBot3-like differential-drive robot: a cylinder.

    ``mode="kinematic"`` (the default) is the fast choice for flat arenas: the body is static
    (mass 0) and each control step integrates the clipped command (v, omega) exactly along an
    arc of the unicycle model, then moves the body with ``resetBasePositionAndOrientation``.
    No contact forces act on it, so collisions are detected from geometry (a lidar reading
    below a threshold, or :meth:`roughnav.sim.arenas.Arena.is_free`), as in the papers'
    Gazebo setups that end an episode at the first collision. ``mode="dynamic"`` gives the
    body mass and sets its velocity to the command at each control step; contacts then stop
    it at obstacles. Wheel speeds follow eq. 1 of Júnior et al. (TD3 paper) with d = half the
    wheel base.

    Args:
        world: the world to add the robot to.
        radius: body radius (TurtleBot3 Burger: 0.105 m).
        height: body height (Burger: 0.192 m).
        wheel_base: distance between the wheels (Burger: 0.160 m).
        v_max: largest forward speed (Burger: 0.22 m/s; Yuan's DDPG paper: 0.5 m/s).
        v_min: smallest forward speed (default ``-v_max``; Yuan's DDPG paper: 0).
        omega_max: largest yaw rate (Burger: 2.84 rad/s; Yuan's DDPG paper: 0.5 rad/s).
        mode: ``"kinematic"`` or ``"dynamic"`` (see above).
        mass: body mass in dynamic mode (Burger: about 1 kg).
        rgba: body colour.
    """

    def __init__(
        self,
        world: World,
        *,
        radius: float = 0.105,
        height: float = 0.192,
        wheel_base: float = 0.16,
        v_max: float = 0.22,
        omega_max: float = 2.84,
        v_min: float | None = None,
        mode: Literal["kinematic", "dynamic"] = "kinematic",
        mass: float = 1.0,
        rgba: _Rgba = (0.15, 0.35, 0.85, 1.0),
    ) -> None:
        if mode not in ("kinematic", "dynamic"):
            raise ValueError(f"mode must be 'kinematic' or 'dynamic', got {mode!r}")
        c = world.client
        half_h = 0.5 * height
        collision = c.createCollisionShape(pybullet.GEOM_CYLINDER, radius=radius, height=height)
        visual = c.createVisualShape(
            pybullet.GEOM_CYLINDER, radius=radius, length=height, rgbaColor=rgba
        )
        body = c.createMultiBody(
            baseMass=0.0 if mode == "kinematic" else mass,
            baseCollisionShapeIndex=collision,
            baseVisualShapeIndex=visual,
            basePosition=(0.0, 0.0, half_h),
        )
        super().__init__(
            world,
            body,
            radius=radius,
            base_height=half_h,
            v_max=v_max,
            omega_max=omega_max,
            v_min=v_min,
        )
        self.mode = mode
        self.wheel_base = float(wheel_base)
        self._x = self._y = self._yaw = 0.0
        self._z = half_h
        self._v = self._omega = 0.0
        if mode == "dynamic":
            c.changeDynamics(
                body,
                -1,
                lateralFriction=0.0,
                linearDamping=0.0,
                angularDamping=0.0,
                localInertiaDiagonal=(1e3, 1e3, 0.5 * mass * radius**2),
            )
            world.add_step_callback(self._drive)
        else:
            world.add_step_callback(self._advance)

    @property
    def wheel_speeds(self) -> tuple[float, float]:
        """Left and right wheel rim speeds (m/s) of the last command: v ∓ omega * b / 2."""
        half = 0.5 * self.wheel_base * self._omega
        return self._v - half, self._v + half

    def reset(self, x: float, y: float, yaw: float, z: float = 0.0) -> None:
        """Place the robot at rest at (x, y) with heading ``yaw`` on ground at height ``z``."""
        self._x, self._y, self._yaw, self._z = x, y, yaw, z + self.base_height
        self._v = self._omega = 0.0
        c = self.world.client
        c.resetBasePositionAndOrientation(self.body_id, (x, y, self._z), _yaw_quaternion(yaw))
        c.resetBaseVelocity(self.body_id, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0))

    def apply(self, v: float, omega: float) -> None:
        """Command forward speed ``v`` (m/s) and yaw rate ``omega`` (rad/s), clipped."""
        self._v = min(max(float(v), self.v_min), self.v_max)
        self._omega = _clip(float(omega), self.omega_max)

    def state(self) -> RobotState:
        """Pose and velocity; in kinematic mode the velocity is the executed command."""
        if self.mode == "dynamic":
            return _dynamic_state(self.world.client_id, self.body_id)
        return _planar_state(self._x, self._y, self._z, self._yaw, self._v, 0.0, self._omega)

    def _advance(self, dt: float) -> None:
        """Kinematic mode: move along the commanded arc for one control period."""
        self._x, self._y, yaw = _integrate_twist(
            self._x, self._y, self._yaw, self._v, 0.0, self._omega, dt
        )
        self._yaw = math.atan2(math.sin(yaw), math.cos(yaw))
        pybullet.resetBasePositionAndOrientation(
            self.body_id,
            (self._x, self._y, self._z),
            _yaw_quaternion(self._yaw),
            physicsClientId=self.world.client_id,
        )

    def _drive(self, dt: float) -> None:
        """Dynamic mode: set the base velocity to the command, keeping the vertical speed."""
        cid = self.world.client_id
        _, orn = pybullet.getBasePositionAndOrientation(self.body_id, physicsClientId=cid)
        (_, _, vz), _ = pybullet.getBaseVelocity(self.body_id, physicsClientId=cid)
        yaw = pybullet.getEulerFromQuaternion(orn)[2]
        pybullet.resetBaseVelocity(
            self.body_id,
            (self._v * math.cos(yaw), self._v * math.sin(yaw), vz),
            (0.0, 0.0, self._omega),
            physicsClientId=cid,
        )
