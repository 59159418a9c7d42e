"""The :class:`Robot` interface, :class:`RobotState` and helpers shared by the robots.

Holds the collision-filter constants (:data:`ROBOT_COLLISION_GROUP`, :data:`RAY_MASK`), the
planar-kinematics helpers of the kinematic robots, the PyBullet state read of the simulated
ones, and the builder of box-chassis multibodies with cylinder wheels.
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from collections.abc import Sequence
from typing import NamedTuple

import numpy as np
import pybullet

from roughnav.sim.world import World

ROBOT_COLLISION_GROUP = 0x40
"""Collision-filter group of every robot link (PyBullet's defaults use bits 0x1 and 0x2)."""

RAY_MASK = 0xFFFF ^ ROBOT_COLLISION_GROUP
"""``collisionFilterMask`` for sensor rays: everything except robot bodies."""

_Rgba = tuple[float, float, float, float]


class RobotState(NamedTuple):
    """Pose and velocity of a robot's base (a named tuple: read every step, cheap to make).

    Attributes:
        x, y, z: base position in the world frame, m.
        roll, pitch, yaw: base orientation (PyBullet's XYZ Euler angles), rad.
        v: forward speed, the base velocity along the body x axis, m/s.
        omega: yaw rate, the base angular velocity about the body z axis, rad/s.
        lin_vel: base linear velocity in the world frame, m/s.
        ang_vel: base angular velocity in the world frame, rad/s.
    """

    x: float
    y: float
    z: float
    roll: float
    pitch: float
    yaw: float
    v: float
    omega: float
    lin_vel: tuple[float, float, float]
    ang_vel: tuple[float, float, float]


def _clip(value: float, limit: float) -> float:
    """Clip ``value`` to ``[-limit, limit]``."""
    return -limit if value < -limit else limit if value > limit else value


def _yaw_quaternion(yaw: float) -> tuple[float, float, float, float]:
    """Quaternion (x, y, z, w) of a rotation by ``yaw`` about +z."""
    return (0.0, 0.0, math.sin(0.5 * yaw), math.cos(0.5 * yaw))


def _planar_state(
    x: float, y: float, z: float, yaw: float, v_x: float, v_y: float, omega: float
) -> RobotState:
    """State of a body moving in the plane with body-frame velocity (v_x, v_y) and yaw rate."""
    c, s = math.cos(yaw), math.sin(yaw)
    return RobotState(
        x=x,
        y=y,
        z=z,
        roll=0.0,
        pitch=0.0,
        yaw=yaw,
        v=v_x,
        omega=omega,
        lin_vel=(c * v_x - s * v_y, s * v_x + c * v_y, 0.0),
        ang_vel=(0.0, 0.0, omega),
    )


def _integrate_twist(
    x: float, y: float, yaw: float, v_x: float, v_y: float, omega: float, dt: float
) -> tuple[float, float, float]:
    """Exact pose after ``dt`` s at a constant body-frame twist (v_x, v_y, omega) in SE(2)."""
    turn = omega * dt
    if abs(turn) < 1e-9:
        dx, dy = v_x * dt, v_y * dt
    else:
        s, one_minus_c = math.sin(turn), 1.0 - math.cos(turn)
        dx = (v_x * s - v_y * one_minus_c) / omega
        dy = (v_x * one_minus_c + v_y * s) / omega
    c, s = math.cos(yaw), math.sin(yaw)
    return x + c * dx - s * dy, y + s * dx + c * dy, yaw + turn


class Robot(ABC):
    """Interface shared by all robots.

    Attributes:
        world: the world the robot lives in.
        body_id: PyBullet body id of the robot.
        radius: radius of a circle, centred on the base, that covers the robot's footprint
            (m); arenas and planners use it as the collision footprint.
        base_height: height of the base frame above flat ground when the robot rests on it (m);
            sensors are mounted at heights above the ground and subtract it.
        v_max: largest forward speed (m/s).
        v_min: smallest forward speed (m/s; default ``-v_max``, 0 for a robot that never
            reverses, as in Yuan's DDPG paper).
        omega_max: largest yaw rate (rad/s).
        command_names: what the two numbers of :meth:`apply` mean.
        command_low, command_high: bounds :meth:`apply` clips the command to.
    """

    command_names: tuple[str, str] = ("v", "omega")

    def __init__(
        self,
        world: World,
        body_id: int,
        *,
        radius: float,
        base_height: float,
        v_max: float,
        omega_max: float,
        v_min: float | None = None,
    ) -> None:
        if not v_max > 0.0:
            raise ValueError(f"v_max must be > 0, got {v_max!r}")
        if v_min is not None and not -v_max <= v_min < v_max:
            raise ValueError(f"v_min must be in [-v_max, v_max), got {v_min!r}")
        if not omega_max > 0.0:
            raise ValueError(f"omega_max must be > 0, got {omega_max!r}")
        self.world = world
        self.body_id = body_id
        self.radius = float(radius)
        self.base_height = float(base_height)
        self.v_max = float(v_max)
        self.v_min = -self.v_max if v_min is None else float(v_min)
        self.omega_max = float(omega_max)
        c = world.client
        for link in range(-1, c.getNumJoints(body_id)):
            c.setCollisionFilterGroupMask(body_id, link, ROBOT_COLLISION_GROUP, 0xFFFF)
        # One colour per link: changeVisualShape recolours all of a link's visual shapes.
        self._colors: dict[int, _Rgba] = {
            shape[1]: tuple(shape[7]) for shape in c.getVisualShapeData(body_id)
        }
        self._visible = True

    @property
    def command_low(self) -> np.ndarray:
        """Lower bounds of the two commands of :meth:`apply`."""
        return np.array([self.v_min, -self.omega_max], dtype=np.float32)

    @property
    def command_high(self) -> np.ndarray:
        """Upper bounds of the two commands of :meth:`apply`."""
        return np.array([self.v_max, self.omega_max], dtype=np.float32)

    @abstractmethod
    def reset(self, x: float, y: float, yaw: float, z: float = 0.0) -> None:
        """Place the robot at rest with its base over (x, y), heading ``yaw``, on ground at z."""

    @abstractmethod
    def apply(self, u0: float, u1: float, /) -> None:
        """Command the robot with the two numbers named in :attr:`command_names`."""

    @abstractmethod
    def state(self) -> RobotState:
        """Current pose and velocity of the base."""

    def is_flipped(
        self, max_tilt: float = math.radians(75.0), state: RobotState | None = None
    ) -> bool:
        """Whether the body's up axis is tilted more than ``max_tilt`` rad from vertical
        (``state``: a state already read this step, to avoid reading it again)."""
        s = self.state() if state is None else state
        return math.cos(s.roll) * math.cos(s.pitch) < math.cos(max_tilt)

    def set_visible(self, visible: bool) -> None:
        """Show or hide the robot's visual shapes (alpha 0 hides them from TinyRenderer)."""
        if visible == self._visible:
            return
        self._visible = visible
        c = self.world.client
        for link, rgba in self._colors.items():
            c.changeVisualShape(self.body_id, link, rgbaColor=rgba if visible else (*rgba[:3], 0.0))


def _dynamic_state(client_id: int, body_id: int) -> RobotState:
    """Read a simulated base's pose and velocity from PyBullet."""
    pos, orn = pybullet.getBasePositionAndOrientation(body_id, physicsClientId=client_id)
    lin, ang = pybullet.getBaseVelocity(body_id, physicsClientId=client_id)
    roll, pitch, yaw = pybullet.getEulerFromQuaternion(orn)
    m = pybullet.getMatrixFromQuaternion(orn)
    v = lin[0] * m[0] + lin[1] * m[3] + lin[2] * m[6]
    omega = ang[0] * m[2] + ang[1] * m[5] + ang[2] * m[8]
    return RobotState(
        x=pos[0],
        y=pos[1],
        z=pos[2],
        roll=roll,
        pitch=pitch,
        yaw=yaw,
        v=v,
        omega=omega,
        lin_vel=tuple(lin),
        ang_vel=tuple(ang),
    )


def _wheeled_multibody(
    world: World,
    *,
    chassis_size: tuple[float, float, float],
    chassis_mass: float,
    chassis_rgba: _Rgba,
    wheel_positions: Sequence[tuple[float, float, float]],
    wheel_radius: float,
    wheel_width: float,
    wheel_mass: float,
    steered: Sequence[bool],
) -> tuple[int, list[int], list[int]]:
    """Build a box chassis with cylinder wheels on revolute joints about the body y axis.

    A steered wheel hangs from a light knuckle link on a revolute joint about z. The base
    frame is the chassis centre (its centre of mass). Returns the body id, the wheel joint
    indices (in ``wheel_positions`` order) and the steering joint indices.
    """
    c = world.client
    half = tuple(0.5 * s for s in chassis_size)
    roll90 = c.getQuaternionFromEuler((math.pi / 2, 0.0, 0.0))
    wheel_col = c.createCollisionShape(
        pybullet.GEOM_CYLINDER,
        radius=wheel_radius,
        height=wheel_width,
        collisionFrameOrientation=roll90,
    )
    wheel_vis = c.createVisualShape(
        pybullet.GEOM_CYLINDER,
        radius=wheel_radius,
        length=wheel_width,
        visualFrameOrientation=roll90,
        rgbaColor=(0.08, 0.08, 0.08, 1.0),
    )
    masses, cols, viss, positions, parents, types, axes = [], [], [], [], [], [], []
    wheel_joints, steer_joints = [], []
    for position, is_steered in zip(wheel_positions, steered, strict=True):
        parent = 0
        offset = position
        if is_steered:
            masses.append(0.05)
            cols.append(-1)
            viss.append(-1)
            positions.append(position)
            parents.append(0)
            types.append(pybullet.JOINT_REVOLUTE)
            axes.append((0.0, 0.0, 1.0))
            steer_joints.append(len(masses) - 1)
            parent = len(masses)
            offset = (0.0, 0.0, 0.0)
        masses.append(wheel_mass)
        cols.append(wheel_col)
        viss.append(wheel_vis)
        positions.append(offset)
        parents.append(parent)
        types.append(pybullet.JOINT_REVOLUTE)
        axes.append((0.0, 1.0, 0.0))
        wheel_joints.append(len(masses) - 1)
    n = len(masses)
    body = c.createMultiBody(
        baseMass=chassis_mass,
        baseCollisionShapeIndex=c.createCollisionShape(pybullet.GEOM_BOX, halfExtents=half),
        baseVisualShapeIndex=c.createVisualShape(
            pybullet.GEOM_BOX, halfExtents=half, rgbaColor=chassis_rgba
        ),
        basePosition=(0.0, 0.0, 1.0),
        linkMasses=masses,
        linkCollisionShapeIndices=cols,
        linkVisualShapeIndices=viss,
        linkPositions=positions,
        linkOrientations=[(0.0, 0.0, 0.0, 1.0)] * n,
        linkInertialFramePositions=[(0.0, 0.0, 0.0)] * n,
        linkInertialFrameOrientations=[(0.0, 0.0, 0.0, 1.0)] * n,
        linkParentIndices=parents,
        linkJointTypes=types,
        linkJointAxis=axes,
    )
    for joint in range(n):
        c.setJointMotorControl2(body, joint, pybullet.VELOCITY_CONTROL, targetVelocity=0, force=0)
    return body, wheel_joints, steer_joints
