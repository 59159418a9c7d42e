"""The notebook's exercises (see :mod:`roughnav.exercises`): each checked against the package."""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

from roughnav.envs.rewards import StepContext
from roughnav.envs.skid_steer import Td3Reward, break_even_gamma
from roughnav.exercises import Exercise, close
from roughnav.sim.robots import Husky
from roughnav.sim.world import World


def eq11(distance: float, heading_error: float, v: float, omega: float) -> float:
    """The env's eq. 11 reward of a step that neither arrives nor collides."""
    ctx = StepContext(
        distance=distance,
        prev_distance=distance,
        heading_error=heading_error,
        min_range=2.0,
        clearance=2.0,
        reached=False,
        collided=False,
        flipped=False,
        v=v,
        omega=omega,
        v_max=1.0,
        omega_max=2.0,
        dt=0.1,
    )
    return sum(Td3Reward()(ctx).values())


def _check_reward(answer: Any, context: Mapping[str, Any]) -> tuple[bool, str]:
    return close(answer, eq11(2.0, 0.5, 0.8, -0.4), 1e-4)


def _check_gamma(answer: Any, context: Mapping[str, Any]) -> tuple[bool, str]:
    want = break_even_gamma()
    if abs(float(answer) - want) <= 1e-3:
        return True, (
            f"gamma = {want:.4f}: above it, stopping 0.5 m short of the goal for ever "
            "out-earns arriving, which is why the quick profile uses 0.97 and not the "
            "paper's 0.99999 (see the deviations table)."
        )
    return False, f"{float(answer):.4f} is not it."


def husky_wheel_speeds(v: float, omega: float) -> tuple[float, float]:
    """The wheel angular speeds (rad/s, left and right) the package's Husky commands."""
    with World() as world:
        return Husky(world).wheel_speeds_for(v, omega)


def _check_wheels(answer: Any, context: Mapping[str, Any]) -> tuple[bool, str]:
    left, right = (float(a) for a in answer)
    want = husky_wheel_speeds(0.5, 1.0)
    if math.isclose(left, want[0], abs_tol=1e-3) and math.isclose(right, want[1], abs_tol=1e-3):
        return True, (
            f"left {want[0]:.3f} and right {want[1]:.3f} rad/s: the effective track "
            "(1.875 x 0.5708 m) makes the wheels turn harder than a differential "
            "drive's would, to make up for the skid."
        )
    if math.isclose(left, want[1], abs_tol=1e-3) and math.isclose(right, want[0], abs_tol=1e-3):
        return (
            False,
            "left and right are swapped: a positive omega (to the left) speeds up the right.",
        )
    return False, f"({left:.3f}, {right:.3f}) rad/s is not it."


EXERCISES = {
    "eq11_reward": Exercise(
        "Exercise 1 (the eq. 11 reward by hand)",
        "without an arrival or a collision the reward is 1/d + cos(theta) + v - |omega| "
        "(envs/skid_steer.py, Td3Reward).",
        _check_reward,
    ),
    "break_even_gamma": Exercise(
        "Exercise 2 (the discount that makes lingering pay)",
        "standing still facing the goal at d = 0.5 m earns 1/d + cos 0 = 3 every step, worth "
        "3 / (1 - gamma) for ever; find the gamma where that equals the +100 of arriving.",
        _check_gamma,
    ),
    "wheel_speeds": Exercise(
        "Exercise 3 (skid-steer kinematics)",
        "each side's speed is (v -/+ omega L_eff / 2) / r with L_eff = track_multiplier x "
        "TRACK_WIDTH and r = WHEEL_RADIUS (sim/robots/skid_steer.py, Husky).",
        _check_wheels,
    ),
}
