"""
The dynamics plant as the emulated sensors' truth, stepped on simulation time (no ROS).

:class:`PlantSource` is a :class:`~buoy_sim.device_rack.DeviceRack` value source: it turns the
:class:`~buoy_model.Plant` state into what the Keller, the VN-100 and the hull board
measure. :class:`PlantLoop` steps it at a fixed dt of simulation time, paced by the wall
clock at a speed factor (:class:`Pacer`), and owns the simulation clock (:class:`SimClock`)
that the emulated devices live on. Each step flies the wing angle and ballast volume of the
actuators: the servo and pump emulators (simulation), or the real ones' reported state
(hardware in the loop, :class:`BenchActuators`).

Conventions: the plant's theta and q are nose-down positive (REP 103 pitch about y-left);
the VN-100 reports NED/FRD 3-2-1 Euler angles, so its pitch is -theta, its FRD pitch rate -q,
and its yaw is that of the model's X axis. X is taken as ENU east (the odometry's x), which
is NED yaw pi/2.
"""
from dataclasses import dataclass
import math
import threading
import time

from .emulators.faults import FAULT_CLEAR, FAULT_FLOOD, FaultState
from .emulators.values import EARTH_FIELD_NED, HullTruth, ImuTruth, PressureTruth

YAW_OF_X_AXIS = math.pi / 2          # NED yaw of the model's X axis (ENU east)
PLANT_DEVICE = 'plant'               # InjectFault.DEVICE_PLANT: faults of the buoy itself
PLANT_FAULTS = frozenset({FAULT_FLOOD})
DEFAULT_FLOOD = 0.8                  # kg of water a flood takes on (more than the pump lifts)


def pressure_truth(sensors, water_temperature: float) -> PressureTruth:
    """Return what the depth transmitter measures: pressure at its port, water temperature."""
    return PressureTruth(sensors.pressure, water_temperature)


def imu_truth(sensors, yaw: float = YAW_OF_X_AXIS, field_ned=EARTH_FIELD_NED) -> ImuTruth:
    """Return what the VN-100 measures of the plant's FLU body truth (no roll in the plane)."""
    fx, fy, fz = sensors.specific_force_flu
    wx, wy, wz = sensors.angular_velocity_flu
    pitch = -sensors.pitch                      # NED pitch is nose-up positive
    return ImuTruth(yaw=math.remainder(yaw, 2.0 * math.pi), pitch=pitch, roll=0.0,
                    angular_rate=(wx, -wy, -wz), specific_force=(fx, -fy, -fz),
                    magnetic_field=_body_from_ned(field_ned, yaw, pitch))


def _body_from_ned(vector, yaw, pitch):
    """Return a NED vector in the FRD body of 3-2-1 angles (yaw, pitch, roll 0)."""
    n, e, d = vector
    cy, sy, cp, sp = math.cos(yaw), math.sin(yaw), math.cos(pitch), math.sin(pitch)
    x, y = cy * n + sy * e, -sy * n + cy * e
    return (cp * x - sp * d, y, sp * x + cp * d)


class PlantSource:
    """
    The plant behind a lock; the emulators read the truth of its latest step.

    ``pressure(t)``, ``imu(t)`` and ``hull(t)`` ignore ``t``: the plant's time is the step
    loop's, and the sensors always see its latest state. The truth is worked out when first
    read after a step, once (a step costs far less than the sensor truth, and the sensors
    sample slower than the plant steps). Hull air stays constant (the hull emulator's
    ``leak`` fault wets the contact).

    The buoy's own fault (:meth:`inject`, device ``plant``): ``flood`` makes it take on
    ``value`` kg of water (default DEFAULT_FLOOD) for ``duration`` s of simulation time
    (0: until ``clear``), the water leaving when it ends. The plant flies it as ballast of
    the same weight (volume = mass / the reference density), so ``state.ballast_volume`` and
    ``net_buoyancy_mass`` include it; the leak contact stays dry.
    """

    def __init__(self, plant, water_temperature: float = 15.0, yaw: float = YAW_OF_X_AXIS):
        if not math.isfinite(water_temperature) or not -5.0 <= water_temperature <= 40.0:
            raise ValueError(f'water_temperature must be -5..40 degC, got {water_temperature!r}')
        self.plant = plant
        self.water_temperature = water_temperature
        self.yaw = yaw
        self.faults = FaultState(PLANT_DEVICE, PLANT_FAULTS)
        self._lock = threading.Lock()
        self._truth = {}

    def inject(self, fault: str, duration: float = 0.0, value: float = 0.0) -> str:
        """Start ``fault`` now (simulation time); return what was done; ValueError if bad."""
        with self._lock:
            self.faults.inject(fault, duration, value, self.plant.time)
        if fault == FAULT_CLEAR:
            return f'{PLANT_DEVICE}: cleared all faults'
        lasting = f'for {duration:g} s' if duration > 0 else 'until cleared'
        return (f'{PLANT_DEVICE}: {fault} of {self.faults.value(fault, DEFAULT_FLOOD):g} kg '
                f'{lasting}')

    def flood_volume(self) -> float:
        """Return the ballast volume (m^3, + heavy) of the water a flood holds now."""
        self.faults.expire(self.plant.time)
        if not self.faults.active(FAULT_FLOOD):
            return 0.0
        density = self.plant.dynamics.params.reference_density
        return self.faults.value(FAULT_FLOOD, DEFAULT_FLOOD) / density

    def step_to(self, dt: float, wing_angle: float, ballast_volume: float) -> None:
        """One plant step flying the given actuator positions (see Plant.step_to)."""
        with self._lock:
            self.plant.step_to(dt, wing_angle, ballast_volume + self.flood_volume())
            self._truth = {}

    def reset(self, initial_state) -> None:
        """Put the body back to ``initial_state`` [X, Z, theta, u, w, q] (see Plant.reset)."""
        with self._lock:
            self.plant.reset(initial_state)
            self._truth = {}

    def _latest(self, kind: str):
        with self._lock:
            truth = self._truth
            if kind not in truth:
                if kind == 'state':
                    truth[kind] = self.plant.state
                else:
                    if 'sensors' not in truth:
                        truth['sensors'] = self.plant.sensors()
                    sensors = truth['sensors']
                    truth[kind] = (pressure_truth(sensors, self.water_temperature)
                                   if kind == 'pressure' else imu_truth(sensors, self.yaw))
            return truth[kind]

    @property
    def state(self):
        """Return the PlantState of the latest step (immutable)."""
        return self._latest('state')

    def pressure(self, t: float) -> PressureTruth:
        """Return the pressure truth of the plant's latest step (``t`` ignored)."""
        return self._latest('pressure')

    def imu(self, t: float) -> ImuTruth:
        """Return the VN-100 truth (NED/FRD) of the plant's latest step (``t`` ignored)."""
        return self._latest('imu')

    def hull(self, t: float) -> HullTruth:
        """Return the hull truth: constant, dry."""
        return HullTruth()


MAX_SPEED = 100.0     # simulation seconds per wall second


def check_speed(speed: float) -> float:
    """``speed`` if it is a usable speed factor, else ValueError naming it."""
    if not (isinstance(speed, (int, float)) and math.isfinite(speed)
            and 0.01 <= speed <= MAX_SPEED):
        raise ValueError(f'speed must be 0.01..{MAX_SPEED:g} (simulation s per wall s), '
                         f'got {speed!r}')
    return float(speed)


def clock_every(speed: float, step_rate: float, clock_rate: float, clock_period: float) -> int:
    """
    Return the steps between two /clock messages.

    At most ``clock_rate`` messages per wall second, but never more than ``clock_period``
    simulation seconds apart (the period wins): a sim-time timer at 1 / clock_period Hz then
    keeps its rate at any speed factor.
    """
    by_rate = math.ceil(speed * step_rate / clock_rate)
    return max(1, min(by_rate, math.floor(clock_period * step_rate + 1e-9)))


class SimClock:
    """
    The plant's simulation time (s from the start), moved forward only by the plant loop.

    ``now()`` is what the emulated devices read; ``speed`` (simulation seconds per wall
    second) lets a device thread turn a wait in simulation time into wall time.
    """

    def __init__(self, speed: float = 1.0):
        self.speed = check_speed(speed)
        self._time = 0.0

    def now(self) -> float:
        """Return the simulation time, s."""
        return self._time

    def advance_to(self, time_s: float) -> None:
        """Move to ``time_s``; ValueError if that would run the clock backwards."""
        if time_s < self._time:
            raise ValueError(f'simulation time cannot run backwards ({time_s} < {self._time})')
        self._time = time_s


class Pacer:
    """
    The wall-clock schedule of fixed steps: step k is due ``start + k * period`` (wall s).

    Up to ``max_lag`` wall seconds late, the loop catches up with back-to-back steps. Later
    than that it gives the late slots up: the schedule moves to now, ``missed_steps`` counts
    the slots given up and ``slips`` the times it happened. Simulation time never jumps: it
    only advances by whole steps, so a loop that cannot keep up runs slower, not coarser.
    """

    def __init__(self, period: float, max_lag: float, start: float):
        if not (period > 0 and max_lag > 0):
            raise ValueError(f'period and max_lag must be positive, got {period!r}, {max_lag!r}')
        self.period = period
        self.max_lag = max_lag
        self.due = start + period
        self.missed_steps = 0
        self.slips = 0
        self.lag = 0.0            # wall s behind schedule at the latest step
        self.worst_lag = 0.0

    def wait(self, now: float) -> float:
        """Wall seconds to wait before the next step; 0: step now, then call :meth:`stepped`."""
        lag = now - self.due
        if lag > self.max_lag:
            given_up = math.floor(lag / self.period)
            self.missed_steps += given_up
            self.slips += 1
            self.due += given_up * self.period
            lag = now - self.due
        if lag < 0.0:
            return -lag
        self.lag = lag
        self.worst_lag = max(self.worst_lag, lag)
        return 0.0

    def stepped(self) -> None:
        """Move the next step due one period on."""
        self.due += self.period


class BenchActuators:
    """
    Hardware in the loop: the latest wing angle and ballast volume the real drivers reported.

    Sample and hold: a step flies the latest reported position (the drivers poll at 20 Hz and
    5 Hz). Before the first report it flies the initial positions (0 rad, 0 m^3).
    """

    def __init__(self, wing_angle: float = 0.0, ballast_volume: float = 0.0):
        self.wing_angle = wing_angle
        self.ballast_volume = ballast_volume
        self.wing_reports = 0
        self.ballast_reports = 0

    def wing(self, angle: float) -> None:
        """Take a reported wing angle alpha_w (rad); a non-finite report is ignored."""
        if math.isfinite(angle):
            self.wing_angle = angle
            self.wing_reports += 1

    def ballast(self, volume: float) -> None:
        """Take a reported ballast volume (m^3, + heavy); a non-finite report is ignored."""
        if math.isfinite(volume):
            self.ballast_volume = volume
            self.ballast_reports += 1

    def __call__(self, now: float) -> tuple:
        return self.wing_angle, self.ballast_volume


@dataclass(frozen=True)
class LoopStatus:
    """A snapshot of the loop's progress and health."""

    sim_time: float      # s
    steps: int
    missed_steps: int
    slips: int
    lag: float           # wall s behind schedule at the latest step
    worst_lag: float     # wall s, since start


class PlantLoop:
    """
    Step ``source`` by ``1 / step_rate`` s of simulation time in a thread, at ``clock.speed``.

    Before each step the simulation clock moves to the step's end time ``t`` and
    ``actuators(t)`` gives (wing angle, ballast volume) there; after it, ``on_step(steps, t)``
    runs (the node publishes from it). Pacing: see :class:`Pacer`. An exception in a step
    stops the loop and is kept in ``error``.
    """

    def __init__(self, source, actuators, step_rate: float, clock: SimClock = None,
                 max_lag: float = 0.1, on_step=None, wall=time.monotonic):
        if not (math.isfinite(step_rate) and 1.0 <= step_rate <= 2000.0):
            raise ValueError(f'step_rate must be 1..2000 Hz, got {step_rate!r}')
        self.source = source
        self.actuators = actuators
        self.dt = 1.0 / step_rate
        self.clock = clock if clock is not None else SimClock()
        self.max_lag = max_lag
        self.on_step = on_step
        self.wall = wall
        self.steps = 0
        self.error = None
        self.pacer = None
        self._stopping = threading.Event()
        self._thread = threading.Thread(target=self._run, name='plant-loop', daemon=True)

    def start(self) -> 'PlantLoop':
        """Start the step thread; returns self."""
        self.pacer = Pacer(self.dt / self.clock.speed, self.max_lag, self.wall())
        self._thread.start()
        return self

    def stop(self) -> None:
        """Stop the step thread."""
        self._stopping.set()
        if self._thread.is_alive():
            self._thread.join(timeout=2.0)

    @property
    def running(self) -> bool:
        """Whether the step thread runs."""
        return self._thread.is_alive()

    def step(self) -> None:
        """One step of simulation time (the thread calls it; tests may call it directly)."""
        end = (self.steps + 1) * self.dt
        self.clock.advance_to(end)
        wing_angle, ballast_volume = self.actuators(end)
        self.source.step_to(self.dt, wing_angle, ballast_volume)
        self.steps += 1
        if self.on_step is not None:
            self.on_step(self.steps, end)

    def status(self) -> LoopStatus:
        """Return a LoopStatus of the loop's progress and lag."""
        pacer = self.pacer
        return LoopStatus(self.clock.now(), self.steps, pacer.missed_steps if pacer else 0,
                          pacer.slips if pacer else 0, pacer.lag if pacer else 0.0,
                          pacer.worst_lag if pacer else 0.0)

    def _run(self) -> None:
        pacer = self.pacer
        while not self._stopping.is_set():
            wait = pacer.wait(self.wall())
            if wait > 0.0:
                self._stopping.wait(wait)
                continue
            try:
                self.step()
            except Exception as error:      # noqa: BLE001 - kept for the node to report
                self.error = error
                return
            pacer.stepped()
