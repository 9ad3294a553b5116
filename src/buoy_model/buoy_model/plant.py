"""Stateful real-time plant: actuators plus fixed-step dynamics, for the ROS node and emulators."""
from dataclasses import dataclass
import math

import numpy as np

from . import kernel
from .model import Dynamics


@dataclass(frozen=True)
class PlantState:
    """Ground truth in the model frames (fields of buoy_msgs/PlantState plus time)."""

    time: float
    x: float
    z: float
    theta: float
    u: float
    w: float
    q: float
    wing_angle: float
    ballast_volume: float
    net_buoyancy_mass: float
    angle_of_attack: float
    lift: float
    drag: float
    force_x: float
    force_z: float
    moment: float
    at_surface: bool
    on_bottom: bool


@dataclass(frozen=True)
class SensorTruth:
    """
    What ideal sensors would read now.

    ``specific_force_flu`` and ``angular_velocity_flu`` are in the REP 103 body frame
    (x forward, y left, z up): at rest and level the accelerometer reads (0, 0, +g).
    ``orientation_xyzw`` is the FLU body in an ENU-like world whose x is the model's X.
    """

    time: float
    pressure: float             # Pa, absolute at the pressure port (atmosphere included)
    port_depth: float           # m, depth of the pressure port (0 when above the surface)
    pitch: float                # rad, nose-down positive (= REP 103 pitch)
    pitch_rate: float           # rad/s
    specific_force_flu: tuple   # m/s^2
    angular_velocity_flu: tuple  # rad/s
    orientation_xyzw: tuple


def _state_vector(values):
    state = np.array(values, dtype=float)
    if state.shape != (6,) or not np.all(np.isfinite(state)):
        raise ValueError('initial_state must be 6 finite numbers [X, Z, theta, u, w, q]')
    return state


def _check_dt(dt):
    if not (dt > 0.0 and math.isfinite(dt)):
        raise ValueError(f'dt must be a positive number of seconds, got {dt!r}')


class Plant:
    """
    The buoy with its wing servo and ballast pump, stepped at a fixed dt.

    Starts at rest with the hull just submerged (top at the surface), wing at 0 and
    ballast at neutral trim, unless ``initial_state`` [X, Z, theta, u, w, q] is given.
    """

    def __init__(self, params=None, dynamics=None, initial_state=None, wing_angle=0.0,
                 ballast_volume=0.0):
        self.dynamics = dynamics if dynamics is not None else Dynamics(params)
        p = self.dynamics.params
        self._wing_limits = (p['actuators.wing_min_angle'], p['actuators.wing_max_angle'])
        self._wing_rate = p['actuators.wing_max_rate']
        self._deadband = p['actuators.wing_deadband']
        self._ballast_limits = (p['actuators.ballast_min_volume'],
                                p['actuators.ballast_max_volume'])
        self._flow = p['actuators.ballast_flow_rate']
        self._port = (p['sensors.pressure_port_x'], p['sensors.pressure_port_z'])
        self._atmosphere = p['environment.atmospheric_pressure']
        self._gravity = p['environment.gravity']
        self._state = _state_vector(initial_state if initial_state is not None
                                    else [0.0, self.dynamics.radius, 0.0, 0.0, 0.0, 0.0])
        self.wing_angle = self._clip(wing_angle, self._wing_limits, 'wing angle')
        self.ballast_volume = self._clip(ballast_volume, self._ballast_limits, 'ballast volume')
        self.wing_target = self.wing_angle
        self.wing_move_rate = self._wing_rate
        self.ballast_target = self.ballast_volume
        self.wing_velocity = 0.0
        self.ballast_flow = 0.0
        self.time = 0.0
        self._work = np.empty((5, 6))

    @staticmethod
    def _clip(value, limits, name):
        if not math.isfinite(value):
            raise ValueError(f'{name} must be finite, got {value!r}')
        return min(max(float(value), limits[0]), limits[1])

    def command_wing(self, angle, max_rate=0.0):
        """Servo goal (rad), clipped to the limits; ``max_rate`` 0 = configured slew rate."""
        if not math.isfinite(max_rate) or max_rate < 0.0:
            raise ValueError(f'max_rate must be >= 0 rad/s, got {max_rate!r}')
        self.wing_target = self._clip(angle, self._wing_limits, 'wing angle')
        self.wing_move_rate = min(max_rate, self._wing_rate) if max_rate > 0 else self._wing_rate

    def command_ballast(self, volume):
        """Ballast volume goal (m^3, + heavy), clipped to the tank limits."""
        self.ballast_target = self._clip(volume, self._ballast_limits, 'ballast volume')

    def step(self, dt):
        """Advance actuators and dynamics by ``dt`` seconds (one RK4 step)."""
        _check_dt(dt)
        error = self.wing_target - self.wing_angle
        move = 0.0
        if abs(error) > self._deadband:
            limit = self.wing_move_rate * dt
            move = min(max(error, -limit), limit)
        ballast_error = self.ballast_target - self.ballast_volume
        limit = self._flow * dt
        pumped = min(max(ballast_error, -limit), limit)
        self._advance(dt, self.wing_angle + move, self.ballast_volume + pumped)

    def step_to(self, dt, wing_angle, ballast_volume):
        """
        Advance the dynamics by ``dt`` with actuator positions given from outside.

        For a plant whose servo and pump are real (or emulated) hardware: the wing and the
        ballast move linearly from their present values to ``wing_angle`` (rad) and
        ``ballast_volume`` (m^3) over the step. The positions are taken as measured, so the
        plant's own actuator limits, slew rate, flow and deadband do not apply; the goals
        set by ``command_wing``/``command_ballast`` follow the positions.
        """
        _check_dt(dt)
        for name, value in (('wing angle', wing_angle), ('ballast volume', ballast_volume)):
            if not math.isfinite(value):
                raise ValueError(f'{name} must be finite, got {value!r}')
        self.wing_target = float(wing_angle)
        self.ballast_target = float(ballast_volume)
        self._advance(dt, float(wing_angle), float(ballast_volume))

    def step_through(self, dt, wing_angles, ballast_volumes):
        """
        Step ``dt`` once per entry of two arrays of actuator end positions (rad, m^3).

        The same as ``step_to(dt, wing_angles[k], ballast_volumes[k])`` for each k in turn,
        compiled in one call (for a caller that steps many plants or many steps).
        """
        _check_dt(dt)
        count = len(wing_angles)
        if count == 0:
            return
        d = self.dynamics
        kernel.rk4_through(self._state, dt, self.wing_angle, self.ballast_volume, wing_angles,
                           ballast_volumes, d.packed, d.table, d.profile, self._work)
        last_wing, last_ballast = float(wing_angles[-1]), float(ballast_volumes[-1])
        before_wing = float(wing_angles[-2]) if count > 1 else self.wing_angle
        before_ballast = float(ballast_volumes[-2]) if count > 1 else self.ballast_volume
        self.wing_velocity = (last_wing - before_wing) / dt
        self.ballast_flow = (last_ballast - before_ballast) / dt
        self.wing_angle = self.wing_target = last_wing
        self.ballast_volume = self.ballast_target = last_ballast
        for _ in range(count):
            self.time += dt

    def reset(self, initial_state):
        """
        Put the body back to ``initial_state`` [X, Z, theta, u, w, q].

        Time goes on (it never runs backwards) and the actuators stay where they are: they
        are hardware, which a reset of the simulated water does not move.
        """
        self._state[:] = _state_vector(initial_state)
        self.wing_velocity = 0.0
        self.ballast_flow = 0.0

    def _advance(self, dt, wing_angle, ballast_volume):
        """One RK4 step with the actuators moving linearly to the given end positions."""
        self.wing_velocity = (wing_angle - self.wing_angle) / dt
        self.ballast_flow = (ballast_volume - self.ballast_volume) / dt
        d = self.dynamics
        kernel.rk4_step(self._state, dt, self.wing_angle, self.wing_velocity,
                        self.ballast_volume, self.ballast_flow, d.packed, d.table, d.profile,
                        self._work)
        self.wing_angle = wing_angle
        self.ballast_volume = ballast_volume
        self.time += dt

    @property
    def state_vector(self):
        """Copy of [X, Z, theta, u, w, q]."""
        return self._state.copy()

    @property
    def state(self):
        """Return the PlantState now, in the model frames (X forward, Z down), SI units."""
        s = self._state
        loads = self.dynamics.loads(s, self.wing_angle, self.ballast_volume)
        p = self.dynamics.packed
        rho = kernel.density_at(s[1], self.dynamics.profile)
        m0 = (p[kernel.MASS] + rho * self.ballast_volume
              - p[kernel.BUOYANT_MASS] * rho / p[kernel.REFERENCE_DENSITY])
        return PlantState(self.time, s[0], s[1], s[2], s[3], s[4], s[5], self.wing_angle,
                          self.ballast_volume, m0, loads.angle_of_attack, loads.lift,
                          loads.drag, loads.force_x, loads.force_z, loads.moment,
                          at_surface=loads.submerged_fraction < 1.0,
                          on_bottom=loads.bottom_penetration > 0.0)

    @property
    def port_depth(self):
        """Depth of the pressure port now, m (0 when above the surface)."""
        s = self._state
        return max(0.0, s[1] + self._port[0] * math.sin(s[2]) + self._port[1] * math.cos(s[2]))

    def hydrostatic_pressure(self, depth):
        """Absolute pressure (Pa) at a depth (m) through the density profile."""
        return self._atmosphere + kernel.gauge_pressure(depth, self.dynamics.profile,
                                                        self._gravity)

    def sensors(self):
        """Return what ideal sensors read now (SensorTruth: pressure port, FLU body axes)."""
        s = self._state
        theta, u, w, q = s[2], s[3], s[4], s[5]
        ct, st = math.cos(theta), math.sin(theta)
        port_depth = self.port_depth
        rate = self.dynamics.derivatives(s, self.wing_angle, self.ballast_volume,
                                         wing_rate=self.wing_velocity)
        accel_x = rate[3] - q * w
        accel_z = rate[4] + q * u
        force_x = accel_x - self._gravity * st
        force_z = accel_z - self._gravity * ct
        return SensorTruth(self.time, self.hydrostatic_pressure(port_depth), port_depth,
                           theta, q, (force_x, 0.0, -force_z), (0.0, q, 0.0),
                           (0.0, math.sin(theta / 2.0), 0.0, math.cos(theta / 2.0)))
