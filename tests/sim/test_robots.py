"""Robots against hand-computed motion: diff-drive arcs, Husky skid-steer, ICR model, flips."""

from __future__ import annotations

import math

import numpy as np
import pybullet
import pytest

from roughnav.sim.robots import (
    CarLike,
    DiffDrive,
    Husky,
    IcrKinematicModel,
    Jaguar4x4,
    KinematicSkidSteer,
    estimate_icr_parameters,
)
from roughnav.sim.world import World


def _run(world: World, seconds: float) -> None:
    for _ in range(round(seconds / world.control_dt)):
        world.step()


def test_diffdrive_straight_line(world: World) -> None:
    robot = DiffDrive(world, v_max=0.5)
    robot.reset(1.0, 2.0, 0.5)
    robot.apply(0.2, 0.0)
    _run(world, 1.0)
    s = robot.state()
    assert (s.x, s.y, s.yaw) == pytest.approx(
        (1.0 + 0.2 * math.cos(0.5), 2.0 + 0.2 * math.sin(0.5), 0.5)
    )
    assert s.v == pytest.approx(0.2)
    assert s.lin_vel[:2] == pytest.approx((0.2 * math.cos(0.5), 0.2 * math.sin(0.5)))
    pos, orn = world.client.getBasePositionAndOrientation(robot.body_id)
    assert pos[:2] == pytest.approx((s.x, s.y))
    assert world.client.getEulerFromQuaternion(orn)[2] == pytest.approx(0.5)


def test_diffdrive_spins_in_place(world: World) -> None:
    robot = DiffDrive(world)
    robot.reset(0.0, 0.0, 0.5)
    robot.apply(0.0, 1.0)
    _run(world, 1.0)
    s = robot.state()
    assert (s.x, s.y, s.yaw, s.omega) == pytest.approx((0.0, 0.0, 1.5, 1.0))


def test_diffdrive_follows_the_exact_arc(world: World) -> None:
    robot = DiffDrive(world, v_max=0.5)
    robot.reset(0.0, 0.0, 0.0)
    robot.apply(0.2, 0.5)
    _run(world, 1.0)
    s = robot.state()
    radius = 0.2 / 0.5
    assert (s.x, s.y, s.yaw) == pytest.approx(
        (radius * math.sin(0.5), radius * (1.0 - math.cos(0.5)), 0.5)
    )
    left, right = robot.wheel_speeds
    assert (left, right) == pytest.approx((0.2 - 0.5 * 0.08, 0.2 + 0.5 * 0.08))


def test_diffdrive_clips_commands_to_its_limits(world: World) -> None:
    robot = DiffDrive(world, v_max=0.5, omega_max=0.5)
    robot.reset(0.0, 0.0, 0.0)
    robot.apply(3.0, -3.0)
    s = robot.state()
    assert (s.v, s.omega) == (0.5, -0.5)
    assert robot.command_high.tolist() == [0.5, 0.5]


def test_dynamic_diffdrive_is_stopped_by_a_wall(world: World) -> None:
    c = world.client
    half = (0.05, 1.0, 0.3)
    c.createMultiBody(
        0.0, c.createCollisionShape(pybullet.GEOM_BOX, halfExtents=half), -1, (1.05, 0.0, 0.3)
    )
    robot = DiffDrive(world, mode="dynamic", v_max=0.5)
    robot.reset(0.0, 0.0, 0.0)
    robot.apply(0.5, 0.0)
    _run(world, 1.0)
    assert robot.state().x == pytest.approx(0.5, abs=0.03)
    _run(world, 2.0)
    assert robot.state().x == pytest.approx(1.0 - robot.radius, abs=0.03)


def test_husky_drives_forward_and_turns_the_commanded_way(world: World) -> None:
    husky = Husky(world)
    husky.reset(0.0, 0.0, 0.0)
    _run(world, 0.3)
    husky.apply(0.5, 0.0)
    _run(world, 2.0)
    s = husky.state()
    assert s.x == pytest.approx(1.0, abs=0.15)
    assert abs(s.y) < 0.05
    assert s.v == pytest.approx(0.5, abs=0.05)
    husky.apply(0.0, 1.0)
    _run(world, 1.0)
    left_turn = husky.state().yaw
    assert 0.3 < left_turn < 1.8
    husky.apply(0.0, -1.0)
    _run(world, 1.0)
    assert husky.state().yaw < left_turn - 0.3


def test_husky_wheel_speeds_follow_the_differential_drive_formula(world: World) -> None:
    husky = Husky(world)
    husky.reset(0.0, 0.0, 0.0)
    husky.apply(0.4, 0.6)
    half_track = 0.5 * 0.5708 * 1.875
    expected = ((0.4 - 0.6 * half_track) / 0.17775, (0.4 + 0.6 * half_track) / 0.17775)
    assert husky.wheel_speeds_commanded == pytest.approx(expected)
    _run(world, 0.5)
    assert husky.wheel_speeds_measured() == pytest.approx(expected, rel=0.05)
    husky.apply(5.0, 0.0)
    assert husky.wheel_speeds_commanded == pytest.approx((1.0 / 0.17775, 1.0 / 0.17775))


def test_icr_model_equal_tread_speeds_drive_straight() -> None:
    model = IcrKinematicModel(track_width=0.5, chi=0.7, e=0.3, y_icr=0.1)
    assert model.forward(0.8, 0.8) == pytest.approx((0.8, 0.0, 0.0))


def test_icr_model_opposite_tread_speeds_spin_in_place() -> None:
    model = IcrKinematicModel(track_width=0.5, chi=0.8)
    # Eqs. 2-5: omega = chi (v_r - v_l) / L = 0.8 * 2 * 0.4 / 0.5.
    assert model.forward(-0.4, 0.4) == pytest.approx((0.0, 0.0, 1.28))
    assert IcrKinematicModel(track_width=0.5, chi=0.8, e=0.25).forward(-0.4, 0.4)[0] == (
        pytest.approx(-0.25 * 0.4)
    )


def test_icr_model_coordinates_match_eqs_4_and_5() -> None:
    model = IcrKinematicModel(track_width=0.6, chi=0.75, e=-0.2)
    span = model.x_icr_r - model.x_icr_l
    assert 0.6 / span == pytest.approx(0.75)
    assert (model.x_icr_r + model.x_icr_l) / span == pytest.approx(-0.2)
    ideal = IcrKinematicModel(track_width=0.6)
    assert ideal.forward(0.2, 0.5) == pytest.approx((0.35, 0.0, 0.5))


def test_icr_model_inverse_undoes_forward() -> None:
    model = IcrKinematicModel(track_width=0.57, chi=0.55, e=0.1, alpha_l=0.95, alpha_r=1.05)
    left, right = model.inverse(0.6, -0.8)
    v, _, omega = model.forward(left, right)
    assert (v, omega) == pytest.approx((0.6, -0.8))


def test_icr_estimator_recovers_chi_e_and_y_icr_from_noisy_logs() -> None:
    rng = np.random.default_rng(3)
    truth = IcrKinematicModel(track_width=0.57, chi=0.6, e=0.1, y_icr=0.05)
    left, right = rng.uniform(-1.0, 1.0, 400), rng.uniform(-1.0, 1.0, 400)
    v, v_lat, omega = np.array([truth.forward(a, b) for a, b in zip(left, right, strict=True)]).T
    noisy = [x + rng.normal(0.0, 0.01, x.shape) for x in (v, v_lat, omega)]
    fit = estimate_icr_parameters(
        left, right, noisy[0], noisy[2], track_width=0.57, v_lateral=noisy[1]
    )
    assert (fit.chi, fit.e, fit.y_icr) == pytest.approx((0.6, 0.1, 0.05), abs=0.01)


def test_icr_estimator_needs_turning_data() -> None:
    speeds = np.full(10, 0.5)
    with pytest.raises(ValueError, match="turning"):
        estimate_icr_parameters(speeds, speeds, speeds, np.zeros(10), track_width=0.5)


def test_kinematic_skid_steer_turns_chi_times_slower_unless_compensated(world: World) -> None:
    model = IcrKinematicModel(track_width=Husky.TRACK_WIDTH, chi=0.5)
    naive = KinematicSkidSteer(world, model=model)
    naive.reset(0.0, 0.0, 0.0)
    naive.apply(0.0, 1.0)
    compensated = KinematicSkidSteer(world, model=model, compensate_slip=True)
    compensated.reset(5.0, 0.0, 0.0)
    compensated.apply(0.0, 1.0)
    _run(world, 1.0)
    assert naive.state().yaw == pytest.approx(0.5)
    assert compensated.state().yaw == pytest.approx(1.0)
    assert (compensated.state().x, compensated.state().y) == pytest.approx((5.0, 0.0))
    naive.reset(0.0, 0.0, 0.0)
    naive.apply(0.8, 0.0)
    _run(world, 1.0)
    assert (naive.state().x, naive.state().y) == pytest.approx((0.8, 0.0))


def test_jaguar_rests_on_its_wheels_drives_and_detects_a_flip(world: World) -> None:
    jaguar = Jaguar4x4(world)
    jaguar.reset(0.0, 0.0, 0.0)
    _run(world, 0.5)
    s = jaguar.state()
    assert s.z == pytest.approx(jaguar.base_height, abs=0.01)
    assert not jaguar.is_flipped()
    jaguar.apply(1.0, 0.0)
    _run(world, 1.0)
    assert jaguar.state().v == pytest.approx(1.0, abs=0.1)
    rolled = world.client.getQuaternionFromEuler((math.pi / 2, 0.0, 0.3))
    world.client.resetBasePositionAndOrientation(jaguar.body_id, (0.0, 0.0, 0.3), rolled)
    assert jaguar.is_flipped()
    total = sum(world.client.getDynamicsInfo(jaguar.body_id, j)[0] for j in range(-1, 4))
    assert total == pytest.approx(25.0)


def test_car_drives_on_throttle_and_turns_left_on_positive_steering(world: World) -> None:
    car = CarLike(world)
    assert car.command_names == ("throttle", "steering")
    car.reset(0.0, 0.0, 0.0)
    car.apply(0.5, 0.0)
    _run(world, 1.5)
    s = car.state()
    assert s.v == pytest.approx(1.0, abs=0.1)
    assert abs(s.yaw) < 0.05
    car.apply(0.5, 1.0)
    _run(world, 1.0)
    s = car.state()
    assert s.omega == pytest.approx(s.v * math.tan(car.max_steer) / car.wheelbase, rel=0.15)


def test_car_ackermann_angles_share_one_turning_centre(world: World) -> None:
    car = CarLike(world)
    left, right = car.steering_angles(0.6)
    assert left > right > 0.0
    half = 0.5 * car.track
    assert car.wheelbase / math.tan(left) + half == pytest.approx(
        car.wheelbase / math.tan(right) - half
    )
    assert car.steering_angles(-0.6) == pytest.approx((-right, -left))


def test_diffdrive_v_min_bounds_the_command_range_and_the_clip():
    from roughnav.sim.robots import DiffDrive
    from roughnav.sim.world import World

    with World(physics_hz=10.0, substeps=1) as world:
        robot = DiffDrive(world, v_max=0.5, omega_max=0.5, v_min=0.0)
        np.testing.assert_allclose(robot.command_low, [0.0, -0.5])
        np.testing.assert_allclose(robot.command_high, [0.5, 0.5])
        robot.reset(0.0, 0.0, 0.0)
        robot.apply(-0.3, 0.0)  # reversing is clipped to a stop
        world.step()
        assert robot.state().x == pytest.approx(0.0)
