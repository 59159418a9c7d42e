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

Modules: ``base`` (:class:`Robot`, :class:`RobotState`, shared helpers), ``diff_drive``,
``skid_steer`` (the wheel-driven skid-steer base and :class:`Husky`), ``icr``
(:class:`IcrKinematicModel`, its fit and :class:`KinematicSkidSteer`), ``four_by_four``
(:class:`Jaguar4x4`) and ``car_like``; import the names from this package.
"""

from __future__ import annotations

from roughnav.sim.robots.base import RAY_MASK, ROBOT_COLLISION_GROUP, Robot, RobotState
from roughnav.sim.robots.car_like import CarLike
from roughnav.sim.robots.diff_drive import DiffDrive
from roughnav.sim.robots.four_by_four import Jaguar4x4
from roughnav.sim.robots.icr import IcrKinematicModel, KinematicSkidSteer, estimate_icr_parameters
from roughnav.sim.robots.skid_steer import Husky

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
