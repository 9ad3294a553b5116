"""The buoy's equations of motion with their integrators and the steady-glide solver."""
from dataclasses import dataclass
import math

import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import root

from . import kernel
from .hydrodynamics import tabulate, wing_model
from .params import load_parameters

STATE_NAMES = ('x', 'z', 'theta', 'u', 'w', 'q')


@dataclass(frozen=True)
class Loads:
    """
    Loads at one state: body-frame force (N), pitch moment (N m) and diagnostics.

    Forces exclude the added-mass reactions; the moment includes the wing's Munk moment,
    so both are zero in a steady glide.
    """

    force_body_x: float   # N, along body x (forward)
    force_body_z: float   # N, along body z (down)
    moment: float         # N m, pitch, positive nose-down
    angle_of_attack: float  # rad, of the wing
    lift: float           # N
    drag: float           # N
    submerged_fraction: float  # 0..1 of the hull below the free surface
    bottom_penetration: float  # m
    force_x: float      # N, total force along inertial X
    force_z: float      # N, total force along inertial Z (down)


@dataclass(frozen=True)
class SteadyGlide:
    """Equilibrium glide for fixed wing angle and net buoyancy mass."""

    wing_angle: float     # rad
    m0: float             # kg
    u: float              # m/s, body surge through the water
    w: float              # m/s, body heave through the water
    theta: float          # rad, nose-down
    angle_of_attack: float  # rad, of the wing
    lift: float           # N
    drag: float           # N
    stable: bool          # the linearisation's eigenvalues are all in the left half plane

    @property
    def forward(self):
        """Horizontal speed through the water along inertial X, m/s."""
        return self.u * math.cos(self.theta) - self.w * math.sin(self.theta)

    @property
    def heave(self):
        """Vertical speed through the water along inertial Z (down), m/s."""
        return self.u * math.sin(self.theta) + self.w * math.cos(self.theta)

    @property
    def speed(self):
        """Speed through the water, m/s."""
        return math.hypot(self.u, self.w)

    @property
    def glide_angle(self):
        """Path angle below the horizontal (rad), positive diving; pi/2 = straight down."""
        return math.atan2(self.heave, abs(self.forward))


class Dynamics:
    """
    Parameters compiled for the kernel, with integrators over the state [X, Z, theta, u, w, q].

    ``hydrodynamics_on=False`` gives the ideal fluid: added mass and its Kirchhoff terms
    only, no drag, lift or damping.
    """

    def __init__(self, params=None, hydrodynamics_on=True, wing=None):
        self.params = params if params is not None else load_parameters()
        self.wing = wing if wing is not None else wing_model(self.params)
        self.packed = self.params.pack(hydrodynamics_on=hydrodynamics_on)
        self.table = tabulate(self.wing, self.params['hydrodynamics.lift_factor'],
                              self.params['hydrodynamics.wing_drag_factor'])
        self.profile = self.params.profile_array()
        self.radius = self.params['vehicle.hull_diameter'] / 2.0

    def with_parameters(self, **changes):
        """Return a copy with packed kernel values replaced, e.g. ``water_depth=50.0``."""
        other = object.__new__(Dynamics)
        other.__dict__.update(self.__dict__)
        other.packed = self.packed.copy()
        for name, value in changes.items():
            other.packed[getattr(kernel, name.upper())] = value
        return other

    def ballast_volume_for(self, m0):
        """Ballast volume (m^3) that gives net buoyancy mass m0 (kg) at the surface density."""
        return m0 / self.params.reference_density

    def derivatives(self, state, wing_angle, ballast_volume, wing_rate=0.0):
        """
        Time derivative of the state: the equations of motion, ``f(x, u)``.

        ``state`` is [X m, Z m, theta rad, u m/s, w m/s, q rad/s]: inertial X forward and Z
        down from the free surface, pitch theta nose-down, (u, w) the body-frame (x forward,
        z down) velocity through the water, q the pitch rate. ``wing_angle`` (rad, alpha_w,
        leading edge down relative to the hull) and ``ballast_volume`` (m^3 of water taken
        in) are the inputs, ``wing_rate`` (rad/s) the wing's rate in the added-mass terms.
        Returns [X', Z', theta', u', w', q'] (m/s, m/s, rad/s, m/s^2, m/s^2, rad/s^2).
        """
        out = np.empty(6)
        kernel.derivatives(np.asarray(state, dtype=float), wing_angle, wing_rate,
                           ballast_volume, self.packed, self.table, self.profile, out)
        return out

    def loads(self, state, wing_angle, ballast_volume):
        """
        Return the external loads at ``state`` (as in :meth:`derivatives`) for the given inputs.

        Body-frame force (x forward, z down, N) and pitch moment about the geometric centre
        (N m, positive nose-down) of gravity, buoyancy, hull and wing hydrodynamics, surface
        and bottom, with the wing's angle of attack (rad), lift and drag (N), the submerged
        fraction of the hull (0..1), the bottom penetration (m) and the total force in the
        inertial frame (X forward, Z down, N). See :class:`Loads`.
        """
        state = np.asarray(state, dtype=float)
        fx, fz, moment, alpha, lift, drag, sub, pen, _, _, _ = kernel.loads(
            state, wing_angle, ballast_volume, self.packed, self.table, self.profile)
        c, s = math.cos(state[2]), math.sin(state[2])
        # Report the wing's ideal-fluid (Munk) moment with the loads: the kernel keeps it
        # in the Kirchhoff terms, and with it the steady total moment is zero.
        ca, sa = math.cos(wing_angle), math.sin(wing_angle)
        u, w = state[3], state[4]
        moment -= self.packed[kernel.WING_ADDED_MASS] * (-u * sa + w * ca) * (u * ca + w * sa)
        return Loads(fx, fz, moment, alpha, lift, drag, sub, pen,
                     force_x=fx * c - fz * s, force_z=fx * s + fz * c)

    def mechanical_energy(self, state, wing_angle, ballast_volume):
        """Kinetic (with added mass) plus potential energy, fully submerged, J."""
        p = self.packed
        u, w, q = state[3], state[4], state[5]
        ca, sa = math.cos(wing_angle), math.sin(wing_angle)
        m_trans = p[kernel.MASS] + p[kernel.SPHERE_ADDED_MASS]
        mass_matrix = np.array([
            [m_trans + p[kernel.WING_ADDED_MASS] * sa * sa, -p[kernel.WING_ADDED_MASS] * sa * ca,
             -p[kernel.PENDULUM_STATIC]],
            [-p[kernel.WING_ADDED_MASS] * sa * ca, m_trans + p[kernel.WING_ADDED_MASS] * ca * ca,
             0.0],
            [-p[kernel.PENDULUM_STATIC], 0.0, p[kernel.INERTIA] + p[kernel.WING_ADDED_INERTIA]]])
        nu = np.array([u, w, q])
        g = p[kernel.GRAVITY]
        m0 = p[kernel.MASS] - p[kernel.BUOYANT_MASS] + p[kernel.REFERENCE_DENSITY] * ballast_volume
        return (0.5 * nu @ mass_matrix @ nu - m0 * g * state[1]
                + p[kernel.PENDULUM_STATIC] * g * (1.0 - math.cos(state[2])))

    # Integrators -------------------------------------------------------------------

    def integrate_fixed(self, state, wing_angle, ballast_volume, dt, n_steps,
                        record_every=1):
        """Fixed-step RK4 with constant inputs; returns the history (n_records, 6)."""
        states = np.array([state], dtype=float)
        return self.integrate_batch(states, [wing_angle], [ballast_volume], dt, n_steps,
                                    record_every)[0]

    def integrate_batch(self, states, wing_angles, ballast_volumes, dt, n_steps,
                        record_every=1):
        """
        Fixed-step RK4 of many cases at once; ``states`` (N, 6) is advanced in place.

        Returns the history (N, n_steps // record_every + 1, 6).
        """
        states = np.ascontiguousarray(states, dtype=float)
        if states.ndim != 2 or states.shape[1] != 6:
            raise ValueError(f'states must have shape (N, 6), got {states.shape}')
        if dt <= 0.0 or n_steps < 0 or record_every < 1:
            raise ValueError('dt must be > 0, n_steps >= 0 and record_every >= 1')
        return kernel.rk4_batch(states, np.ascontiguousarray(wing_angles, dtype=float),
                                np.ascontiguousarray(ballast_volumes, dtype=float),
                                float(dt), int(n_steps), int(record_every),
                                self.packed, self.table, self.profile)

    def integrate_inputs(self, state, wing_angles, ballast_volumes, dt):
        """
        Fixed-step RK4 driven by input samples (rad, m^3), one per step of ``dt`` s.

        The actuators move linearly between samples, as in :meth:`Plant.step_to`. Returns the
        history (len(wing_angles), 6), starting with ``state`` (left unchanged).
        """
        wing_angles = np.ascontiguousarray(wing_angles, dtype=float)
        ballast_volumes = np.ascontiguousarray(ballast_volumes, dtype=float)
        if wing_angles.shape != ballast_volumes.shape or wing_angles.ndim != 1:
            raise ValueError('wing_angles and ballast_volumes must be 1-D and of one length')
        if dt <= 0.0:
            raise ValueError('dt must be > 0')
        return kernel.rk4_inputs(np.array(state, dtype=float), float(dt), wing_angles,
                                 ballast_volumes, self.packed, self.table, self.profile)

    def simulate(self, state, wing_angle, ballast_volume, t_end, events=(), max_step=0.5,
                 rtol=1e-7, atol=1e-9, t_eval=None):
        """Adaptive Dormand-Prince RK45 with constant inputs (scipy solve_ivp result)."""
        out = np.empty(6)
        packed, table, profile = self.packed, self.table, self.profile

        def rhs(_t, s):
            kernel.derivatives(s, wing_angle, 0.0, ballast_volume, packed, table, profile, out)
            return out.copy()

        return solve_ivp(rhs, (0.0, t_end), np.asarray(state, dtype=float), method='RK45',
                         rtol=rtol, atol=atol, max_step=max_step, events=list(events),
                         t_eval=t_eval, dense_output=False)

    # Steady glide ------------------------------------------------------------------

    def _deep_state(self, u, w, theta, q=0.0):
        depth = max(1.0, 0.5 * self.packed[kernel.WATER_DEPTH])
        return np.array([0.0, depth, theta, u, w, q])

    def _deep(self):
        """Open water: no bottom contact while looking for equilibria."""
        return self.with_parameters(water_depth=1e9)

    def steady_glide(self, wing_angle, m0):
        """
        Return the steady glide for wing angle alpha_w (rad) and net buoyancy mass m0 (kg).

        The equilibrium (u, w m/s through the water, body frame; theta rad, nose-down) at
        q = 0, fully submerged in open water: Newton iterations (scipy ``root``) from several
        glide-path guesses; among converged roots the stable one is returned (``stable``
        says whether the linearisation is stable). m0 > 0 (heavy) dives, m0 < 0 climbs;
        raises ValueError for m0 = 0 and RuntimeError if no root converges. The same
        equilibrium as python-control's ``find_eqpt`` on :mod:`buoy_model.iosystem`.
        """
        if m0 == 0.0:
            raise ValueError('m0 = 0: a neutral buoy has no steady glide (it stays at rest)')
        deep = self._deep()
        volume = self.ballast_volume_for(m0)
        sign = 1.0 if m0 > 0 else -1.0
        terminal = math.sqrt(2.0 * abs(m0) * self.packed[kernel.GRAVITY] / (
            self.params.reference_density * self.packed[kernel.SPHERE_AREA] * 0.55))

        def residual(x):
            return deep.derivatives(deep._deep_state(x[0], x[1], x[2]), wing_angle,
                                    volume)[3:6]

        found = []
        for path_deg in (45.0, 65.0, 25.0, 85.0, 10.0):
            path = math.radians(path_deg) * sign
            guess = np.array([terminal * math.cos(path), terminal * math.sin(path), 0.0])
            solution = root(residual, guess, method='hybr', options={'xtol': 1e-12})
            if not solution.success or np.max(np.abs(residual(solution.x))) > 1e-8:
                continue
            u, w, theta = solution.x
            if abs(theta) >= math.pi / 2 or math.hypot(u, w) > 10.0 * terminal:
                continue
            stable = deep._is_stable(u, w, theta, wing_angle, volume)
            found.append((not stable, u, w, theta, stable))
            if stable:
                break
        if not found:
            raise RuntimeError(f'no steady glide found for alpha_w = '
                               f'{math.degrees(wing_angle):g} deg, m0 = {m0:g} kg')
        _, u, w, theta, stable = min(found, key=lambda item: item[0])
        loads = deep.loads(deep._deep_state(u, w, theta), wing_angle, volume)
        return SteadyGlide(wing_angle, m0, u, w, theta, loads.angle_of_attack, loads.lift,
                           loads.drag, stable)

    def _is_stable(self, u, w, theta, wing_angle, volume):
        """Eigenvalues of the (u, w, theta, q) linearisation all in the left half plane."""
        base = self._deep_state(u, w, theta)
        jacobian = np.empty((4, 4))
        for column, index in enumerate((3, 4, 2, 5)):
            step = 1e-6 * max(1.0, abs(base[index]))
            plus, minus = base.copy(), base.copy()
            plus[index] += step
            minus[index] -= step
            diff = (self.derivatives(plus, wing_angle, volume)
                    - self.derivatives(minus, wing_angle, volume)) / (2.0 * step)
            jacobian[:, column] = diff[[3, 4, 2, 5]]
        return bool(np.all(np.linalg.eigvals(jacobian).real < 0.0))
