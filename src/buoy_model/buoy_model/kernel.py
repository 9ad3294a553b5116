"""
Compiled core of the plant: loads, equations of motion, fixed-step RK4.

Everything here is scalar float arithmetic on flat arrays so that numba can compile it
(``cache=True``).

Frames (see the package README): inertial X forward, Z down from the free surface;
body x forward, z down; theta, q and the wing angle are positive nose-down (leading edge
down). State vector ``s = [X, Z, theta, u, w, q]`` with (u, w) the body-frame velocity
through the water.
"""
import math
import os

import numba
from numba import njit
import numpy as np


def cache_directory():
    """
    Return where numba keeps the compiled kernel.

    ``NUMBA_CACHE_DIR`` if set, else the user's cache (``$XDG_CACHE_HOME`` or ``~/.cache``,
    then ``buoy_model/numba``); never beside the sources, which under a symlink install are the
    source tree.
    """
    if os.environ.get('NUMBA_CACHE_DIR'):
        return os.environ['NUMBA_CACHE_DIR']
    user_cache = os.environ.get('XDG_CACHE_HOME') or os.path.expanduser('~/.cache')
    return os.path.join(user_cache, 'buoy_model', 'numba')


numba.config.CACHE_DIR = cache_directory()   # read when each function below is decorated


def jit(function):
    """
    Compile with numba, caching the machine code in cache_directory().

    ``NUMBA_DISABLE_JIT=1`` runs the same code as plain Python (the benchmark's baseline).
    """
    return njit(cache=True, fastmath=False)(function)


# Indices into the packed parameter vector (built by params.pack()).
MASS = 0            # rigid mass m_t, kg
INERTIA = 1         # pitch inertia about the geometric centre, kg m^2
PENDULUM_STATIC = 2  # m_w r_w, kg m (first moment of the off-centre mass)
GRAVITY = 3         # m/s^2
RADIUS = 4          # hull radius, m
SPHERE_AREA = 5     # frontal area, m^2
BUOYANT_MASS = 6    # displaced mass at the reference density, kg (= MASS at neutral trim)
SPHERE_ADDED_MASS = 7
WING_ADDED_MASS = 8  # normal to the chord, kg
WING_ADDED_INERTIA = 9
WING_AREA = 10
CHORD = 11
HINGE = 12          # hinge position, fraction of chord from the leading edge
VISCOSITY = 13      # kinematic, m^2/s
SPHERE_DRAG_FACTOR = 14
PITCH_DAMPING = 15  # N m s^2
WATER_DEPTH = 16
CURRENT = 17        # uniform current along X, m/s (the profile's current adds to it)
SURFACE_DAMPING_RATIO = 18
BOTTOM_STIFFNESS = 19
BOTTOM_DAMPING = 20
BOTTOM_FRICTION = 21
FRICTION_SPEED = 22
HYDRODYNAMICS_ON = 23  # 1.0 normally, 0.0 = ideal fluid (added mass only)
REFERENCE_DENSITY = 24  # kg/m^3, density at which BUOYANT_MASS is displaced
N_PARAMETERS = 25

# Regularises the Munk correction where the wing's normal force vanishes (fraction of the
# dynamic force).
MUNK_FORCE_FLOOR = 0.05

# Layout of the coefficient table: rows CL, CD, centre of pressure (fraction of chord).
TABLE_ALPHA_MIN = -math.pi
TABLE_SIZE = 1441   # 0.25 degree steps over [-pi, pi]
TABLE_STEP = 2.0 * math.pi / (TABLE_SIZE - 1)


# Rows of the water-column profile (params.profile_array()): one column per depth.
PROFILE_DEPTH = 0    # m, increasing
PROFILE_DENSITY = 1  # kg/m^3
PROFILE_CURRENT = 2  # m/s along X, added to the uniform current


@jit
def profile_at(depth, profile, row):
    """Row ``row`` of the (3, K) profile at a depth (m, down), linear, clamped at the ends."""
    n = profile.shape[1]
    if n == 1 or depth <= profile[0, 0]:
        return profile[row, 0]
    if depth >= profile[0, n - 1]:
        return profile[row, n - 1]
    k = 0
    while profile[0, k + 1] < depth:
        k += 1
    t = (depth - profile[0, k]) / (profile[0, k + 1] - profile[0, k])
    return profile[row, k] + t * (profile[row, k + 1] - profile[row, k])


@jit
def density_at(depth, profile):
    """Sea-water density at a depth (m, down), kg/m^3."""
    return profile_at(depth, profile, PROFILE_DENSITY)


@jit
def current_at(depth, profile, p):
    """Horizontal current along X at a depth (m, down): uniform plus profile, m/s."""
    return p[CURRENT] + profile_at(depth, profile, PROFILE_CURRENT)


@jit
def gauge_pressure(depth, profile, gravity):
    """Pressure of the water column above a depth (m), Pa: the density integrated exactly."""
    if depth <= 0.0:
        return 0.0
    total = 0.0
    z0 = 0.0
    r0 = density_at(0.0, profile)
    for k in range(profile.shape[1]):
        z = profile[0, k]
        if z <= 0.0:
            continue
        if z >= depth:
            break
        r = profile[1, k]
        total += (z - z0) * (r + r0) / 2.0
        z0 = z
        r0 = r
    total += (depth - z0) * (density_at(depth, profile) + r0) / 2.0
    return gravity * total


@jit
def submerged_fraction(z, radius):
    """Fraction of the sphere's volume below the free surface, for a centre depth z."""
    h = z + radius
    if h <= 0.0:
        return 0.0
    if h >= 2.0 * radius:
        return 1.0
    return h * h * (3.0 * radius - h) / (4.0 * radius ** 3)


@jit
def lookup(table, alpha):
    """
    (C_L, C_D, centre of pressure) interpolated linearly from the table at an angle in [-pi.

    Pi].
    """
    x = (alpha - TABLE_ALPHA_MIN) / TABLE_STEP
    k = int(x)
    if k < 0:
        k = 0
    elif k > TABLE_SIZE - 2:
        k = TABLE_SIZE - 2
    t = x - k
    return (table[0, k] + t * (table[0, k + 1] - table[0, k]),
            table[1, k] + t * (table[1, k + 1] - table[1, k]),
            table[2, k] + t * (table[2, k + 1] - table[2, k]))


@jit
def loads(s, wing_angle, ballast_volume, p, table, profile):
    """External loads in the body frame and diagnostics (see ``loads_at``)."""
    return loads_at(s, math.cos(s[2]), math.sin(s[2]), math.cos(wing_angle), math.sin(wing_angle),
                    ballast_volume, p, table, profile)


@jit
def loads_at(s, ct, st, ca, sa, ballast_volume, p, table, profile):
    """
    Return the external loads in the body frame, and diagnostics.

    Given the cosine and sine of the pitch angle (ct, st) and of the wing angle (ca, sa),
    which the caller already has.

    Returns (Fx, Fz, M, alpha, lift, drag, submerged, bottom_penetration,
    hydro_x, hydro_z, hydro_moment): body-frame total force (N), pitch moment about
    the geometric centre (N m, nose-down positive), wing angle of attack (rad), total
    hydrodynamic lift and drag (N), submerged fraction, bottom penetration (m) and the
    hydrodynamic part of the load alone.
    """
    z = s[1]
    u = s[3]
    w = s[4]
    q = s[5]
    radius = p[RADIUS]
    g = p[GRAVITY]
    rho = density_at(z, profile)
    sub = submerged_fraction(z, radius)

    # Net weight along inertial Z (down): mass + ballast water - buoyancy of the wet part.
    weight = g * (p[MASS] + rho * ballast_volume
                  - p[BUOYANT_MASS] * (rho / p[REFERENCE_DENSITY]) * sub)
    fx_inertial = 0.0
    fz_inertial = weight
    moment = -p[PENDULUM_STATIC] * g * st
    x_dot = u * ct - w * st + current_at(z, profile, p)
    z_dot = u * st + w * ct

    hx = 0.0
    hz = 0.0
    hm = 0.0
    alpha = 0.0
    if p[HYDRODYNAMICS_ON] > 0.0 and sub > 0.0:
        speed = math.sqrt(u * u + w * w)
        # Sphere drag, C_D(Re) = 24/Re + 6/(1 + sqrt(Re)) + 0.4 (White), written so that
        # the Stokes limit stays finite as the speed goes to zero.
        diameter = 2.0 * radius
        reynolds = speed * diameter / p[VISCOSITY]
        drag_rate = 0.5 * rho * p[SPHERE_AREA] * sub * p[SPHERE_DRAG_FACTOR] * (
            24.0 * p[VISCOSITY] / diameter
            + speed * (6.0 / (1.0 + math.sqrt(reynolds)) + 0.4))
        hx -= drag_rate * u
        hz -= drag_rate * w

        # Wing: chord direction t (towards the leading edge) and normal n in body axes.
        v_t = u * ca + w * sa
        v_n0 = -u * sa + w * ca
        alpha_hinge = math.atan2(v_n0, v_t)
        cl_hinge, cd_hinge, cp_hinge = lookup(table, alpha_hinge)
        arm = (p[HINGE] - cp_hinge) * p[CHORD]
        # The Kirchhoff terms already carry the wing's steady Munk moment; the coefficient
        # model gives the total moment, so the force is applied at the point where its
        # moment plus the Munk moment equals the model's (see README, "Wing loads").
        dyn_hinge = 0.5 * rho * p[WING_AREA] * sub * (v_t * v_t + v_n0 * v_n0)
        ch = math.cos(alpha_hinge)
        sh = math.sin(alpha_hinge)
        f_n_hinge = -dyn_hinge * (cl_hinge * ch + cd_hinge * sh)
        munk = -p[WING_ADDED_MASS] * v_n0 * v_t
        floor = MUNK_FORCE_FLOOR * dyn_hinge
        if floor > 0.0:
            arm -= munk * f_n_hinge / (f_n_hinge * f_n_hinge + floor * floor)
        v_n = v_n0 + q * arm  # velocity of the point of application includes pitch rate
        alpha = math.atan2(v_n, v_t)
        dyn = 0.5 * rho * p[WING_AREA] * sub * (v_t * v_t + v_n * v_n)
        cl, cd, _ = lookup(table, alpha)
        sal = math.sin(alpha)
        cal = math.cos(alpha)
        f_t = dyn * (cl * sal - cd * cal)
        f_n = dyn * (-cl * cal - cd * sal)
        hx += f_t * ca - f_n * sa
        hz += f_t * sa + f_n * ca
        hm += arm * f_n
        hm -= p[PITCH_DAMPING] * sub * q * abs(q)

        # Wave-making heave damping while the hull pierces the surface.
        if sub < 1.0:
            waterplane = math.pi * max(radius * radius - z * z, 0.0)
            inertia = p[MASS] + p[SPHERE_ADDED_MASS]
            c_surface = 2.0 * p[SURFACE_DAMPING_RATIO] * math.sqrt(
                rho * g * waterplane * inertia)
            hx -= c_surface * z_dot * st
            hz -= c_surface * z_dot * ct

    # Bottom contact: penalty spring-damper, inelastic like a soft bed (the damper may hold
    # the hull while it rebounds, so a critically damped contact never bounces off),
    # with regularised Coulomb friction.
    penetration = z + radius - p[WATER_DEPTH]
    if penetration > 0.0:
        normal = p[BOTTOM_STIFFNESS] * penetration + p[BOTTOM_DAMPING] * z_dot
        fz_inertial -= normal
        fx_inertial -= p[BOTTOM_FRICTION] * max(normal, 0.0) * math.tanh(
            x_dot / p[FRICTION_SPEED])

    fx = fx_inertial * ct + fz_inertial * st + hx
    fz = -fx_inertial * st + fz_inertial * ct + hz
    moment += hm

    lift = 0.0
    drag = 0.0
    speed = math.sqrt(u * u + w * w)
    if speed > 0.0:
        drag = -(hx * u + hz * w) / speed
        lift = (hx * w - hz * u) / speed
    return (fx, fz, moment, alpha, lift, drag, sub, penetration, hx, hz, hm)


@jit
def derivatives(s, wing_angle, wing_rate, ballast_volume, p, table, profile, out):
    """Time derivative of the state into ``out`` (Kirchhoff equations with added mass)."""
    theta = s[2]
    u = s[3]
    w = s[4]
    q = s[5]
    ct = math.cos(theta)
    st = math.sin(theta)
    ca = math.cos(wing_angle)
    sa = math.sin(wing_angle)
    fx, fz, moment, _, _, _, _, _, _, _, _ = loads_at(
        s, ct, st, ca, sa, ballast_volume, p, table, profile
    )

    m_wing = p[WING_ADDED_MASS]
    m_trans = p[MASS] + p[SPHERE_ADDED_MASS]
    m11 = m_trans + m_wing * sa * sa
    m12 = -m_wing * sa * ca
    m22 = m_trans + m_wing * ca * ca
    m13 = -p[PENDULUM_STATIC]
    m33 = p[INERTIA] + p[WING_ADDED_INERTIA]
    px = m11 * u + m12 * w + m13 * q
    pz = m12 * u + m22 * w
    # Rate of change of the wing's added mass as it rotates (d M / d t times nu).
    c2 = ca * ca - sa * sa
    s2 = 2.0 * sa * ca
    mdot_x = wing_rate * m_wing * (s2 * u - c2 * w)
    mdot_z = wing_rate * m_wing * (-c2 * u - s2 * w)

    r1 = q * pz + fx - mdot_x
    r2 = -q * px + fz - mdot_z
    r3 = w * px - u * pz + moment
    # Solve M nu_dot = r for the symmetric M = [[m11, m12, m13], [m12, m22, 0], [m13, 0, m33]].
    det = m11 * m22 * m33 - m12 * m12 * m33 - m13 * m13 * m22
    out[0] = u * ct - w * st + current_at(s[1], profile, p)
    out[1] = u * st + w * ct
    out[2] = q
    out[3] = (m22 * m33 * r1 - m12 * m33 * r2 - m13 * m22 * r3) / det
    out[4] = (-m12 * m33 * r1 + (m11 * m33 - m13 * m13) * r2 + m12 * m13 * r3) / det
    out[5] = (-m13 * m22 * r1 + m12 * m13 * r2 + (m11 * m22 - m12 * m12) * r3) / det


@jit
def rk4_step(s, dt, wing_angle, wing_rate, ballast_volume, ballast_rate, p, table, profile,
             work):
    """
    Advance ``s`` in place by one classical RK4 step; actuators move linearly in time.

    ``work`` is a (5, 6) scratch array (allocated once by the caller).
    """
    k1 = work[0]
    k2 = work[1]
    k3 = work[2]
    k4 = work[3]
    tmp = work[4]
    half = 0.5 * dt
    derivatives(s, wing_angle, wing_rate, ballast_volume, p, table, profile, k1)
    for i in range(6):
        tmp[i] = s[i] + half * k1[i]
    derivatives(tmp, wing_angle + half * wing_rate, wing_rate,
                ballast_volume + half * ballast_rate, p, table, profile, k2)
    for i in range(6):
        tmp[i] = s[i] + half * k2[i]
    derivatives(tmp, wing_angle + half * wing_rate, wing_rate,
                ballast_volume + half * ballast_rate, p, table, profile, k3)
    for i in range(6):
        tmp[i] = s[i] + dt * k3[i]
    derivatives(tmp, wing_angle + dt * wing_rate, wing_rate,
                ballast_volume + dt * ballast_rate, p, table, profile, k4)
    for i in range(6):
        s[i] += dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])


@jit
def rk4_through(s, dt, wing_angle, ballast_volume, wing_angles, ballast_volumes, p, table,
                profile, work):
    """
    Advance ``s`` in place by one RK4 step per entry of ``wing_angles``/``ballast_volumes``.

    Each step moves the actuators linearly from where the last one ended (``wing_angle``,
    ``ballast_volume`` for the first) to its entry, as ``Plant.step_to`` does.
    """
    for k in range(wing_angles.shape[0]):
        wing_rate = (wing_angles[k] - wing_angle) / dt
        ballast_rate = (ballast_volumes[k] - ballast_volume) / dt
        rk4_step(s, dt, wing_angle, wing_rate, ballast_volume, ballast_rate, p, table, profile,
                 work)
        wing_angle = wing_angles[k]
        ballast_volume = ballast_volumes[k]


@jit
def rk4_batch(states, wing_angles, ballast_volumes, dt, n_steps, record_every,
              p, table, profile):
    """
    Integrate many cases with constant inputs; returns the recorded history.

    ``states`` (N, 6) is advanced in place; the history has shape
    (N, n_steps // record_every + 1, 6) and starts with the initial states.
    """
    n_cases = states.shape[0]
    n_records = n_steps // record_every + 1
    history = np.empty((n_cases, n_records, 6))
    work = np.empty((5, 6))
    for c in range(n_cases):
        s = states[c]
        history[c, 0] = s
        for k in range(1, n_steps + 1):
            rk4_step(s, dt, wing_angles[c], 0.0, ballast_volumes[c], 0.0, p, table, profile,
                     work)
            if k % record_every == 0:
                history[c, k // record_every] = s
    return history


@jit
def rk4_inputs(state, dt, wing_angles, ballast_volumes, p, table, profile):
    """
    Integrate one case driven by sampled inputs (one sample per step, linear in between).

    ``state`` (6,) is advanced in place; returns the history (len(wing_angles), 6), the
    initial state first. The wing's rate enters the added-mass terms as in the plant.
    """
    n = wing_angles.shape[0]
    history = np.empty((n, 6))
    work = np.empty((5, 6))
    history[0] = state
    for k in range(n - 1):
        rk4_step(state, dt, wing_angles[k], (wing_angles[k + 1] - wing_angles[k]) / dt,
                 ballast_volumes[k], (ballast_volumes[k + 1] - ballast_volumes[k]) / dt,
                 p, table, profile, work)
        history[k + 1] = state
    return history
