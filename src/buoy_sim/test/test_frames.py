"""The transforms the plant publishes on /tf (computed without ROS, so testable without tf2)."""
import math

from buoy_model import Plant
from buoy_sim.frames import body_in_odom, rotation_about_y, wing_in_body
import pytest


def rotate(quaternion, vector):
    """``vector`` rotated by the unit ``quaternion`` (x, y, z, w)."""
    x, y, z, w = quaternion
    vx, vy, vz = vector
    # v' = v + 2 w (q x v) + 2 q x (q x v)
    cx, cy, cz = y * vz - z * vy, z * vx - x * vz, x * vy - y * vx
    ccx, ccy, ccz = y * cz - z * cy, z * cx - x * cz, x * cy - y * cx
    return (vx + 2 * (w * cx + ccx), vy + 2 * (w * cy + ccy), vz + 2 * (w * cz + ccz))


def test_body_in_odom_is_enu_with_z_up_and_a_nose_down_pitch_about_y():
    theta = math.radians(20.0)
    state = Plant(initial_state=[3.0, 4.0, theta, 0.0, 0.0, 0.0]).state
    body = body_in_odom(state)
    assert (body.parent, body.child) == ('odom', 'base_link')
    assert body.translation == (3.0, 0.0, -4.0)          # 4 m deep: z = -4 in ENU
    nose = rotate(body.rotation, (1.0, 0.0, 0.0))        # body x (forward) seen in odom
    assert nose == pytest.approx((math.cos(theta), 0.0, -math.sin(theta)))   # points down
    assert sum(c * c for c in body.rotation) == pytest.approx(1.0)


def test_the_wing_turns_leading_edge_down_for_a_positive_alpha_w():
    wing = wing_in_body(math.radians(30.0))
    assert (wing.parent, wing.child) == ('base_link', 'wing_link')
    assert wing.translation == (0.0, 0.0, 0.0)
    chord = rotate(wing.rotation, (1.0, 0.0, 0.0))
    assert chord[2] < 0.0 and chord[0] == pytest.approx(math.cos(math.radians(30.0)))
    assert rotation_about_y(0.0) == (0.0, 0.0, 0.0, 1.0)
