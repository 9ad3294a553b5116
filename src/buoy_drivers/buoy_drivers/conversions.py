"""
Unit and frame conversions of the drivers (no ROS here).

Pressure to depth (hydrostatic, constant density)::

    depth = (p - p_atm) / (rho * g)            [m, positive down]
    var(depth) = var(p) / (rho * g)^2

VectorNav NED/FRD to REP 103 ENU/FLU. The sensor gives the 3-2-1 Euler angles (yaw,
pitch, roll) of its body frame FRD (x forward, y right, z down) relative to NED, and
body vectors in FRD. ROS wants the orientation of FLU (x forward, y left, z up)
relative to ENU, and body vectors in FLU::

    q_ENU_FLU = q_ENU_NED * q_NED_FRD * q_FRD_FLU
    q_ENU_NED: 180 deg about (1, 1, 0)/sqrt(2)  (swaps x/y, flips z)
    q_FRD_FLU: 180 deg about x                  (flips y and z)
    v_FLU = (v_x, -v_y, -v_z)

So roll is unchanged, pitch changes sign (nose-up is positive in NED/FRD, nose-down is
positive about FLU's y axis), and yaw_ENU = pi/2 - yaw_NED. The accelerometer's specific
force at rest, level, is (0, 0, -g) in FRD and therefore (0, 0, +g) in FLU.
"""
import math

STANDARD_GRAVITY = 9.80665    # m/s^2, standard acceleration of gravity (CGPM 1901)

_HALF_SQRT2 = math.sqrt(0.5)
Q_ENU_NED = (0.0, _HALF_SQRT2, _HALF_SQRT2, 0.0)    # (w, x, y, z)
Q_FRD_FLU = (0.0, 1.0, 0.0, 0.0)


def depth_from_pressure(pressure: float, atmospheric_pressure: float, water_density: float,
                        gravity: float) -> float:
    """Depth in metres (positive down) of an absolute pressure in Pa."""
    return (pressure - atmospheric_pressure) / (water_density * gravity)


def depth_variance(pressure_variance: float, water_density: float, gravity: float) -> float:
    """Variance of the depth in m^2 from the pressure variance in Pa^2."""
    return pressure_variance / (water_density * gravity) ** 2


def quaternion_multiply(a, b) -> tuple:
    """Hamilton product a*b of (w, x, y, z) quaternions."""
    aw, ax, ay, az = a
    bw, bx, by, bz = b
    return (aw * bw - ax * bx - ay * by - az * bz,
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw)


def quaternion_from_euler_zyx(yaw: float, pitch: float, roll: float) -> tuple:
    """(w, x, y, z) of the rotation Rz(yaw) * Ry(pitch) * Rx(roll)."""
    cy, sy = math.cos(yaw / 2), math.sin(yaw / 2)
    cp, sp = math.cos(pitch / 2), math.sin(pitch / 2)
    cr, sr = math.cos(roll / 2), math.sin(roll / 2)
    return (cr * cp * cy + sr * sp * sy,
            sr * cp * cy - cr * sp * sy,
            cr * sp * cy + sr * cp * sy,
            cr * cp * sy - sr * sp * cy)


def euler_zyx_from_quaternion(q) -> tuple:
    """(yaw, pitch, roll) of a (w, x, y, z) quaternion, inverse of quaternion_from_euler_zyx."""
    w, x, y, z = q
    yaw = math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))
    pitch = math.asin(max(-1.0, min(1.0, 2 * (w * y - z * x))))
    roll = math.atan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y))
    return yaw, pitch, roll


def enu_flu_from_ned_frd(yaw: float, pitch: float, roll: float) -> tuple:
    """Orientation (w, x, y, z) of FLU in ENU from NED/FRD 3-2-1 Euler angles."""
    q_ned_frd = quaternion_from_euler_zyx(yaw, pitch, roll)
    q = quaternion_multiply(quaternion_multiply(Q_ENU_NED, q_ned_frd), Q_FRD_FLU)
    return q if q[0] >= 0 else tuple(-c for c in q)


def flu_from_frd(vector) -> tuple:
    """Return a body vector in FLU from FRD."""
    x, y, z = vector
    return (x, -y, -z)


def diagonal_covariance(standard_deviation: float) -> list:
    """Row-major 3x3 covariance with the variance on the diagonal (0 = unknown, as REP 145)."""
    variance = standard_deviation ** 2
    return [variance, 0.0, 0.0, 0.0, variance, 0.0, 0.0, 0.0, variance]
