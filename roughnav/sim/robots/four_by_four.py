"""The Jaguar-4x4-sized rough-terrain skid-steer of primitive shapes, :class:`Jaguar4x4`."""

from __future__ import annotations

import math

from roughnav.sim.robots.base import _wheeled_multibody
from roughnav.sim.robots.skid_steer import _SkidSteer
from roughnav.sim.world import World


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
