"""Pressure->depth and NED/FRD->ENU/FLU conversions of the drivers (no ROS)."""
import math

from buoy_drivers import conversions as c
import pytest

G = 9.80665


def test_depth_is_zero_at_the_surface_and_one_metre_per_rho_g():
    assert c.depth_from_pressure(101325.0, 101325.0, 1025.0, G) == 0.0
    assert c.depth_from_pressure(
        101325.0 + 1025.0 * G * 3.5, 101325.0, 1025.0, G
    ) == pytest.approx(3.5)
    assert (
        c.depth_from_pressure(101000.0, 101325.0, 1025.0, G) < 0
    ), 'above the surface is negative depth'
    assert c.depth_variance((1025.0 * G) ** 2, 1025.0, G) == pytest.approx(1.0)


def enu_euler(yaw, pitch, roll):
    return c.euler_zyx_from_quaternion(c.enu_flu_from_ned_frd(yaw, pitch, roll))


def test_level_facing_north_is_yaw_90_in_enu():
    yaw, pitch, roll = enu_euler(0.0, 0.0, 0.0)
    assert (yaw, pitch, roll) == pytest.approx((math.pi / 2, 0.0, 0.0), abs=1e-12)


def test_nose_down_is_positive_pitch_about_flu_y():
    nose_down_ned = math.radians(-20.0)          # NED/FRD: nose-up positive
    _, pitch, _ = enu_euler(0.0, nose_down_ned, 0.0)
    assert pitch == pytest.approx(math.radians(20.0))


def test_roll_keeps_its_sign_and_yaw_is_mirrored():
    yaw, pitch, roll = enu_euler(math.radians(30.0), math.radians(5.0), math.radians(10.0))
    assert yaw == pytest.approx(math.radians(60.0))
    assert pitch == pytest.approx(math.radians(-5.0))
    assert roll == pytest.approx(math.radians(10.0))


def test_quaternion_is_unit_with_non_negative_w():
    for angles in [(3.0, 1.2, -2.5), (-3.1, -0.3, 3.1), (0.0, 0.0, 0.0)]:
        q = c.enu_flu_from_ned_frd(*angles)
        assert sum(x * x for x in q) == pytest.approx(1.0)
        assert q[0] >= 0


def test_gravity_at_rest_is_up_in_flu():
    assert c.flu_from_frd((0.0, 0.0, -G)) == (0.0, -0.0, G)
    assert c.flu_from_frd((1.0, 2.0, 3.0)) == (1.0, -2.0, -3.0)


def test_euler_round_trip():
    for yaw, pitch, roll in [(0.3, -0.2, 0.1), (-2.0, 1.0, -3.0)]:
        assert c.euler_zyx_from_quaternion(c.quaternion_from_euler_zyx(yaw, pitch, roll)) == \
            pytest.approx((yaw, pitch, roll))


def test_diagonal_covariance():
    assert c.diagonal_covariance(0.1) == pytest.approx([0.01, 0, 0, 0, 0.01, 0, 0, 0, 0.01])
    assert c.diagonal_covariance(0.0) == [0.0] * 9
