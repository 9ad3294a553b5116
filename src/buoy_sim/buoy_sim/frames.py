"""
The buoy's moving frames as transforms (no ROS): what the plant publishes on /tf.

REP 105 ``odom`` is ENU-like with x along the model's X and z up (z = -Z); ``base_link`` is
the body, FLU, at the sphere's geometric centre. In the vertical plane every rotation is
about the body's y axis (left), where a positive angle is nose-down: the model's pitch
theta, and the wing angle alpha_w (positive leading edge down) of ``wing_link`` about the
wing axis, which passes through the centre. The sensor frames fixed in ``base_link`` are
the vehicle's mechanical description (buoy_bringup ``config/frames.yaml``, the frames node).
"""
from dataclasses import dataclass
import math

ODOM_FRAME = 'odom'
BODY_FRAME = 'base_link'
WING_FRAME = 'wing_link'


@dataclass(frozen=True)
class Transform:
    """``child`` in ``parent``: translation (m) and rotation quaternion (x, y, z, w)."""

    parent: str
    child: str
    translation: tuple
    rotation: tuple = (0.0, 0.0, 0.0, 1.0)


def rotation_about_y(angle: float) -> tuple:
    """Quaternion (x, y, z, w) of a rotation by ``angle`` (rad) about y (FLU: nose-down)."""
    return (0.0, math.sin(angle / 2.0), 0.0, math.cos(angle / 2.0))


def body_in_odom(state) -> Transform:
    """``odom`` -> ``base_link`` of a plant state (fields x, z, theta of the model frames)."""
    return Transform(ODOM_FRAME, BODY_FRAME, (state.x, 0.0, -state.z),
                     rotation_about_y(state.theta))


def wing_in_body(wing_angle: float) -> Transform:
    """``base_link`` -> ``wing_link``: the wing turned by alpha_w (rad) about the wing axis."""
    return Transform(BODY_FRAME, WING_FRAME, (0.0, 0.0, 0.0), rotation_about_y(wing_angle))
