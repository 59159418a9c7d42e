"""Simulated skid-steer vehicles: the wheel-velocity-controlled base and the Husky URDF."""

from __future__ import annotations

import copy
import functools
import hashlib
import math
import os
import tempfile
import xml.etree.ElementTree as ET
from collections.abc import Sequence
from typing import Literal

import pybullet
import pybullet_data

from roughnav.sim.robots.base import Robot, RobotState, _clip, _dynamic_state, _yaw_quaternion
from roughnav.sim.world import World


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
