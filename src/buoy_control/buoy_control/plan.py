"""
The mission plan: every phase with its expected time from the dynamics model (no ROS).

Speeds come from :class:`buoy_model.Dynamics.steady_glide` (Argo mode is the glide
at the Argo wing angle, i.e. the terminal speed); each transit adds half the pump's travel
time (the buoy accelerates while the pump moves). A timeout shorter than the expected time
of its phase is a problem naming the timeout's key and line.
"""
from dataclasses import dataclass, field
import math

from .mission import Problem
from .phases import Phase

MARGIN_FACTOR = 2.0     # an absent timeout is MARGIN_FACTOR x expected + MARGIN_TIME
MARGIN_TIME = 30.0      # s
SELF_TEST_TIME = 2.0    # s, what the self-test needs when everything answers


class Physics:
    """Steady speeds of the buoy from the dynamics model, cached per (wing angle, m0)."""

    def __init__(self, dynamics=None):
        if dynamics is None:
            from buoy_model import Dynamics
            dynamics = Dynamics()
        self.dynamics = dynamics
        self._cache = {}

    def velocity(self, wing_angle, net_buoyancy):
        """(forward, down) steady velocity, m/s, for alpha_w (rad) and m0 (kg, + heavy)."""
        key = (round(wing_angle, 6), round(net_buoyancy, 6))
        if key not in self._cache:
            glide = self.dynamics.steady_glide(wing_angle, net_buoyancy)
            self._cache[key] = (glide.forward, glide.heave)
        return self._cache[key]

    def neutral_volume(self):
        """Return the ballast volume (m^3) at which the model is neutral at the surface density."""
        params = self.dynamics.params
        return (params.buoyant_mass - params['vehicle.mass']) / params.reference_density

    def vertical_speed(self, wing_angle, net_buoyancy):
        """|steady vertical speed|, m/s."""
        return abs(self.velocity(wing_angle, net_buoyancy)[1])

    def buoyancy_for_speed(self, wing_angle, speed, largest):
        """Return the m0 (kg) of an Argo ascent at ``speed`` m/s; None above ``largest``."""
        if self.vertical_speed(wing_angle, -largest) < speed:
            return None
        low, high = 1e-4, largest
        for _ in range(40):
            middle = 0.5 * (low + high)
            if self.vertical_speed(wing_angle, -middle) < speed:
                low = middle
            else:
                high = middle
        return high


@dataclass
class Step:
    """One planned phase: depths in m (positive down), times in s, X travel in m."""

    segment: int
    phase: Phase
    start_depth: float
    end_depth: float
    expected: float
    timeout: float
    note: str = ''
    forward: float = 0.0


@dataclass
class Plan:
    """The phases of a mission in order, with what the machine needs from them."""

    steps: list = field(default_factory=list)
    timeouts: dict = field(default_factory=dict)       # (segment, Phase) -> s
    ascent_buoyancy: dict = field(default_factory=dict)  # segment -> kg of lift
    problems: list = field(default_factory=list)
    trim: float = 0.0   # m^3, the ballast volume the model is neutral at (the holds' first trim)

    @property
    def duration(self):
        """Return the expected mission time, s."""
        return sum(step.expected for step in self.steps)

    @property
    def depth_range(self):
        """(shallowest, deepest) planned depth, m."""
        depths = [d for step in self.steps for d in (step.start_depth, step.end_depth)]
        return (min(depths), max(depths)) if depths else (0.0, 0.0)

    @property
    def distance(self):
        """Return the expected travel along X, m."""
        return sum(step.forward for step in self.steps)


class _Planner:
    """Walks the segments keeping the depth, wing angle and ballast volume they leave."""

    def __init__(self, mission, physics):
        self.mission = mission
        self.physics = physics
        self.plan = Plan()
        self.depth = 0.0
        self.wing = mission.vehicle.argo_wing_angle
        self.volume = 0.0

    def problem(self, key, message):
        self.plan.problems.append(Problem(self.mission.lines.get(key, 1), key, message))

    def pump_time(self, volume):
        """Return the pump time (s) to ``volume`` (m^3) and move the cursor there."""
        seconds = abs(volume - self.volume) / self.mission.vehicle.pump_rate
        self.volume = volume
        return seconds

    def timeout(self, segment, phase, given, expected, key, minimum=None):
        """Return a phase timeout: given, or a margin over the expected time."""
        needed = expected if minimum is None else minimum
        if given is None:
            given = MARGIN_FACTOR * expected + MARGIN_TIME
        elif given < needed:
            self.problem(key, f'{given:g} s is shorter than the {needed:.0f} s the dynamics '
                         f'model needs for {phase.name.lower()}')
        self.plan.timeouts[(segment.index, phase)] = given
        return given

    def add(self, segment, phase, end_depth, expected, timeout, note='', forward=0.0):
        self.plan.steps.append(Step(segment.index if segment else -1, phase, self.depth,
                                    end_depth, expected, timeout, note, forward))
        self.depth = end_depth

    def transit(self, wing, m0, target_depth):
        """Return (expected s, forward m) to ``target_depth`` at wing angle, m0."""
        pump = self.pump_time(self.mission.buoyancy_volume(m0))
        forward, down = self.physics.velocity(wing, m0)
        seconds = 0.5 * pump + abs(target_depth - self.depth) / abs(down)
        return seconds, abs(forward) * abs(target_depth - self.depth) / abs(down)

    def mode_switch(self, segment, wing):
        limits = self.mission.limits
        seconds = abs(wing - self.wing) / self.mission.vehicle.wing_rate
        self.wing = wing
        self.timeout(segment, Phase.MODE_SWITCH, limits.mode_switch_timeout, seconds,
                     'limits.mode_switch_timeout')
        self.add(segment, Phase.MODE_SWITCH, self.depth, seconds, limits.mode_switch_timeout,
                 f'wings to {math.degrees(wing):.0f} deg')

    def surface(self):
        return self.mission.limits.surface_depth

    def argo_profile(self, segment):
        v, argo = segment.values, self.mission.vehicle.argo_wing_angle
        keys = {phase: segment.key(f'timeouts.{name}') for phase, name in (
            (Phase.DESCENT, 'descent'), (Phase.PARK, 'park'),
            (Phase.PROFILE_DESCENT, 'profile_descent'), (Phase.ASCENT, 'ascent'),
            (Phase.SURFACE, 'surface'))}
        lift = self.physics.buoyancy_for_speed(argo, v.ascent_rate,
                                               self.mission.max_ascent_buoyancy)
        if lift is None:
            fastest = self.physics.vertical_speed(argo, -self.mission.max_ascent_buoyancy)
            self.problem(segment.key('ascent_rate'), f'{v.ascent_rate:g} m/s is faster than '
                         f'the tank allows (at most {fastest:.3f} m/s)')
            return
        self.plan.ascent_buoyancy[segment.index] = lift
        for cycle in range(v.cycles):
            tag = f'cycle {cycle + 1}/{v.cycles}'
            seconds, _ = self.transit(argo, v.descent_buoyancy, v.park_depth)
            timeout = self.timeout(segment, Phase.DESCENT, v.timeouts.descent, seconds,
                                   keys[Phase.DESCENT])
            self.add(segment, Phase.DESCENT, v.park_depth, seconds, timeout, tag)
            self.volume = 0.0
            timeout = self.timeout(segment, Phase.PARK, v.timeouts.park, v.park_time,
                                   keys[Phase.PARK])
            self.add(segment, Phase.PARK, v.park_depth, v.park_time, timeout,
                     f'hold within {v.park_dead_band:g} m')
            seconds, _ = self.transit(argo, v.descent_buoyancy, v.profile_depth)
            timeout = self.timeout(segment, Phase.PROFILE_DESCENT, v.timeouts.profile_descent,
                                   seconds, keys[Phase.PROFILE_DESCENT])
            self.add(segment, Phase.PROFILE_DESCENT, v.profile_depth, seconds, timeout)
            seconds, _ = self.transit(argo, -lift, self.surface())
            timeout = self.timeout(segment, Phase.ASCENT, v.timeouts.ascent, seconds,
                                   keys[Phase.ASCENT])
            self.add(segment, Phase.ASCENT, self.surface(), seconds, timeout,
                     f'{v.ascent_rate:g} m/s with {lift:.3f} kg of lift')
            timeout = self.timeout(segment, Phase.SURFACE, v.timeouts.surface, v.surface_time,
                                   keys[Phase.SURFACE])
            self.add(segment, Phase.SURFACE, self.surface(), v.surface_time, timeout)

    def glide(self, segment):
        v, limits = segment.values, self.mission.limits
        reversal = (self.mission.buoyancy_volume(v.dive_buoyancy + v.climb_buoyancy)
                    / self.mission.vehicle.pump_rate)
        self.timeout(segment, Phase.INFLECT, limits.inflection_timeout, 0.5 * reversal,
                     'limits.inflection_timeout', minimum=0.5 * reversal)
        steps_before = len(self.plan.steps)
        for yo in range(v.yos):
            tag = f'yo {yo + 1}/{v.yos}'
            self.wing = v.wing_angle
            seconds, forward = self.transit(v.wing_angle, v.dive_buoyancy, v.bottom)
            self.add(segment, Phase.GLIDE_DIVE, v.bottom, seconds, v.yo_timeout, tag, forward)
            self.add(segment, Phase.INFLECT, v.bottom, 0.25 * reversal,
                     limits.inflection_timeout, 'wing flips when the buoy starts to rise')
            self.wing = -v.wing_angle
            seconds, forward = self.transit(-v.wing_angle, -v.climb_buoyancy, v.top)
            self.add(segment, Phase.GLIDE_CLIMB, v.top, seconds, v.yo_timeout, tag, forward)
            if yo + 1 < v.yos:
                self.add(segment, Phase.INFLECT, v.top, 0.25 * reversal,
                         limits.inflection_timeout, 'wing flips when the buoy starts to sink')
        yo_time = sum(step.expected for step in self.plan.steps[steps_before:]) / v.yos
        yo_timeout = self.timeout(segment, Phase.GLIDE_DIVE, v.yo_timeout, yo_time,
                                  segment.key('yo_timeout'))
        self.plan.timeouts[(segment.index, Phase.GLIDE_CLIMB)] = yo_timeout
        for step in self.plan.steps[steps_before:]:
            if step.phase != Phase.INFLECT:
                step.timeout = yo_timeout

    def ascent(self, segment):
        v = segment.values
        lift = v.buoyancy if v.buoyancy is not None else self.mission.max_ascent_buoyancy
        self.plan.ascent_buoyancy[segment.index] = lift
        seconds, _ = self.transit(self.wing, -lift, self.surface())
        timeout = self.timeout(segment, Phase.ASCENT, v.timeout, seconds, segment.key('timeout'))
        self.add(segment, Phase.ASCENT, self.surface(), seconds, timeout,
                 f'{lift:.3f} kg of lift')
        self.plan.timeouts[(segment.index, Phase.SURFACE)] = v.surface_time + MARGIN_TIME
        self.add(segment, Phase.SURFACE, self.surface(), v.surface_time,
                 v.surface_time + MARGIN_TIME)

    def hold(self, segment):
        v = segment.values
        m0 = v.transit_buoyancy if v.depth >= self.depth else -v.transit_buoyancy
        seconds, _ = self.transit(self.wing, m0, v.depth)
        self.volume = 0.0
        expected = seconds + v.duration
        timeout = self.timeout(segment, Phase.HOLD, v.timeout, expected, segment.key('timeout'))
        self.add(segment, Phase.HOLD, v.depth, expected, timeout,
                 f'{v.duration:g} s within {v.dead_band:g} m')

    def run(self):
        limits = self.mission.limits
        self.plan.trim = self.physics.neutral_volume()
        self.plan.timeouts[(-1, Phase.SELF_TEST)] = limits.self_test_timeout
        self.add(None, Phase.SELF_TEST, 0.0, SELF_TEST_TIME, limits.self_test_timeout,
                 'every sensor fresh, actuators answer')
        for segment in self.mission.segments:
            wing = (segment.values.wing_angle if segment.kind == 'glide'
                    else self.mission.vehicle.argo_wing_angle)
            self.mode_switch(segment, wing)
            getattr(self, segment.kind)(segment)
        if limits.mission_timeout < self.plan.duration:
            self.problem('limits.mission_timeout', f'{limits.mission_timeout:g} s is shorter '
                         f'than the {self.plan.duration:.0f} s the plan needs')
        return self.plan


def make_plan(mission, physics):
    """Make the Plan of a validated mission (``problems``: timeouts too short)."""
    return _Planner(mission, physics).run()


def plan_problems(mission, physics):
    """Return the problems the plan finds (timeouts against the physics)."""
    return make_plan(mission, physics).problems


def format_plan(mission, plan):
    """Format the plan as text: segments, phases, expected times and the totals."""
    lines = [f'mission {mission.name!r} ({mission.source}): {len(mission.segments)} segments, '
             f'water {mission.water_depth:g} m, max depth {mission.limits.max_depth:g} m']
    lines.append(f'{"seg":>3} {"phase":<16} {"from m":>7} {"to m":>7} {"expect s":>9} '
                 f'{"timeout s":>9}  note')
    for step in plan.steps:
        segment = '-' if step.segment < 0 else str(step.segment)
        label = ([] if step.segment < 0 else [mission.segments[step.segment].kind]) + (
            [step.note] if step.note else [])
        lines.append(f'{segment:>3} {step.phase.name.lower():<16} {step.start_depth:7.2f} '
                     f'{step.end_depth:7.2f} {step.expected:9.1f} {step.timeout:9.1f}  '
                     + ': '.join(label))
    shallow, deep = plan.depth_range
    lines.append(f'expected duration {plan.duration:.0f} s (mission_timeout '
                 f'{mission.limits.mission_timeout:g} s), depth {shallow:.2f}..{deep:.2f} m, '
                 f'travel along X {plan.distance:.1f} m')
    return '\n'.join(lines)
