"""
The latest reading of every sensor with its age, and the vertical-velocity estimate (no ROS).

Times are seconds of one clock (the node's clock in the nodes, simulated time in tests).
"""
from collections import deque
from dataclasses import dataclass

SENSORS = ('depth', 'imu', 'hull', 'wing', 'ballast')
# The causes of sensor and actuator health (the supervisor's cause names).
LEAK = 'leak'
HULL_PRESSURE = 'hull_pressure'
STALE = 'stale'
FROZEN = 'frozen'
ACTUATOR_FAULT = 'actuator_fault'
VELOCITY_WINDOW = 2.0   # s of depth samples in the velocity fit


@dataclass
class Sensors:
    """Latest values (SI units) and the time each sensor was last heard (None: never)."""

    depth: float = None             # m, positive down
    wing_angle: float = None        # rad, measured alpha_w
    wing_target: float = None       # rad, the goal the servo reports
    wing_error: int = 0             # WingState.hardware_error bits
    wing_torque: bool = True
    ballast_volume: float = None    # m^3, + heavy
    ballast_target: float = None    # m^3, the target the pump reports
    ballast_fault: int = 0          # BallastState.FAULT_*
    ballast_at_limit: bool = False
    ballast_limits: tuple = None    # (lightest, heaviest) m^3 the driver accepts; None: unknown
    wing_limits: tuple = None       # (lowest, highest) rad the servo accepts; None: unknown
    hull_pressure: float = None     # Pa, internal, absolute
    leak: bool = False

    def __post_init__(self):
        self.heard = dict.fromkeys(SENSORS)
        self.hearable = dict.fromkeys(SENSORS)   # s: since when each could be heard (None: ?)
        self.velocity = VerticalVelocity()
        self.imu_reading = None      # the latest IMU values, compared exactly
        self.imu_changed = None      # s: when they last differed from the ones before

    def age(self, name, now, since=None):
        """
        Seconds since ``name`` was last heard.

        If never: since it could be heard (``hearable``, see :class:`FirstReadings`), else
        since ``since`` (s), else infinite.
        """
        heard = self.heard[name]
        if heard is None:
            start = self.hearable[name] if self.hearable[name] is not None else since
            return float('inf') if start is None else now - start
        return now - heard

    def stale(self, now, stale_after, since=None):
        """Names of the sensors older than ``stale_after[name]`` (s), in SENSORS order."""
        return [name for name in SENSORS if self.age(name, now, since) > stale_after[name]]

    def health(self, now, stale_after, imu_frozen_after, hull_pressure, since=None):
        """
        Every sensor or actuator health problem now, as (cause, reason) pairs.

        ``stale_after``: {sensor: s}; ``imu_frozen_after``: s; ``hull_pressure``: (low,
        high) Pa; ``since``: when the listener started (s), the age of a sensor it never
        heard (None: such a sensor is stale at once). One place for the self-test, the
        machine and the supervisor.
        """
        found = []
        if self.leak:
            found.append((LEAK, 'leak detected in the hull'))
        low, high = hull_pressure
        if self.hull_pressure is not None and not low <= self.hull_pressure <= high:
            found.append((HULL_PRESSURE, f'hull pressure {self.hull_pressure:.0f} Pa outside '
                          f'{low:.0f}..{high:.0f} Pa'))
        stale = self.stale(now, stale_after, since)
        if stale:
            found.append((STALE, 'stale: ' + ', '.join(
                f'{name} {self.age(name, now, since):.1f} s > {stale_after[name]:g} s'
                for name in stale)))
        frozen = self.imu_frozen_for()
        if frozen > imu_frozen_after:
            found.append((FROZEN, f'imu frozen: one reading repeated for {frozen:.1f} s > '
                          f'{imu_frozen_after:g} s'))
        if self.wing_error or not self.wing_torque:
            found.append((ACTUATOR_FAULT, f'wing servo hardware error {self.wing_error} '
                          f'(torque {"on" if self.wing_torque else "off"})'))
        if self.ballast_fault:
            found.append((ACTUATOR_FAULT, f'ballast pump fault {self.ballast_fault}'))
        return found

    def on_depth(self, now, depth, sampled=None):
        """Take a depth (m, + down) heard at ``now``, sampled at ``sampled`` (s; None: ``now``)."""
        self.depth = depth
        self.heard['depth'] = now
        self.velocity.add(sampled or now, depth)

    def on_imu(self, now, reading=None):
        """
        Take an IMU message heard at ``now`` (s).

        ``reading``: its values as a tuple (orientation, angular rates), compared exactly
        with the last; None: not compared (then the IMU is never frozen).
        """
        if reading is None or reading != self.imu_reading:
            self.imu_reading, self.imu_changed = reading, now
        self.heard['imu'] = now

    def imu_frozen_for(self):
        """
        Seconds the IMU has repeated one reading exactly (0: it changes, or never heard).

        A real sensor's noise never repeats to the last digit: a reading that does not
        change is a wedged sensor or filter, even while its messages keep coming.
        """
        if self.imu_reading is None:
            return 0.0
        return self.heard['imu'] - self.imu_changed

    def on_hull(self, now, pressure, leak):
        """Take the hull pressure (Pa) and the leak flag heard at ``now`` s."""
        self.hull_pressure, self.leak = pressure, leak
        self.heard['hull'] = now

    def on_wing(self, now, angle, target, hardware_error, torque_enabled, limits=None):
        """
        Take the wing angle and target (rad) and its servo state.

        ``limits``: the servo's (lowest, highest) rad; None or an empty range: not reported
        (the last reported range is kept).
        """
        self.wing_angle, self.wing_target = angle, target
        self.wing_error, self.wing_torque = hardware_error, torque_enabled
        self.wing_limits = _range(limits, self.wing_limits)
        self.heard['wing'] = now

    def on_ballast(self, now, volume, target, fault, at_limit, limits=None):
        """
        Take the ballast volume and target (m^3), fault and limit flag.

        ``limits``: the tank's (lightest, heaviest) m^3 the driver accepts; None or an empty
        range: not reported (the last reported range is kept).
        """
        self.ballast_volume, self.ballast_target = volume, target
        self.ballast_fault, self.ballast_at_limit = fault, at_limit
        self.ballast_limits = _range(limits, self.ballast_limits)
        self.heard['ballast'] = now


class FirstReadings:
    """
    Since when a listener could hear each sensor it has not heard yet (``Sensors.hearable``).

    A listener that starts mid-mission (a respawned supervisor) needs DDS discovery, in wall
    time, before the drivers' readings reach it; on simulation time at a high speed factor
    that is many of a sensor's stale limits. So a sensor is hearable from the moment its
    topic has a publisher; while it has none, and the listener has been up less than
    ``window`` wall seconds, it is not hearable yet (its age stays 0). A sensor whose
    publisher never came is hearable from the window's end: it is stale its limit later.
    """

    def __init__(self, sensors, window, wall_now):
        self.sensors = sensors
        self.window = window
        self.wall_now = wall_now
        self.started = wall_now()
        self.matched = set()

    def update(self, now, publishers):
        """Take ``publishers`` {sensor: publisher count} at ``now`` (s, the listener's clock)."""
        in_window = self.wall_now() - self.started < self.window
        for name, count in publishers.items():
            if self.sensors.heard[name] is not None or name in self.matched:
                continue
            if count > 0:
                self.matched.add(name)
                self.sensors.hearable[name] = now
            elif in_window:
                self.sensors.hearable[name] = now

    def waiting(self):
        """Names of the sensors still to be heard (their publishers need to be counted)."""
        return [name for name in SENSORS
                if self.sensors.heard[name] is None and name not in self.matched]


def _range(reported, known):
    """Return ``reported`` as (low, high) if it is a range (low below high), else ``known``."""
    if reported is None or not reported[0] < reported[1]:
        return known
    return tuple(reported)


class VerticalVelocity:
    """Least-squares slope of depth over the last VELOCITY_WINDOW seconds, m/s (+ down)."""

    def __init__(self, window=VELOCITY_WINDOW):
        self.window = window
        self.samples = deque()
        self._latest = None           # the slope of the samples, None once they changed

    def add(self, now, depth):
        """Add a depth (m) sampled at ``now`` s; forget samples older than the window."""
        self.samples.append((now, depth))
        self._forget(now)
        self._latest = None

    def _forget(self, now):
        while self.samples and now - self.samples[0][0] > self.window:
            self.samples.popleft()
            self._latest = None

    def value(self, now):
        """
        Return the slope at ``now`` s of the samples not older than the window.

        0.0 with fewer than 3 such samples or no time spread: a depth that stopped coming
        gives no velocity once its samples are older than the window. Asked again with the
        same samples (none added, none forgotten since), it returns the value it worked out.
        """
        self._forget(now)
        if self._latest is None:
            self._latest = self._slope()
        return self._latest

    def _slope(self):
        n = len(self.samples)
        if n < 3:
            return 0.0
        t0 = self.samples[0][0]
        times = [t - t0 for t, _ in self.samples]
        depths = [z for _, z in self.samples]
        mean_t = sum(times) / n
        mean_z = sum(depths) / n
        offsets = [t - mean_t for t in times]
        spread = sum([d ** 2 for d in offsets])
        if spread <= 0.0:
            return 0.0
        return sum([d * (z - mean_z) for d, z in zip(offsets, depths)]) / spread
