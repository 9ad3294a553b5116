"""
The safety supervisor's logic: causes, the abort latch and the emergency command (no ROS).

The supervisor watches the sensors and the mission node's heartbeat on its own. It arms
once a mission is past its self-test and its plan (``mission/plan``) has arrived, and takes
that plan's limits and the mission's start (from the heartbeat's ``mission_elapsed``); it
disarms when the mission ends (COMPLETE, or IDLE after a reset). While armed, any cause
latches an abort: the emergency ascent (ballast at its lightest, wings to Argo mode) with
the first cause's reason. Nothing but :meth:`SafetySupervisor.reset` leaves the latch, and
only once no blocking cause holds and the mission is no longer flying.
"""
from collections import deque
from dataclasses import dataclass, field
import math

from .machine import Command
from .phases import ACTIVE_PHASES, MOVING_PHASES, Phase
from .sensors import ACTUATOR_FAULT, FROZEN, HULL_PRESSURE, LEAK, STALE

OVER_DEPTH = 'over_depth'
PHASE_OVERTIME = 'phase_overtime'
MISSION_OVERTIME = 'mission_overtime'
STUCK = 'stuck'
STALLED = 'stalled'
HEARTBEAT_LOST = 'heartbeat_lost'
COMMANDED = 'commanded'
MISSION_ABORT = 'mission_abort'
CAUSES = (OVER_DEPTH, PHASE_OVERTIME, MISSION_OVERTIME, STUCK, STALLED, LEAK, HULL_PRESSURE,
          STALE, FROZEN, ACTUATOR_FAULT, HEARTBEAT_LOST, COMMANDED, MISSION_ABORT)
# Not a cause of an abort but of an escalation while latched: the actuators do not follow.
EMERGENCY_NOT_FOLLOWED = 'emergency_not_followed'
# Causes that must have cleared before a reset: the hardware is still unsafe while they hold,
# or the mission node is silent (it would fly its last commands again once it wakes).
BLOCKING_CAUSES = frozenset({OVER_DEPTH, LEAK, HULL_PRESSURE, STALE, FROZEN, ACTUATOR_FAULT,
                             HEARTBEAT_LOST})
# Phases of the mission that end it: the supervisor disarms on them (unless latched).
ENDED_PHASES = frozenset({Phase.IDLE, Phase.COMPLETE})
# Phases of a mission that arm the supervisor (the self-test comes first).
ARMING_PHASES = ACTIVE_PHASES - {Phase.SELF_TEST}
# Causes read from the age of the latest message: they hold only if a second check agrees.
# A node waking after a stall can run its check timer before it takes the readings that
# queued meanwhile (they would have refreshed the age); the next check has taken them.
AGE_CAUSES = frozenset({STALE, HEARTBEAT_LOST})
OVERTIME_GRACE = 5.0    # s: the mission's own timeouts fire first; this is the backstop
AT_TARGET = 2e-6        # m^3: the pump has reached its target
AT_ANGLE = 0.035        # rad (2 deg): the wing has reached its target
EMERGENCY_MARGIN = 5.0   # s beyond the actuators' travel time before the emergency is unmet


class SlidingRange:
    """
    The lowest and highest of the values added within a time window, in O(1) a step.

    Two monotonic deques of (time, value): the candidates for the maximum (values falling)
    and for the minimum (values rising); the oldest of each is the extreme.
    """

    def __init__(self):
        self._high = deque()
        self._low = deque()
        self._count = deque()        # the times of every value within the window

    def __bool__(self):
        return bool(self._count)

    def clear(self):
        """Forget every value."""
        self._high.clear()
        self._low.clear()
        self._count.clear()

    def add(self, now, value, window):
        """Add a value at ``now`` s and forget those older than ``window`` s."""
        while self._high and self._high[-1][1] <= value:
            self._high.pop()
        while self._low and self._low[-1][1] >= value:
            self._low.pop()
        self._high.append((now, value))
        self._low.append((now, value))
        self._count.append(now)
        for queue in (self._high, self._low):
            while now - queue[0][0] > window:
                queue.popleft()
        while now - self._count[0] > window:
            self._count.popleft()

    def spread(self):
        """Return the highest less the lowest value within the window."""
        return self._high[0][1] - self._low[0][1]


@dataclass(frozen=True)
class SafetyLimits:
    """Thresholds in SI units (see the mission schema's ``limits`` and ``vehicle``)."""

    max_depth: float
    mission_timeout: float
    stale_after: dict
    hull_pressure: tuple
    stuck_window: float
    stuck_min_motion: float
    stall_window: float
    stall_min_speed: float
    stall_min_buoyancy: float
    heartbeat_timeout: float
    water_depth: float
    bottom_margin: float
    surface_depth: float
    water_density: float
    lightest_volume: float       # m^3, the emergency ballast target
    argo_wing_angle: float       # rad, the emergency wing angle
    imu_frozen_after: float = 1.0  # s of one IMU reading repeated exactly: frozen
    pump_rate: float = 10e-6       # m^3/s, the pump's flow (times the emergency ascent)
    wing_rate: float = 1.0         # rad/s, the wing's slew rate (ditto; sent to the servo)
    mission_name: str = ''         # the plan's mission ('' for parameter defaults)

    @classmethod
    def from_mission(cls, mission):
        """Return the limits a validated Mission sets."""
        limits, vehicle = mission.limits, mission.vehicle
        return cls(limits.max_depth, limits.mission_timeout, dict(vars(limits.stale_after)),
                   tuple(limits.hull_pressure), limits.stuck.window, limits.stuck.min_motion,
                   limits.stall.window, limits.stall.min_speed, limits.stall.min_buoyancy,
                   limits.heartbeat_timeout, mission.water_depth, limits.bottom_margin,
                   limits.surface_depth, vehicle.water_density, vehicle.ballast_range[0],
                   vehicle.argo_wing_angle, limits.imu_frozen_after, vehicle.pump_rate,
                   vehicle.wing_rate, mission.name)


@dataclass(frozen=True)
class Trigger:
    """A cause that holds: its name, a reason with the numbers, and when it was seen (s)."""

    cause: str
    reason: str
    time: float


@dataclass
class Heartbeat:
    """What the last MissionState said, and when it arrived (s)."""

    time: float
    phase: Phase
    phase_elapsed: float
    phase_timeout: float
    mission_elapsed: float
    mission_name: str = ''


@dataclass
class SafetySupervisor:
    """Causes -> latched abort; see the module docstring."""

    limits: SafetyLimits
    armed: bool = False
    latched: Trigger = None
    heartbeat: Heartbeat = None
    armed_at: float = None       # s: the armed mission's start, on the supervisor's clock
    planned: SafetyLimits = None  # the latest mission/plan's limits (None: none yet)
    _depths: SlidingRange = field(default_factory=SlidingRange)
    _phase: Phase = Phase.IDLE
    _slow_since: float = None
    _active: dict = field(default_factory=dict)
    _seen: frozenset = frozenset()
    _history_since: float = None
    _checked_at: float = None
    _started_at: float = None    # s: the first step (a respawn's sensors count from it)
    _mission_lost: str = ''
    _emergency: tuple = None     # (ballast deadline, wing deadline), s

    def on_heartbeat(self, beat):
        """
        Take a MissionState: arm on a flying mission whose plan is here, disarm on its end.

        A mission node that comes back IDLE while its mission flew has lost it: that is a
        ``heartbeat_lost`` cause (the mission node restarted), not the end of the mission,
        until the node reports ABORT (it has taken the latch; a reset may then follow).
        """
        if beat.phase != self._phase:
            if self.armed and beat.phase == Phase.IDLE and self._phase in ACTIVE_PHASES:
                self._mission_lost = (f'mission node restarted: {self._phase.name.lower()} '
                                      'became idle')
            elif beat.phase == Phase.ABORT:
                self._mission_lost = ''
            self._phase = beat.phase
            self._depths.clear()
            self._slow_since = None
        self.heartbeat = beat
        if self.armed and self.latched is None and beat.phase in ENDED_PHASES and (
                not self._mission_lost):
            self._disarm()
        if not self.armed and beat.phase in ARMING_PHASES and (
                self._plan_fits(beat)):
            self.armed, self.limits = True, self.planned
            self.armed_at = beat.time - beat.mission_elapsed

    def _plan_fits(self, beat):
        planned = self.planned
        return planned is not None and (not beat.mission_name
                                        or planned.mission_name == beat.mission_name)

    def set_limits(self, limits):
        """Take a mission's limits (mission/plan): now if disarmed, else when it next arms."""
        self.planned = limits
        if not self.armed:
            self.limits = limits

    def _disarm(self):
        self.armed = False
        self.armed_at = None
        self._mission_lost = ''
        self._emergency = None
        self._depths.clear()
        self._slow_since = None

    def causes(self, now, sensors):
        """Every cause that holds now, as Triggers (whether or not armed)."""
        lim, s, found = self.limits, sensors, []

        def add(cause, reason):
            found.append(Trigger(cause, reason, now))

        if s.depth is not None and s.depth > lim.max_depth:
            add(OVER_DEPTH, f'depth {s.depth:.2f} m below max_depth {lim.max_depth:g} m')
        # A sensor not heard since the supervisor started is as old as the supervisor: a
        # supervisor respawned mid-mission arms at once on the mission's plan, and its
        # subscriptions get stale_after to hear the drivers before it blames them.
        for cause, reason in s.health(now, lim.stale_after, lim.imu_frozen_after,
                                      lim.hull_pressure, since=self._started_at):
            add(cause, reason)
        if self.armed:
            self._motion_causes(now, s, add)
        return found

    def _motion_causes(self, now, s, add):
        lim, beat = self.limits, self.heartbeat
        if beat is not None and now - beat.time > lim.heartbeat_timeout:
            add(HEARTBEAT_LOST, f'no mission heartbeat for {now - beat.time:.1f} s '
                f'(> {lim.heartbeat_timeout:g} s)')
        if self._mission_lost:
            add(HEARTBEAT_LOST, self._mission_lost)
        if beat is not None and beat.phase_timeout > 0 and (
                beat.phase_elapsed > beat.phase_timeout + OVERTIME_GRACE):
            add(PHASE_OVERTIME, f'phase {beat.phase.name.lower()} at {beat.phase_elapsed:.0f} s '
                f'> timeout {beat.phase_timeout:g} s')
        if now - self.armed_at > lim.mission_timeout + OVERTIME_GRACE:
            add(MISSION_OVERTIME, f'mission running {now - self.armed_at:.0f} s > '
                f'mission_timeout {lim.mission_timeout:g} s')
        moving = self._phase in MOVING_PHASES
        if self._checked_at is not None and now - self._checked_at > lim.stale_after['depth']:
            # A gap in the checks (a clock that began to run after a restart): the motion
            # history before it says nothing about the buoy now.
            self._depths.clear()
            self._slow_since = None
        self._checked_at = now
        if s.depth is not None and moving:
            if not self._depths:
                self._history_since = now
            self._depths.add(now, s.depth, lim.stuck_window)
            # The history starts with this phase, or with the supervisor (a respawn).
            if now - self._history_since >= lim.stuck_window and (
                    self._depths.spread() < lim.stuck_min_motion):
                add(STUCK, f'depth within {self._depths.spread():.3f} m for '
                    f'{lim.stuck_window:g} s in {self._phase.name.lower()}')
        mid_water = s.depth is not None and (
            lim.surface_depth < s.depth < lim.water_depth - lim.bottom_margin)
        buoyant = s.ballast_volume is not None and s.ballast_target is not None and (
            abs(s.ballast_volume) * lim.water_density >= lim.stall_min_buoyancy
            and abs(s.ballast_volume - s.ballast_target) < AT_TARGET)
        if moving and mid_water and buoyant and (
                abs(s.velocity.value(now)) < lim.stall_min_speed):
            if self._slow_since is None:
                self._slow_since = now
            if now - self._slow_since >= lim.stall_window:
                add(STALLED, f'{abs(s.velocity.value(now)):.4f} m/s for '
                    f'{now - self._slow_since:.0f} s '
                    f'with {s.ballast_volume * 1e6:+.0f} mL of ballast')
        else:
            self._slow_since = None

    def step(self, now, sensors):
        """
        Evaluate the causes; returns (newly latched Trigger or None, [new Triggers]).

        New Triggers are the causes that started holding since the last step (each is
        reported once); the first while armed and unlatched latches the abort. An age cause
        (AGE_CAUSES) counts from the second step in a row that sees it.
        """
        if self._started_at is None:
            self._started_at = now
        seen = self.causes(now, sensors)
        found = [t for t in seen if t.cause not in AGE_CAUSES or t.cause in self._seen]
        self._seen = frozenset(t.cause for t in seen)
        current = {t.cause: t for t in found}
        new = [t for t in found if t.cause not in self._active]
        self._active = current
        if not self.armed:
            return None, []
        latched = None
        if self.latched is None and found:
            latched = self.latched = found[0]
        return latched, new

    def trigger(self, cause, reason, now):
        """Latch an abort from outside (operator command or the mission's own abort)."""
        if self.latched is not None:
            return None
        self.armed = True
        self.armed_at = self.armed_at if self.armed_at is not None else now
        self.latched = Trigger(cause, reason, now)
        return self.latched

    def reset(self, now, sensors):
        """
        Leave the latch and disarm; returns '' or why not.

        Refused while a blocking cause holds (the hardware, or a silent mission node) and
        while the mission still flies (it must have taken the abort first).
        """
        if self.latched is None:
            return 'not latched'
        blocking = [t for t in self.causes(now, sensors) if t.cause in BLOCKING_CAUSES]
        if blocking:
            return 'cause still holds: ' + '; '.join(t.reason for t in blocking)
        beat = self.heartbeat
        if beat is not None and beat.phase in ACTIVE_PHASES:
            return (f'the mission is still in {beat.phase.name.lower()}: it must be in abort '
                    'before a reset')
        self.latched = None
        self._disarm()
        return ''

    def emergency_command(self, sensors=None):
        """
        Maximum positive buoyancy, wings to Argo mode, from what the devices report.

        The ballast goes to the tank's own lightest limit and the wings to the Argo angle
        clipped to the servo's range, once ``sensors`` has heard them; until then (or with
        no ``sensors``) to the plan's lightest ``ballast_range`` and ``argo_wing_angle``.
        """
        lim = self.limits
        volume, angle = lim.lightest_volume, lim.argo_wing_angle
        if sensors is not None and sensors.ballast_limits is not None:
            volume = sensors.ballast_limits[0]
        if sensors is not None and sensors.wing_limits is not None:
            low, high = sensors.wing_limits
            angle = min(max(angle, low), high)
        return Command(angle, volume)

    def emergency_unmet(self, now, sensors):
        """
        While latched: what has not followed the emergency command in time ([] if all did).

        The time allowed is the actuator's travel from where it was at the first check of
        the latch, at the plan's pump flow and wing rate, plus EMERGENCY_MARGIN. The ballast
        has followed once at the target, or at the tank's light limit (a tank whose light
        limit is short of the file's); the wing once within AT_ANGLE of its target.
        """
        if self.latched is None:
            return []
        lim, target = self.limits, self.emergency_command(sensors)
        volume, angle = sensors.ballast_volume, sensors.wing_angle
        if self._emergency is None:
            ballast_time = (abs(volume - target.ballast_volume) / lim.pump_rate
                            if volume is not None else 0.0)
            wing_time = (abs(angle - target.wing_angle) / lim.wing_rate
                         if angle is not None else 0.0)
            self._emergency = (now + ballast_time + EMERGENCY_MARGIN,
                               now + wing_time + EMERGENCY_MARGIN)
        ballast_deadline, wing_deadline = self._emergency
        unmet = []
        ballast_followed = volume is not None and (
            abs(volume - target.ballast_volume) < AT_TARGET
            or (sensors.ballast_at_limit and volume < 0.0))
        if now > ballast_deadline and not ballast_followed:
            unmet.append(f'ballast at {_millilitres(volume)} not at the emergency '
                         f'{target.ballast_volume * 1e6:+.0f} mL after '
                         f'{now - ballast_deadline + EMERGENCY_MARGIN:.0f} s '
                         f'(target reported {_millilitres(sensors.ballast_target)})')
        wing_followed = angle is not None and abs(angle - target.wing_angle) < AT_ANGLE
        if now > wing_deadline and not wing_followed:
            unmet.append(f'wing at {_degrees(angle)} not at the emergency '
                         f'{math.degrees(target.wing_angle):.1f} deg')
        return unmet


def _millilitres(volume):
    return 'unknown' if volume is None else f'{volume * 1e6:+.0f} mL'


def _degrees(angle):
    return 'unknown' if angle is None else f'{math.degrees(angle):.1f} deg'
