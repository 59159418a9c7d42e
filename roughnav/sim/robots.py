"""Mobile robots for the workbook: one class each, sharing the :class:`Robot` interface.

Every robot lives in a :class:`~roughnav.sim.world.World`, is placed with
``reset(x, y, yaw)``, commanded with ``apply(...)`` (two numbers, named in ``command_names``,
clipped to ``command_low`` / ``command_high``) and read with ``state()``. Commands persist:
the robot keeps executing the last one at every :meth:`World.step` until a new one arrives.

* :class:`DiffDrive` -- TurtleBot3-like disc, kinematic (default) or velocity-driven;
  command (v, omega).
* :class:`Husky` -- Clearpath Husky URDF, four velocity-controlled wheels that skid and
  slip; command (v, omega).
* :class:`KinematicSkidSteer` -- a Husky-sized box moved by the ICR kinematics of Mandow et
  al. (2007), :class:`IcrKinematicModel`; command (v, omega).
* :class:`Jaguar4x4` -- a Jaguar-4x4-sized skid-steer of primitive shapes that climbs,
  slides and flips on terrain; command (v, omega).
* :class:`CarLike` -- a 1:5 off-road buggy with Ackermann steering and rear-wheel drive;
  command (throttle, steering).

Frames follow ROS REP 103: x forward, y left, z up; yaw counter-clockwise from +x.

Robot bodies are put in their own collision-filter group (:data:`ROBOT_COLLISION_GROUP`);
sensors cast rays with :data:`RAY_MASK`, so a sensor never sees the robot that carries it
(nor, in a world with several robots, the others), while physical contacts between robots
and everything else are unchanged.
"""

from __future__ import annotations

import copy
import functools
import hashlib
import math
import os
import tempfile
import xml.etree.ElementTree as ET
from abc import ABC, abstractmethod
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Literal, NamedTuple

import numpy as np
import pybullet
import pybullet_data

from roughnav.sim.world import World

__all__ = [
    "RAY_MASK",
    "ROBOT_COLLISION_GROUP",
    "CarLike",
    "DiffDrive",
    "Husky",
    "IcrKinematicModel",
    "Jaguar4x4",
    "KinematicSkidSteer",
    "Robot",
    "RobotState",
    "estimate_icr_parameters",
]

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


class _SkidSteer(Robot):
    """A simulated skid-steer vehicle: left and right wheels under velocity control.

    (v, omega) becomes wheel angular speeds with the differential-drive rule on an effective
    track ``track_width * track_multiplier`` (the multiplier > 1 compensates for skid when
    turning, as ROS's ``diff_drive_controller`` does); the wheels then push on the ground
    through PyBullet's friction, so the robot slips when turning and on slopes. Friction
    along the wheel axle is scaled by ``lateral_friction_scale`` (anisotropic friction), a
    stand-in for tyre lateral compliance: with isotropic Coulomb friction a four-wheel skid
    steer whose wheelbase is close to its track barely turns.
    """

    def __init__(
        self,
        world: World,
        body_id: int,
        *,
        left_joints: Sequence[int],
        right_joints: Sequence[int],
        wheel_radius: float,
        track_width: float,
        track_multiplier: float,
        max_wheel_torque: float,
        wheel_friction: float,
        lateral_friction_scale: float,
        radius: float,
        base_height: float,
        v_max: float,
        omega_max: float,
    ) -> None:
        super().__init__(
            world, body_id, radius=radius, base_height=base_height, v_max=v_max, omega_max=omega_max
        )
        self.wheel_radius = float(wheel_radius)
        self.track_width = float(track_width)
        self.track_multiplier = float(track_multiplier)
        self.max_wheel_torque = float(max_wheel_torque)
        self._left = list(left_joints)
        self._right = list(right_joints)
        self._joints = self._left + self._right
        self._forces = [self.max_wheel_torque] * len(self._joints)
        self._commanded = (0.0, 0.0)
        c = world.client
        for joint in self._joints:
            c.changeDynamics(
                body_id,
                joint,
                lateralFriction=wheel_friction,
                rollingFriction=0.0,
                spinningFriction=0.0,
                anisotropicFriction=(1.0, lateral_friction_scale, 1.0),
            )

    @property
    def wheel_speeds_commanded(self) -> tuple[float, float]:
        """Left and right wheel angular speeds (rad/s) of the last command."""
        return self._commanded

    def wheel_speeds_measured(self) -> tuple[float, float]:
        """Mean left and right wheel angular speeds (rad/s) now, from the joint states."""
        states = pybullet.getJointStates(
            self.body_id, self._joints, physicsClientId=self.world.client_id
        )
        n = len(self._left)
        left = sum(s[1] for s in states[:n]) / n
        right = sum(s[1] for s in states[n:]) / (len(states) - n)
        return left, right

    def wheel_speeds_for(self, v: float, omega: float) -> tuple[float, float]:
        """Wheel angular speeds (rad/s) for (v, omega): (v ∓ omega * L_eff / 2) / r."""
        half = 0.5 * self.track_width * self.track_multiplier * omega
        return (v - half) / self.wheel_radius, (v + half) / self.wheel_radius

    def reset(self, x: float, y: float, yaw: float, z: float = 0.0) -> None:
        """Place the robot at rest at (x, y) heading ``yaw``, just above ground at height z."""
        c = self.world.client
        c.resetBasePositionAndOrientation(
            self.body_id, (x, y, z + self.base_height + 0.005), _yaw_quaternion(yaw)
        )
        c.resetBaseVelocity(self.body_id, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0))
        for joint in self._joints:
            c.resetJointState(self.body_id, joint, 0.0, 0.0)
        self.apply(0.0, 0.0)

    def apply(self, v: float, omega: float) -> None:
        """Command forward speed ``v`` (m/s) and yaw rate ``omega`` (rad/s), clipped."""
        left, right = self.wheel_speeds_for(
            _clip(float(v), self.v_max), _clip(float(omega), self.omega_max)
        )
        self._commanded = (left, right)
        n = len(self._left)
        pybullet.setJointMotorControlArray(
            self.body_id,
            self._joints,
            pybullet.VELOCITY_CONTROL,
            targetVelocities=[left] * n + [right] * (len(self._joints) - n),
            forces=self._forces,
            physicsClientId=self.world.client_id,
        )

    def state(self) -> RobotState:
        """Pose and velocity of the simulated base."""
        return _dynamic_state(self.world.client_id, self.body_id)


@functools.cache
def _husky_urdf(visuals: Literal["primitive", "mesh"]) -> str:
    """Path of a prepared copy of pybullet_data's Husky URDF, written once to the temp folder.

    Links without an ``<inertial>`` get the one PyBullet assumes for them anyway (1 kg, unit
    inertia), stated explicitly so that loading prints no warnings; the physics is unchanged.
    With ``visuals="primitive"`` each mesh visual becomes its link's collision geometry (box
    chassis, cylinder wheels) and mesh-only parts (bumpers, rails, top plate) lose their
    visual, so TinyRenderer draws the Husky in about 1 ms instead of 5-10 ms; with
    ``"mesh"`` the mesh paths are made absolute.
    """
    folder = os.path.join(pybullet_data.getDataPath(), "husky")
    with open(os.path.join(folder, "husky.urdf"), "rb") as f:
        text = f.read()
    tree = ET.ElementTree(ET.fromstring(text))
    for link in tree.getroot().iter("link"):
        if link.find("inertial") is None:
            inertial = ET.SubElement(link, "inertial")
            ET.SubElement(inertial, "mass", value="1")
            ET.SubElement(inertial, "inertia", ixx="1", ixy="0", ixz="0", iyy="1", iyz="0", izz="1")
        collision = link.find("collision")
        for visual in link.findall("visual"):
            mesh = visual.find("geometry/mesh")
            if mesh is None:
                continue
            if visuals == "mesh":
                mesh.set("filename", os.path.join(folder, mesh.get("filename", "")))
            elif collision is None:
                link.remove(visual)
            else:
                for tag in ("origin", "geometry"):
                    old, new = visual.find(tag), collision.find(tag)
                    if old is not None:
                        visual.remove(old)
                    if new is not None:
                        visual.insert(0, copy.deepcopy(new))
    urdf = ET.tostring(tree.getroot())
    digest = hashlib.sha1(urdf).hexdigest()[:12]
    path = os.path.join(tempfile.gettempdir(), f"roughnav_husky_{visuals}_{digest}.urdf")
    if not os.path.exists(path):
        tmp = f"{path}.{os.getpid()}.tmp"
        with open(tmp, "wb") as f:
            f.write(urdf)
        os.replace(tmp, path)
    return path


class Husky(_SkidSteer):
    """The Clearpath Husky A200 from ``pybullet_data/husky/husky.urdf``, skid-steered.

    Four wheels under velocity control (max torque ``max_wheel_torque`` each) turn (v, omega)
    into wheel speeds on an effective track of 1.875 x the real one, the
    ``wheel_separation_multiplier`` of Clearpath's ``husky_control`` configuration; the
    wheel-ground friction then decides how much the robot skids. That multiplier makes the
    real Husky's yaw rate match the command (an ICR expansion factor χ of about 1/1.875); the
    default ``lateral_friction_scale`` of 0.6 was chosen so the simulated one does the same on
    average, with stick-slip jitter of a few tenths of a rad/s (measured on flat ground with
    μ = 1, 240 Hz, 10 solver iterations). Speed limits are those of ``husky_control``
    (1.0 m/s, 2.0 rad/s). The URDF's wheel radius (0.17775 m) and track (0.5708 m) are used.
    The base frame is ``base_footprint``, on the ground.

    Args:
        world: the world to add the robot to.
        v_max: largest forward speed (m/s).
        omega_max: largest yaw rate (rad/s).
        track_multiplier: effective track / real track for the wheel-speed mapping.
        max_wheel_torque: velocity-motor force limit per wheel (N m).
        wheel_friction: lateral friction coefficient of the wheels (the URDF sets 1.0).
        lateral_friction_scale: friction along the wheel axle relative to rolling direction.
        visuals: ``"primitive"`` draws the collision shapes (cheap for TinyRenderer),
            ``"mesh"`` the URDF's meshes.
    """

    TRACK_WIDTH = 0.5708
    WHEEL_RADIUS = 0.17775

    def __init__(
        self,
        world: World,
        *,
        v_max: float = 1.0,
        omega_max: float = 2.0,
        track_multiplier: float = 1.875,
        max_wheel_torque: float = 40.0,
        wheel_friction: float = 1.0,
        lateral_friction_scale: float = 0.6,
        visuals: Literal["primitive", "mesh"] = "primitive",
    ) -> None:
        if visuals not in ("primitive", "mesh"):
            raise ValueError(f"visuals must be 'primitive' or 'mesh', got {visuals!r}")
        body = world.client.loadURDF(_husky_urdf(visuals), basePosition=(0.0, 0.0, 0.0))
        names = {
            world.client.getJointInfo(body, j)[1].decode(): j
            for j in range(world.client.getNumJoints(body))
        }
        super().__init__(
            world,
            body,
            left_joints=[names["front_left_wheel"], names["rear_left_wheel"]],
            right_joints=[names["front_right_wheel"], names["rear_right_wheel"]],
            wheel_radius=self.WHEEL_RADIUS,
            track_width=self.TRACK_WIDTH,
            track_multiplier=track_multiplier,
            max_wheel_torque=max_wheel_torque,
            wheel_friction=wheel_friction,
            lateral_friction_scale=lateral_friction_scale,
            radius=math.hypot(0.5 * 0.99, 0.5 * 0.67),
            base_height=0.0,
            v_max=v_max,
            omega_max=omega_max,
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


class Jaguar4x4(_SkidSteer):
    """A four-wheel skid-steer rough-terrain vehicle the size of a Dr Robot Jaguar 4x4.

    Zhang et al. (A3C paper, Sec. III) model the Jaguar 4x4 in Gazebo "including weight,
    centre of mass, speed and ground resistance" but give no numbers; the defaults are
    approximate figures for the platform (0.70 m x 0.53 m overall, 25 kg, 1.2 m/s), not
    checked against a datasheet here. The body is
    a box chassis (its centre is the base frame and centre of mass) and four cylinder wheels
    on revolute joints, so it can climb, slide and flip on a heightfield
    (:meth:`Robot.is_flipped`). Its wheelbase is about equal to its track, which makes skid
    turning hard; the default track multiplier 1.5 and lateral friction scale 0.3 make the
    yaw rate follow commands up to about 1 rad/s on flat ground (with stick-slip jitter).

    Args:
        world: the world to add the robot to.
        v_max: largest forward speed (m/s).
        omega_max: largest yaw rate (rad/s; unstated, chosen for the A3C turn actions).
        mass: total mass (kg); 1 kg of it in each wheel.
        wheel_radius: wheel radius (m).
        track_multiplier: effective track / real track for the wheel-speed mapping.
        max_wheel_torque: velocity-motor force limit per wheel (N m).
        wheel_friction: lateral friction coefficient of the wheels.
        lateral_friction_scale: friction along the wheel axle relative to rolling direction.
    """

    LENGTH = 0.70
    WIDTH = 0.53
    WHEEL_WIDTH = 0.08
    WHEEL_BASE = 0.46

    def __init__(
        self,
        world: World,
        *,
        v_max: float = 1.2,
        omega_max: float = 1.0,
        mass: float = 25.0,
        wheel_radius: float = 0.12,
        track_multiplier: float = 1.5,
        max_wheel_torque: float = 20.0,
        wheel_friction: float = 1.0,
        lateral_friction_scale: float = 0.3,
    ) -> None:
        track = self.WIDTH - self.WHEEL_WIDTH
        wx, wy, wz = 0.5 * self.WHEEL_BASE, 0.5 * track, -0.02
        body, wheels, _ = _wheeled_multibody(
            world,
            chassis_size=(self.LENGTH - 0.1, track - self.WHEEL_WIDTH - 0.02, 0.12),
            chassis_mass=mass - 4.0,
            chassis_rgba=(0.25, 0.32, 0.2, 1.0),
            wheel_positions=[(wx, wy, wz), (-wx, wy, wz), (wx, -wy, wz), (-wx, -wy, wz)],
            wheel_radius=wheel_radius,
            wheel_width=self.WHEEL_WIDTH,
            wheel_mass=1.0,
            steered=[False] * 4,
        )
        super().__init__(
            world,
            body,
            left_joints=wheels[:2],
            right_joints=wheels[2:],
            wheel_radius=wheel_radius,
            track_width=track,
            track_multiplier=track_multiplier,
            max_wheel_torque=max_wheel_torque,
            wheel_friction=wheel_friction,
            lateral_friction_scale=lateral_friction_scale,
            radius=0.5 * math.hypot(self.LENGTH, self.WIDTH),
            base_height=wheel_radius - wz,
            v_max=v_max,
            omega_max=omega_max,
        )


@dataclass(frozen=True)
class IcrKinematicModel:
    """Skid-steer kinematics with instantaneous centres of rotation (Mandow et al., 2007).

    Eqs. 2-5 of Júnior et al. (TD3 paper): the body velocities are a linear map ``A`` of the
    tread (wheel rim) speeds (v_l, v_r), with ICR coordinates x_ICRl, x_ICRr (lateral, in
    Mandow's frame whose x axis points to the robot's right) and y_ICRv (longitudinal). With
    χ = L / (x_ICRr - x_ICRl) (eq. 4) and e = (x_ICRr + x_ICRl) / (x_ICRr - x_ICRl) (eq. 5),

        v     = ((1 + e) α_l v_l + (1 - e) α_r v_r) / 2
        ω     = χ (α_r v_r - α_l v_l) / L
        v_lat = -y_ICRv ω            (lateral speed, positive to the left)

    χ = 1, e = 0, y_ICRv = 0, α = 1 is the ideal differential drive (eq. 1 with d = L/2).

    Attributes:
        track_width: L, the lateral distance between the tread centre lines (m).
        chi: ICR expansion factor χ, 0 < χ <= 1; lower means more slip.
        e: ICR eccentricity e, -1 < e < 1; non-zero for asymmetric loading.
        y_icr: y_ICRv, longitudinal ICR coordinate (m, forward positive).
        alpha_l, alpha_r: tread correction factors α_l, α_r (tyre pressure, wear).
    """

    track_width: float
    chi: float = 1.0
    e: float = 0.0
    y_icr: float = 0.0
    alpha_l: float = 1.0
    alpha_r: float = 1.0

    def __post_init__(self) -> None:
        if not self.track_width > 0.0:
            raise ValueError(f"track_width must be > 0, got {self.track_width!r}")
        if not 0.0 < self.chi <= 1.0:
            raise ValueError(f"chi must be in (0, 1], got {self.chi!r}")
        if not -1.0 < self.e < 1.0:
            raise ValueError(f"e must be in (-1, 1), got {self.e!r}")

    @property
    def x_icr_l(self) -> float:
        """x_ICRl, lateral coordinate of the left tread's ICR (m, Mandow's frame)."""
        return 0.5 * (self.e - 1.0) * self.track_width / self.chi

    @property
    def x_icr_r(self) -> float:
        """x_ICRr, lateral coordinate of the right tread's ICR (m, Mandow's frame)."""
        return 0.5 * (self.e + 1.0) * self.track_width / self.chi

    def forward(self, v_left: float, v_right: float) -> tuple[float, float, float]:
        """Body velocities (v forward, v_lat leftward, ω) from tread speeds (eqs. 2-3)."""
        left, right = self.alpha_l * v_left, self.alpha_r * v_right
        omega = self.chi * (right - left) / self.track_width
        v = 0.5 * ((1.0 + self.e) * left + (1.0 - self.e) * right)
        return v, -self.y_icr * omega, omega

    def inverse(self, v: float, omega: float) -> tuple[float, float]:
        """Tread speeds (v_l, v_r) that produce forward speed ``v`` and yaw rate ``omega``."""
        w = omega * self.track_width / self.chi
        return (v - 0.5 * (1.0 - self.e) * w) / self.alpha_l, (
            v + 0.5 * (1.0 + self.e) * w
        ) / self.alpha_r


def estimate_icr_parameters(
    wheel_left: np.ndarray,
    wheel_right: np.ndarray,
    v: np.ndarray,
    omega: np.ndarray,
    *,
    track_width: float,
    v_lateral: np.ndarray | None = None,
) -> IcrKinematicModel:
    """Least-squares χ and e (and y_ICRv when lateral speeds are given) from logged data.

    Assumes α_l = α_r = 1 (the usual simplification). From :class:`IcrKinematicModel`,
    ω = χ (v_r - v_l) / L and v - (v_l + v_r) / 2 = e (v_l - v_r) / 2 are each linear in one
    unknown, so both fits are closed-form; v_lat = -y_ICRv ω gives y_ICRv.

    Args:
        wheel_left, wheel_right: tread (wheel rim) speeds, m/s, one per sample.
        v, omega: measured forward speed (m/s) and yaw rate (rad/s) per sample.
        track_width: L, the lateral distance between the tread centre lines (m).
        v_lateral: measured lateral speed (m/s, leftward), optional.

    Raises:
        ValueError: when the samples hold no turning (v_r = v_l throughout).
    """
    left, right = np.asarray(wheel_left, float), np.asarray(wheel_right, float)
    v, omega = np.asarray(v, float), np.asarray(omega, float)
    u = (right - left) / track_width
    if not np.dot(u, u) > 1e-12:
        raise ValueError("wheel_left and wheel_right never differ: chi and e need turning data")
    chi = float(np.dot(u, omega) / np.dot(u, u))
    w = 0.5 * (left - right)
    e = float(np.dot(w, v - 0.5 * (left + right)) / np.dot(w, w))
    y_icr = 0.0
    if v_lateral is not None and np.dot(omega, omega) > 1e-12:
        y_icr = float(-np.dot(omega, np.asarray(v_lateral, float)) / np.dot(omega, omega))
    return IcrKinematicModel(track_width=track_width, chi=min(chi, 1.0), e=e, y_icr=y_icr)


class KinematicSkidSteer(Robot):
    """A fast skid-steer robot moved by an :class:`IcrKinematicModel`, without physics.

    Each control step turns (v, omega) into tread speeds, either with the ideal
    differential-drive rule on the model's track (``compensate_slip=False``: the robot then
    turns χ times slower than commanded and drifts by y_ICRv, as a naively controlled
    skid-steer does) or with the model's inverse (``compensate_slip=True``: it executes the
    command exactly). The model's forward kinematics gives the body twist, integrated exactly
    over the control period; the box body (mass 0) is moved with
    ``resetBasePositionAndOrientation``. Defaults are a Husky's size and limits. Swap the
    model at run time (e.g. per episode) by assigning :attr:`model`.

    Args:
        world: the world to add the robot to.
        model: the ICR model; default: ideal differential drive on the Husky's track.
        size: body length, width and height (m).
        v_max: largest forward speed (m/s).
        omega_max: largest yaw rate (rad/s).
        compensate_slip: map commands to tread speeds with the model's inverse.
        rgba: body colour.
    """

    def __init__(
        self,
        world: World,
        *,
        model: IcrKinematicModel | None = None,
        size: tuple[float, float, float] = (0.99, 0.67, 0.39),
        v_max: float = 1.0,
        omega_max: float = 2.0,
        compensate_slip: bool = False,
        rgba: _Rgba = (0.95, 0.75, 0.1, 1.0),
    ) -> None:
        c = world.client
        half = (0.5 * size[0], 0.5 * size[1], 0.5 * size[2])
        body = c.createMultiBody(
            baseMass=0.0,
            baseCollisionShapeIndex=c.createCollisionShape(pybullet.GEOM_BOX, halfExtents=half),
            baseVisualShapeIndex=c.createVisualShape(
                pybullet.GEOM_BOX, halfExtents=half, rgbaColor=rgba
            ),
            basePosition=(0.0, 0.0, half[2]),
        )
        super().__init__(
            world,
            body,
            radius=math.hypot(half[0], half[1]),
            base_height=half[2],
            v_max=v_max,
            omega_max=omega_max,
        )
        self.model = model or IcrKinematicModel(track_width=Husky.TRACK_WIDTH)
        self.compensate_slip = compensate_slip
        self._x = self._y = self._yaw = 0.0
        self._z = half[2]
        self._treads = (0.0, 0.0)
        self._twist = (0.0, 0.0, 0.0)
        world.add_step_callback(self._advance)

    @property
    def tread_speeds(self) -> tuple[float, float]:
        """Left and right tread speeds (m/s) of the last command."""
        return self._treads

    def reset(self, x: float, y: float, yaw: float, z: float = 0.0) -> None:
        """Place the robot at rest at (x, y) with heading ``yaw`` on ground at height ``z``."""
        self._x, self._y, self._yaw, self._z = x, y, yaw, z + self.base_height
        self._treads = (0.0, 0.0)
        self._twist = (0.0, 0.0, 0.0)
        self.world.client.resetBasePositionAndOrientation(
            self.body_id, (x, y, self._z), _yaw_quaternion(yaw)
        )

    def apply(self, v: float, omega: float) -> None:
        """Command forward speed ``v`` (m/s) and yaw rate ``omega`` (rad/s), clipped."""
        v, omega = _clip(float(v), self.v_max), _clip(float(omega), self.omega_max)
        if self.compensate_slip:
            self._treads = self.model.inverse(v, omega)
        else:
            half = 0.5 * self.model.track_width * omega
            self._treads = (v - half, v + half)
        self._twist = self.model.forward(*self._treads)

    def state(self) -> RobotState:
        """Pose and the body velocity given by the model."""
        v, v_lat, omega = self._twist
        return _planar_state(self._x, self._y, self._z, self._yaw, v, v_lat, omega)

    def _advance(self, dt: float) -> None:
        """Move by the model's body twist for one control period."""
        self._x, self._y, yaw = _integrate_twist(self._x, self._y, self._yaw, *self._twist, dt)
        self._yaw = math.atan2(math.sin(yaw), math.cos(yaw))
        pybullet.resetBasePositionAndOrientation(
            self.body_id,
            (self._x, self._y, self._z),
            _yaw_quaternion(self._yaw),
            physicsClientId=self.world.client_id,
        )


class CarLike(Robot):
    """A 1:5-scale off-road buggy: Ackermann front steering and rear-wheel drive.

    For Manderson et al. (hindsight paper), whose ground vehicle is a 1:5 RC buggy steered
    by servo; the paper gives no dimensions, so the defaults are typical of that scale. The
    command is explicit and normalised: ``apply(throttle, steering)`` with both in [-1, 1].
    Throttle sets the rear wheels' target speed to ``throttle * v_max`` (velocity motors,
    ``max_wheel_torque`` each); steering sets the steering angle ``steering * max_steer``
    (positive turns left), split between the front wheels by the Ackermann condition so both
    axles share one turning centre. :attr:`omega_max` is the kinematic-bicycle yaw rate at
    full speed and full lock, v_max tan(max_steer) / wheelbase.

    Args:
        world: the world to add the robot to.
        wheelbase: distance between the axles (m).
        track: distance between left and right wheel centres (m).
        wheel_radius: wheel radius (m).
        mass: total mass (kg); 0.5 kg of it in each wheel.
        v_max: rear-wheel rim speed at full throttle (m/s).
        max_steer: steering angle at full lock (rad).
        max_wheel_torque: velocity-motor force limit per rear wheel (N m).
        wheel_friction: lateral friction coefficient of the wheels.
    """

    command_names = ("throttle", "steering")

    def __init__(
        self,
        world: World,
        *,
        wheelbase: float = 0.52,
        track: float = 0.42,
        wheel_radius: float = 0.1,
        mass: float = 10.0,
        v_max: float = 2.0,
        max_steer: float = 0.5,
        max_wheel_torque: float = 8.0,
        wheel_friction: float = 1.0,
    ) -> None:
        if not 0.0 < max_steer < math.pi / 2:
            raise ValueError(f"max_steer must be in (0, pi/2), got {max_steer!r}")
        wx, wy, wz = 0.5 * wheelbase, 0.5 * track, -0.03
        body, wheels, steers = _wheeled_multibody(
            world,
            chassis_size=(wheelbase + 0.2, track - 0.12, 0.1),
            chassis_mass=mass - 2.0,
            chassis_rgba=(0.75, 0.15, 0.12, 1.0),
            wheel_positions=[(wx, wy, wz), (wx, -wy, wz), (-wx, wy, wz), (-wx, -wy, wz)],
            wheel_radius=wheel_radius,
            wheel_width=0.08,
            wheel_mass=0.5,
            steered=[True, True, False, False],
        )
        super().__init__(
            world,
            body,
            radius=0.5 * math.hypot(wheelbase + 2 * wheel_radius, track + 0.08),
            base_height=wheel_radius - wz,
            v_max=v_max,
            omega_max=v_max * math.tan(max_steer) / wheelbase,
        )
        self.wheelbase = float(wheelbase)
        self.track = float(track)
        self.wheel_radius = float(wheel_radius)
        self.max_steer = float(max_steer)
        self.max_wheel_torque = float(max_wheel_torque)
        self._drive_joints = wheels[2:]
        self._steer_joints = steers
        self._wheels = wheels
        c = world.client
        for joint in wheels:
            c.changeDynamics(body, joint, lateralFriction=wheel_friction, rollingFriction=0.0)

    @property
    def command_low(self) -> np.ndarray:
        """Lower bounds of (throttle, steering)."""
        return np.array([-1.0, -1.0], dtype=np.float32)

    @property
    def command_high(self) -> np.ndarray:
        """Upper bounds of (throttle, steering)."""
        return np.array([1.0, 1.0], dtype=np.float32)

    def steering_angles(self, steering: float) -> tuple[float, float]:
        """Left and right front-wheel angles (rad) for a normalised steering command."""
        delta = _clip(float(steering), 1.0) * self.max_steer
        if abs(delta) < 1e-9:
            return 0.0, 0.0
        turn_radius = self.wheelbase / math.tan(delta)
        half = 0.5 * self.track
        return (
            math.atan(self.wheelbase / (turn_radius - half)),
            math.atan(self.wheelbase / (turn_radius + half)),
        )

    def reset(self, x: float, y: float, yaw: float, z: float = 0.0) -> None:
        """Place the car at rest at (x, y) heading ``yaw``, just above ground at height z."""
        c = self.world.client
        c.resetBasePositionAndOrientation(
            self.body_id, (x, y, z + self.base_height + 0.005), _yaw_quaternion(yaw)
        )
        c.resetBaseVelocity(self.body_id, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0))
        for joint in self._wheels + self._steer_joints:
            c.resetJointState(self.body_id, joint, 0.0, 0.0)
        self.apply(0.0, 0.0)

    def apply(self, throttle: float, steering: float) -> None:
        """Command normalised ``throttle`` and ``steering`` (positive: left), both clipped."""
        speed = _clip(float(throttle), 1.0) * self.v_max / self.wheel_radius
        cid = self.world.client_id
        pybullet.setJointMotorControlArray(
            self.body_id,
            self._drive_joints,
            pybullet.VELOCITY_CONTROL,
            targetVelocities=[speed, speed],
            forces=[self.max_wheel_torque] * 2,
            physicsClientId=cid,
        )
        pybullet.setJointMotorControlArray(
            self.body_id,
            self._steer_joints,
            pybullet.POSITION_CONTROL,
            targetPositions=list(self.steering_angles(steering)),
            forces=[20.0, 20.0],
            physicsClientId=cid,
        )

    def state(self) -> RobotState:
        """Pose and velocity of the simulated chassis."""
        return _dynamic_state(self.world.client_id, self.body_id)
