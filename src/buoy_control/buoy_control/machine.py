"""
The mission state machine: one table of states, guards and transitions (no ROS imports).

``TRANSITIONS`` below is the whole machine. Each step evaluates, in table order, the rows
whose source holds the current phase; the first guard that holds fires its transition
(one per step). A guard returns the reason it holds (a non-empty string) or ''. The
target ``NEXT_SEGMENT`` is the mode switch of the next segment, or COMPLETE after the last.
Every transition yields one :class:`Event`; every step yields the :class:`Command` of the
phase. ABORT is left only by a reset, which the node refuses while the safety supervisor
is latched. On a stale reading the machine holds its command (see ``step``). A latched
supervisor puts the machine in ABORT from any phase (a mission node
respawned IDLE during an emergency ascent reports it), and no mission starts meanwhile.
"""
from dataclasses import dataclass
import math

from .controllers import DepthHold, GLIDE_LEAD_FACTOR, lead_distance, LEAD_FACTOR
from .phases import ACTIVE_PHASES, Mode, Phase, phase_name
from .sensors import Sensors

NEXT_SEGMENT = 'next_segment'
# Phases past the self-test in which the machine acts on readings.
FLYING_PHASES = ACTIVE_PHASES - {Phase.SELF_TEST}
# Rows that may fire while a reading is stale: they read none.
STALE_SAFE_GUARDS = frozenset({'abort_requested', 'mission_overtime', 'phase_overtime'})
WING_TOLERANCE = math.radians(2.0)   # rad: a wing this close to its target has arrived
ANSWER_TOLERANCE_ANGLE = math.radians(1.0)   # rad: servo goal equals the command
ANSWER_TOLERANCE_VOLUME = 2e-6       # m^3: pump target equals the command
REVERSAL_SPEED = 0.005               # m/s: the motion has reversed beyond this speed
COMMAND_REFRESH = 1.0   # s: the mission node re-sends its commands this often when unchanged


@dataclass(frozen=True)
class Transition:
    """A row of the table: from a phase in ``source``, when ``guard`` holds, go to ``target``."""

    source: frozenset
    guard: str
    target: object


def _row(source, guard, target):
    return Transition(frozenset(source if isinstance(source, (set, frozenset)) else {source}),
                      guard, target)


P = Phase
TRANSITIONS = (
    _row({P.IDLE, P.COMPLETE}, 'start_requested', P.SELF_TEST),
    _row(ACTIVE_PHASES | {P.IDLE, P.COMPLETE}, 'abort_requested', P.ABORT),
    _row(ACTIVE_PHASES, 'mission_overtime', P.ABORT),
    _row(ACTIVE_PHASES, 'phase_overtime', P.ABORT),
    _row(P.SELF_TEST, 'self_test_passed', P.MODE_SWITCH),
    _row(P.MODE_SWITCH, 'wing_ready_for_argo_profile', P.DESCENT),
    _row(P.MODE_SWITCH, 'wing_ready_for_glide', P.GLIDE_DIVE),
    _row(P.MODE_SWITCH, 'wing_ready_for_ascent', P.ASCENT),
    _row(P.MODE_SWITCH, 'wing_ready_for_hold', P.HOLD),
    _row(P.DESCENT, 'grounded', P.RECOVERY),
    _row(P.DESCENT, 'park_depth_reached', P.PARK),
    _row(P.RECOVERY, 'risen_in_profile', P.PARK),
    _row(P.RECOVERY, 'risen_in_hold', P.HOLD),
    _row(P.PARK, 'grounded', P.RECOVERY),
    _row(P.PARK, 'park_time_done', P.PROFILE_DESCENT),
    _row(P.PROFILE_DESCENT, 'grounded', P.ASCENT),
    _row(P.PROFILE_DESCENT, 'profile_depth_reached', P.ASCENT),
    _row(P.ASCENT, 'surface_reached', P.SURFACE),
    _row(P.SURFACE, 'surface_time_done_cycles_left', P.DESCENT),
    _row(P.SURFACE, 'surface_time_done', NEXT_SEGMENT),
    _row(P.GLIDE_DIVE, 'grounded', P.INFLECT),
    _row(P.GLIDE_DIVE, 'band_bottom_reached', P.INFLECT),
    _row(P.GLIDE_CLIMB, 'band_top_reached_last_yo', NEXT_SEGMENT),
    _row(P.GLIDE_CLIMB, 'band_top_reached', P.INFLECT),
    _row(P.INFLECT, 'grounded', P.GLIDE_CLIMB),
    _row(P.INFLECT, 'rising_after_dive', P.GLIDE_CLIMB),
    _row(P.INFLECT, 'sinking_after_climb', P.GLIDE_DIVE),
    _row(P.HOLD, 'grounded', P.RECOVERY),
    _row(P.HOLD, 'hold_time_done', NEXT_SEGMENT),
    _row({P.ABORT, P.COMPLETE}, 'reset_requested', P.IDLE),
)


@dataclass(frozen=True)
class Command:
    """Actuator targets: wing angle alpha_w (rad), ballast volume (m^3, + heavy)."""

    wing_angle: float
    ballast_volume: float


@dataclass(frozen=True)
class Event:
    """One transition or safety trigger; ``kind`` names a MissionEvent.KIND_* in lower case."""

    kind: str
    severity: str          # info, warn, error
    from_phase: Phase
    to_phase: Phase
    message: str
    cause: str = ''


@dataclass(frozen=True)
class Status:
    """What MissionState carries (SI units, radians)."""

    mode: Mode
    phase: Phase
    mission_name: str
    segment_index: int
    segment_count: int
    cycle: int
    depth: float
    target_depth: float
    wing_angle_target: float
    ballast_target: float
    phase_elapsed: float
    mission_elapsed: float
    phase_timeout: float
    abort_reason: str
    abort_cause: str


class MissionMachine:
    """Runs one mission at a time over a :class:`~buoy_control.sensors.Sensors` cache."""

    def __init__(self, sensors=None):
        self.sensors = sensors if sensors is not None else Sensors()
        self.phase = Phase.IDLE
        self.mission = None
        self.plan = None
        self.command = None
        self.safety_latched = False
        self.abort_reason = ''
        self.abort_cause = ''
        self._pending_mission = None
        self._abort_request = None
        self._reset_request = False
        self._phase_start = self._mission_start = self._yo_start = 0.0
        self._hold_reached = None
        self._trim = 0.0      # m^3, the neutral volume: the plan's, then learnt by the holds
        self._events = []
        self.segment_index = 0
        self.cycle = 0
        self._inflect_from = None
        self._park_target = None
        self._recovery_target = None
        self._recovery_from = None
        self._hold = None
        self._resting_since = None

    # --- requests from the node ------------------------------------------------------
    def start(self, mission, plan):
        """Ask to fly ``mission`` (validated) with its ``plan``; returns '' or why not."""
        if self.phase not in (Phase.IDLE, Phase.COMPLETE):
            return f'a mission is running ({phase_name(self.phase)}): abort and reset it first'
        if self.safety_latched:
            return 'the safety supervisor is latched: reset it first (its cause must clear)'
        self._pending_mission = (mission, plan)
        return ''

    def abort(self, reason, cause='commanded'):
        """Ask for an emergency ascent; returns '' or why not (nothing running)."""
        if self.phase not in ACTIVE_PHASES:
            return f'no mission running ({phase_name(self.phase)})'
        self._abort_request = (reason, cause)
        return ''

    def safety_latch(self, latched, reason='', cause=''):
        """
        Take the safety supervisor's latch (safety/status).

        A latch aborts whatever runs, and turns an idle or complete machine (a mission node
        respawned during the emergency ascent) into ABORT with the supervisor's cause.
        """
        self.safety_latched = latched
        if latched and self.phase != Phase.ABORT and self._abort_request is None:
            self._abort_request = (f'safety supervisor: {reason}', cause)

    def reset(self):
        """Ask to leave ABORT or COMPLETE for IDLE; returns '' or why not."""
        if self.phase not in (Phase.ABORT, Phase.COMPLETE):
            return f'nothing to reset ({phase_name(self.phase)})'
        if self.safety_latched:
            return 'the safety supervisor is latched: reset it first (its cause must clear)'
        self._reset_request = True
        return ''

    # --- the step --------------------------------------------------------------------
    def step(self, now):
        """
        Fire at most one transition, then return (Command or None, [Event]).

        While a sensor is stale in a flying phase the machine holds: it keeps its last
        command and fires only the rows that need no reading (STALE_SAFE_GUARDS); the
        supervisor's ``stale`` cause and the timeouts end the hold if the sensor stays away.
        """
        stale = self.mission is not None and self.phase in FLYING_PHASES and bool(
            self.sensors.stale(now, vars(self.mission.limits.stale_after)))
        for transition in TRANSITIONS:
            if self.phase in transition.source and (
                    not stale or transition.guard in STALE_SAFE_GUARDS):
                reason = getattr(self, 'guard_' + transition.guard)(now)
                if reason:
                    self._fire(transition, reason, now)
                    break
        command = self.command if stale and self.phase in FLYING_PHASES else (
            self._control(now))
        events, self._events = self._events, []
        return command, events

    def _fire(self, transition, reason, now):
        source = self.phase
        target = transition.target
        kind = 'phase_changed'
        if target == NEXT_SEGMENT:
            self.segment_index += 1
            self.cycle = 0
            done = self.segment_index >= len(self.mission.segments)
            target = Phase.COMPLETE if done else Phase.MODE_SWITCH
            kind = 'mission_complete' if done else 'segment_complete'
        if transition.guard == 'start_requested':
            kind = 'mission_started'
        elif target == Phase.ABORT:
            kind = 'abort'
        elif target == Phase.IDLE:
            kind = 'reset'
        elif source == Phase.MODE_SWITCH:
            kind = 'mode_switched'
        elif target == Phase.INFLECT:
            kind = 'inflection'
        severity = 'error' if target == Phase.ABORT else 'info'
        cause = self.abort_cause if target == Phase.ABORT else ''
        self._enter(target, source, now)
        self._events.append(Event(kind, severity, source, target,
                                  f'{phase_name(source)} -> {phase_name(target)}: {reason}',
                                  cause))

    def safety_event(self, message, cause):
        """Record a safety trigger that the mission answers itself (e.g. grounded)."""
        self._events.append(Event('safety_trigger', 'warn', self.phase, self.phase, message,
                                  cause))

    # --- helpers ---------------------------------------------------------------------
    @property
    def segment(self):
        """Return the running segment, or None."""
        if self.mission is None or self.segment_index >= len(self.mission.segments):
            return None
        return self.mission.segments[self.segment_index]

    def _volume(self, net_buoyancy):
        """Ballast volume (m^3) for a net buoyancy (kg, + heavy) about the trim, in the tank."""
        low, high = self.mission.vehicle.ballast_range
        return min(max(self._trim + self.mission.buoyancy_volume(net_buoyancy), low), high)

    def _velocity(self, now):
        return self.sensors.velocity.value(now)

    def _depth(self):
        return self.sensors.depth if self.sensors.depth is not None else 0.0

    def phase_timeout(self):
        """Timeout of the current phase, s (0: none)."""
        if self.phase not in ACTIVE_PHASES or self.plan is None:
            return 0.0
        if self.phase == Phase.SELF_TEST:
            return self.mission.limits.self_test_timeout
        if self.phase == Phase.RECOVERY:
            return self.mission.limits.recovery_timeout
        if self.phase == Phase.MODE_SWITCH:
            return self.mission.limits.mode_switch_timeout
        return self.plan.timeouts.get((self.segment_index, self.phase), 0.0)

    def self_test_failures(self, now):
        """List what keeps the pre-dive self-test from passing (empty: it passes)."""
        s = self.sensors
        failures = [reason for _, reason in self.health(now)]
        if self.command is not None:
            if s.wing_target is None or abs(s.wing_target - self.command.wing_angle) > (
                    ANSWER_TOLERANCE_ANGLE):
                failures.append('wing servo has not taken the commanded goal')
            if s.ballast_target is None or abs(s.ballast_target - self.command.ballast_volume) > (
                    ANSWER_TOLERANCE_VOLUME):
                failures.append('pump has not taken the commanded target')
        return failures

    def health(self, now):
        """Sensor and actuator health under the mission's limits: [(cause, reason)]."""
        limits = self.mission.limits
        return self.sensors.health(now, vars(limits.stale_after), limits.imu_frozen_after,
                                   limits.hull_pressure)

    # --- guards (each returns the reason it holds, or '') ------------------------------
    def guard_start_requested(self, now):
        """Hold once a mission start is pending."""
        if self._pending_mission is None:
            return ''
        name = self._pending_mission[0].name
        return f'mission {name!r} started'

    def guard_abort_requested(self, now):
        """Hold once an abort is requested; record its reason and cause."""
        if self._abort_request is None:
            return ''
        reason, cause = self._abort_request
        self.abort_reason, self.abort_cause = reason, cause
        return reason

    def guard_mission_overtime(self, now):
        """Hold (abort) when the mission has run past mission_timeout, s."""
        elapsed, limit = now - self._mission_start, self.mission.limits.mission_timeout
        if elapsed <= limit:
            return ''
        self.abort_reason = f'mission overtime: {elapsed:.0f} s > mission_timeout {limit:g} s'
        self.abort_cause = 'mission_overtime'
        return self.abort_reason

    def guard_phase_overtime(self, now):
        """Hold (abort) when the phase, or the yo of a glide, has run past its timeout."""
        timeout = self.phase_timeout()
        elapsed = now - self._phase_start
        reason = ''
        if timeout and elapsed > timeout:
            reason = f'{phase_name(self.phase)} overtime: {elapsed:.0f} s > {timeout:g} s'
            if self.phase == Phase.SELF_TEST:
                reason += ' (' + ', '.join(self.self_test_failures(now)) + ')'
        elif self.phase in (Phase.GLIDE_DIVE, Phase.GLIDE_CLIMB, Phase.INFLECT):
            yo_timeout = self.plan.timeouts[(self.segment_index, Phase.GLIDE_DIVE)]
            if now - self._yo_start > yo_timeout:
                reason = (f'yo {self.cycle + 1} overtime: {now - self._yo_start:.0f} s > '
                          f'yo_timeout {yo_timeout:g} s')
        if reason:
            self.abort_reason, self.abort_cause = reason, 'phase_overtime'
        return reason

    def guard_self_test_passed(self, now):
        """Hold after 0.5 s of self test with every check passed."""
        if now - self._phase_start < 0.5 or self.self_test_failures(now):
            return ''
        return 'every sensor fresh, wing servo and pump answer'

    def _wing_ready(self, kind):
        if self.segment.kind != kind or self.sensors.wing_angle is None:
            return ''
        error = abs(self.sensors.wing_angle - self.command.wing_angle)
        if error > WING_TOLERANCE:
            return ''
        return f'wing at {math.degrees(self.sensors.wing_angle):.1f} deg for {kind}'

    def guard_wing_ready_for_argo_profile(self, now):
        """Hold when the wing is at its command for an Argo profile."""
        return self._wing_ready('argo_profile')

    def guard_wing_ready_for_glide(self, now):
        """Hold when the wing is at its command for a glide."""
        return self._wing_ready('glide')

    def guard_wing_ready_for_ascent(self, now):
        """Hold when the wing is at its command for an ascent."""
        return self._wing_ready('ascent')

    def guard_wing_ready_for_hold(self, now):
        """Hold when the wing is at its command for a depth hold."""
        return self._wing_ready('hold')

    def guard_grounded(self, now):
        """
        Hold (a safety event) on the bottom: within bottom_margin of water_depth, or resting.

        Resting is the motion of a float on the bottom, which needs no chart: the ballast at
        a heavy target (at least stall.min_buoyancy) and the buoy not descending (slower
        than REVERSAL_SPEED down) for half the stall window, below surface_depth, while the
        phase wants to go down (a transit down, or a depth hold above its dead band).
        """
        depth = self.sensors.depth
        if depth is None:
            return ''
        bottom = self.mission.water_depth - self.mission.limits.bottom_margin
        if depth >= bottom:
            message = (f'grounded at {depth:.2f} m (bottom margin from '
                       f'{self.mission.water_depth:g} m)')
        elif not self._resting(now):
            return ''
        else:
            message = (f'grounded at {depth:.2f} m: heavy and not descending for '
                       f'{now - self._resting_since:.0f} s')
        self.safety_event(message, 'grounded')
        return message

    def _resting(self, now):
        """Whether the buoy has rested (heavy, not descending) for half the stall window."""
        s, limits = self.sensors, self.mission.limits
        heavy = s.ballast_volume is not None and s.ballast_target is not None and (
            s.ballast_volume * self.mission.vehicle.water_density >= limits.stall.min_buoyancy
            and abs(s.ballast_volume - s.ballast_target) < ANSWER_TOLERANCE_VOLUME)
        wants_down = self.phase not in (Phase.PARK, Phase.HOLD) or (
            s.depth < self._hold.target - self._hold.dead_band)
        below_surface = s.depth > limits.surface_depth    # the bottom is not the surface
        if not (heavy and wants_down and below_surface and self._velocity(now) < REVERSAL_SPEED):
            self._resting_since = None
            return False
        if self._resting_since is None:
            self._resting_since = now
        return now - self._resting_since >= limits.stall.window / 2

    def _reached_going_down(self, now, target, next_volume, lead_factor=LEAD_FACTOR):
        depth = self.sensors.depth
        if depth is None:
            return ''
        velocity = max(0.0, self._velocity(now))
        lead = lead_distance(velocity, self.command.ballast_volume - next_volume,
                             self.mission.vehicle.pump_rate, lead_factor)
        if depth < target - lead:
            return ''
        return f'{depth:.2f} m, {target:g} m less a pump lead of {lead:.2f} m'

    def _reached_going_up(self, now, target, next_volume, lead_factor=LEAD_FACTOR):
        depth = self.sensors.depth
        if depth is None:
            return ''
        velocity = max(0.0, -self._velocity(now))
        lead = lead_distance(velocity, self.command.ballast_volume - next_volume,
                             self.mission.vehicle.pump_rate, lead_factor)
        if depth > target + lead:
            return ''
        return f'{depth:.2f} m, {target:g} m plus a pump lead of {lead:.2f} m'

    def guard_park_depth_reached(self, now):
        """Hold at the park depth (m) less the pump lead."""
        return self._reached_going_down(now, self._park_target, self._volume(0.0))

    def guard_risen_in_profile(self, now):
        """Hold, in an Argo profile, once risen to the recovery depth."""
        if self.segment.kind != 'argo_profile':
            return ''
        return self._reached_going_up(now, self._recovery_target, self._volume(0.0))

    def guard_risen_in_hold(self, now):
        """Hold, in a depth hold, once risen to the recovery depth."""
        if self.segment.kind != 'hold':
            return ''
        return self._reached_going_up(now, self._recovery_target, self._volume(0.0))

    def guard_park_time_done(self, now):
        """Hold once parked for park_time, s."""
        elapsed = now - self._phase_start
        if elapsed < self.segment.values.park_time:
            return ''
        return f'parked {elapsed:.0f} s'

    def guard_profile_depth_reached(self, now):
        """Hold at the profile depth (m) less the pump lead."""
        lift = self.plan.ascent_buoyancy[self.segment_index]
        return self._reached_going_down(now, self.segment.values.profile_depth,
                                        self._volume(-lift))

    def guard_surface_reached(self, now):
        """Hold when the depth is at most surface_depth, m."""
        depth = self.sensors.depth
        if depth is None or depth > self.mission.limits.surface_depth:
            return ''
        return f'at the surface ({depth:.2f} m)'

    def guard_surface_time_done_cycles_left(self, now):
        """Hold after surface_time at the surface with Argo cycles left."""
        segment = self.segment
        if segment.kind != 'argo_profile' or self.cycle >= segment.values.cycles:
            return ''
        if now - self._phase_start < segment.values.surface_time:
            return ''
        return f'cycle {self.cycle} of {segment.values.cycles} done; next cycle'

    def guard_surface_time_done(self, now):
        """Hold after surface_time, s, at the surface."""
        if now - self._phase_start < self.segment.values.surface_time:
            return ''
        return f'{now - self._phase_start:.0f} s at the surface'

    def guard_band_bottom_reached(self, now):
        """Hold at the bottom of the glide band (m) less the pump lead."""
        v = self.segment.values
        return self._reached_going_down(now, v.bottom, self._volume(-v.climb_buoyancy),
                                        GLIDE_LEAD_FACTOR)

    def guard_band_top_reached_last_yo(self, now):
        """Hold at the top of the band on the last yo; count the yo."""
        v = self.segment.values
        if self.cycle + 1 < v.yos:
            return ''
        reason = self._reached_going_up(now, v.top, self._volume(v.dive_buoyancy),
                                        GLIDE_LEAD_FACTOR)
        if reason:
            self.cycle += 1
        return reason and f'{reason}; yo {self.cycle} of {v.yos}: leg done'

    def guard_band_top_reached(self, now):
        """Hold at the top of the glide band; count the yo."""
        v = self.segment.values
        reason = self._reached_going_up(now, v.top, self._volume(v.dive_buoyancy),
                                        GLIDE_LEAD_FACTOR)
        if reason:
            self.cycle += 1
        return reason and f'{reason}; yo {self.cycle} of {v.yos} done'

    def guard_rising_after_dive(self, now):
        """Hold, inflecting from a dive, once rising faster than REVERSAL_SPEED."""
        if self._inflect_from != Phase.GLIDE_DIVE or self._velocity(now) > -REVERSAL_SPEED:
            return ''
        return f'rising at {-self._velocity(now):.3f} m/s: wing to the climbing sign'

    def guard_sinking_after_climb(self, now):
        """Hold, inflecting from a climb, once sinking faster than REVERSAL_SPEED."""
        if self._inflect_from != Phase.GLIDE_CLIMB or self._velocity(now) < REVERSAL_SPEED:
            return ''
        return f'sinking at {self._velocity(now):.3f} m/s: wing to the diving sign'

    def guard_hold_time_done(self, now):
        """Hold once the hold depth has been held for its duration, s."""
        if self._hold_reached is None:
            return ''
        held = now - self._hold_reached
        if held < self.segment.values.duration:
            return ''
        return f'held {held:.0f} s at {self.segment.values.depth:g} m'

    def guard_reset_requested(self, now):
        """Hold once for an operator reset."""
        if not self._reset_request:
            return ''
        self._reset_request = False
        return 'reset by the operator'

    # --- entering a phase -------------------------------------------------------------
    def _enter(self, phase, source, now):
        self.phase = phase
        self._phase_start = now
        self._resting_since = None
        vehicle = self.mission.vehicle if self.mission else None
        if phase == Phase.SELF_TEST:
            self.mission, self.plan = self._pending_mission
            self._pending_mission = None
            self._trim = self.plan.trim
            self.segment_index = self.cycle = 0
            self._mission_start = now
            self._abort_request = None
            self.abort_reason = self.abort_cause = ''
            low, high = self.mission.vehicle.ballast_range
            volume = min(max(self.sensors.ballast_volume or 0.0, low), high)
            self.command = Command(self.mission.vehicle.argo_wing_angle, volume)
        elif phase == Phase.MODE_SWITCH:
            segment = self.segment
            wing = (segment.values.wing_angle if segment.kind == 'glide'
                    else vehicle.argo_wing_angle)
            self.command = Command(wing, self.command.ballast_volume)
            self._park_target = None
        elif phase == Phase.DESCENT:
            self._park_target = self.segment.values.park_depth
            self.command = Command(vehicle.argo_wing_angle,
                                   self._volume(self.segment.values.descent_buoyancy))
        elif phase in (Phase.PARK, Phase.HOLD):
            self._enter_hold(phase, now)
        elif phase == Phase.PROFILE_DESCENT:
            self.command = Command(vehicle.argo_wing_angle,
                                   self._volume(self.segment.values.descent_buoyancy))
        elif phase == Phase.ASCENT:
            lift = self.plan.ascent_buoyancy[self.segment_index]
            self.command = Command(vehicle.argo_wing_angle, self._volume(-lift))
        elif phase == Phase.SURFACE:
            if self.segment.kind == 'argo_profile':
                self.cycle += 1
        elif phase == Phase.GLIDE_DIVE:
            v = self.segment.values
            if source != Phase.INFLECT:
                self._yo_start = now
            self.command = Command(v.wing_angle, self._volume(v.dive_buoyancy))
        elif phase == Phase.GLIDE_CLIMB:
            v = self.segment.values
            self.command = Command(-v.wing_angle, self._volume(-v.climb_buoyancy))
        elif phase == Phase.INFLECT:
            v = self.segment.values
            self._inflect_from = source
            if source == Phase.GLIDE_CLIMB:
                self._yo_start = now
            volume = (self._volume(-v.climb_buoyancy) if source == Phase.GLIDE_DIVE
                      else self._volume(v.dive_buoyancy))
            self.command = Command(self.command.wing_angle, volume)
        elif phase == Phase.RECOVERY:
            self._recovery_from = source
            self._recovery_target = self._depth() - self.mission.limits.grounded_rise
            lift = min(0.1, self.mission.max_ascent_buoyancy)
            self.command = Command(vehicle.argo_wing_angle, self._volume(-lift))
        elif phase in (Phase.ABORT, Phase.COMPLETE):
            self._abort_request = None
            # No mission (a respawned node): the supervisor alone commands the ascent.
            self.command = vehicle and Command(vehicle.argo_wing_angle,
                                               vehicle.ballast_range[0])
        elif phase == Phase.IDLE:
            self.command = None
            self.mission = self.plan = None
            self.segment_index = self.cycle = 0

    def _enter_hold(self, phase, now):
        v, vehicle = self.segment.values, self.mission.vehicle
        if phase == Phase.PARK:
            target = (self._recovery_target
                      if self._recovery_from in (Phase.DESCENT, Phase.PARK) else v.park_depth)
            band, reach = v.park_dead_band, vehicle.ballast_range
        else:
            target = (self._recovery_target if self._recovery_from == Phase.HOLD
                      else v.depth)
            band = v.dead_band
            reach = (self._volume(-v.transit_buoyancy), self._volume(v.transit_buoyancy))
        self._recovery_from = None
        self._park_target = target
        self._hold_reached = None
        trim = min(max(self._trim, reach[0]), reach[1])
        self._hold = DepthHold(target, band, reach, trim=trim)
        self.command = Command(vehicle.argo_wing_angle, self._hold.update(
            self._depth(), self._velocity(now), now))

    # --- commands each step -----------------------------------------------------------
    def _control(self, now):
        if self.phase in (Phase.PARK, Phase.HOLD):
            depth = self._depth()
            if self._hold_reached is None and abs(depth - self._hold.target) <= (
                    self._hold.dead_band):
                self._hold_reached = now
            self.command = Command(self.command.wing_angle,
                                   self._hold.update(depth, self._velocity(now), now))
            self._trim = self._hold.trim
        return self.command

    # --- status ------------------------------------------------------------------------
    @property
    def trim(self):
        """Return the neutral ballast volume (m^3) the next hold starts from: plan's or learnt."""
        return self._trim

    def target_depth(self):
        """Where the current phase is going, m (0 when idle)."""
        segment = self.segment
        if segment is None or self.phase in (Phase.IDLE, Phase.SELF_TEST, Phase.MODE_SWITCH):
            return self._depth()
        v = segment.values
        if self.phase in (Phase.DESCENT, Phase.PARK, Phase.HOLD):
            return self._park_target if self._park_target is not None else self._depth()
        if self.phase == Phase.PROFILE_DESCENT:
            return v.profile_depth
        if self.phase == Phase.GLIDE_DIVE:
            return v.bottom
        if self.phase == Phase.GLIDE_CLIMB:
            return v.top
        if self.phase == Phase.INFLECT:
            return v.bottom if self._inflect_from == Phase.GLIDE_DIVE else v.top
        if self.phase == Phase.RECOVERY:
            return self._recovery_target
        return 0.0

    def mode(self):
        """Argo or Glider by the running segment (the target mode while switching)."""
        if self.phase == Phase.IDLE or self.mission is None:
            return Mode.NONE
        segment = self.segment
        if self.phase in (Phase.ABORT, Phase.COMPLETE, Phase.SELF_TEST) or segment is None:
            return Mode.ARGO
        return Mode.GLIDER if segment.mode == 'glider' else Mode.ARGO

    def status(self, now):
        """Return the Status for MissionState at ``now``."""
        running = self.mission is not None
        return Status(
            mode=self.mode(), phase=self.phase,
            mission_name=self.mission.name if running else '',
            segment_index=(min(self.segment_index, len(self.mission.segments) - 1)
                           if running else 0),
            segment_count=len(self.mission.segments) if running else 0,
            cycle=self.cycle, depth=self._depth(), target_depth=self.target_depth(),
            wing_angle_target=self.command.wing_angle if self.command else 0.0,
            ballast_target=self.command.ballast_volume if self.command else 0.0,
            phase_elapsed=now - self._phase_start if running else 0.0,
            mission_elapsed=now - self._mission_start if running else 0.0,
            phase_timeout=self.phase_timeout(),
            abort_reason=self.abort_reason, abort_cause=self.abort_cause)
