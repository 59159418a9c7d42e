"""The 1:5 off-road buggy with Ackermann steering and rear-wheel drive, :class:`CarLike`."""

from __future__ import annotations

import math

import numpy as np
import pybullet

from roughnav.sim.robots.base import (
    Robot,
    RobotState,
    _clip,
    _dynamic_state,
    _wheeled_multibody,
    _yaw_quaternion,
)
from roughnav.sim.world import World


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
