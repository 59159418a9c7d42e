"""Skid-steer ICR kinematics (Mandow et al.): the model, its fit, and a robot it drives."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pybullet

from roughnav.sim.robots.base import (
    Robot,
    RobotState,
    _clip,
    _integrate_twist,
    _planar_state,
    _Rgba,
    _yaw_quaternion,
)
from roughnav.sim.robots.skid_steer import Husky
from roughnav.sim.world import World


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
