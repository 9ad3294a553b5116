"""
Replay's logic: what an operator did, and whether two runs made the same transitions (no ROS).

A run's story is its ``mission/events`` and ``safety/events`` (buoy_msgs/MissionEvent). Replay
feeds a recorded run's sensor topics, on the bag's clock, to a fresh mission node and a fresh
safety node, re-issues the operator's commands (:func:`operator_commands`) at the times the bag
shows, and compares the fresh nodes' events with the recorded ones (:func:`compare`): each
stream in order, the same (kind, from phase, to phase, cause) and times within a tolerance
(:func:`default_tolerance`). Messages (the human-readable text with the numbers) are shown but
not compared: a depth printed as 4.02 m in one run may be 4.03 m in the other.

Times are seconds on the bag's clock (simulation time for a simulated run).
"""
from dataclasses import dataclass

from .phases import phase_name

MISSION = 'mission'
SAFETY = 'safety'
# MissionEvent.KIND_* by value (tests/test_replay.py holds this to buoy_msgs' numbering).
KIND_NAMES = ('mission_started', 'phase_changed', 'mode_switched', 'inflection',
              'segment_complete', 'mission_complete', 'abort', 'reset', 'safety_trigger')
MISSION_STARTED, ABORT, RESET = 0, 6, 7
COMMANDED = 'commanded'                       # safety.COMMANDED: an operator's abort
SAFETY_ABORT_PREFIX = 'abort latched: '       # safety_node: message of a latched abort
FORWARDED_ABORT = 'safety supervisor: '       # mission_node: an abort the supervisor latched
MATCH_WINDOW = 5.0    # s: longer than any sensor's stale_after default, see lateness()


class ReplayError(ValueError):
    """A recording that cannot be replayed; the message says what is missing."""


def kind_name(kind):
    """Return the name of a MissionEvent.KIND_* value ('phase_changed'), or 'kind N'."""
    return KIND_NAMES[kind] if 0 <= kind < len(KIND_NAMES) else f'kind {kind}'


@dataclass(frozen=True)
class Transition:
    """One MissionEvent of a stream ('mission' or 'safety'), at ``time`` (s, bag clock)."""

    stream: str
    time: float
    kind: int
    from_phase: int
    to_phase: int
    cause: str
    message: str

    @property
    def key(self):
        """Return what must be the same in two runs: (kind, from phase, to phase, cause)."""
        return self.kind, self.from_phase, self.to_phase, self.cause

    def describe(self, origin=0.0):
        """Return one line: time from ``origin`` (s), kind, phases, cause, message."""
        cause = f' [{self.cause}]' if self.cause else ''
        return (f't={self.time - origin:.2f} s {self.stream} {kind_name(self.kind)} '
                f'{phase_name(self.from_phase)} -> {phase_name(self.to_phase)}{cause}: '
                f'{self.message}')


def transition_of(stream, event):
    """Return the Transition of a MissionEvent (an rclpy message or one decoded from a bag)."""
    stamp = event.header.stamp
    return Transition(stream, stamp.sec + stamp.nanosec * 1e-9, int(event.kind),
                      int(event.from_phase), int(event.to_phase), event.cause, event.message)


@dataclass(frozen=True)
class OperatorCommand:
    """A service call to repeat at ``time`` (s): ``service`` relative name, its text argument."""

    time: float
    service: str          # mission/start, mission/abort, mission/reset, safety/abort, safety/reset
    argument: str = ''    # the mission YAML for mission/start, the reason for an abort

    def describe(self, origin=0.0):
        """Return one line: time from ``origin`` (s), the service and a short argument."""
        argument = ''
        if self.service == 'mission/start':
            name = next((line.split(':', 1)[1].strip() for line in self.argument.splitlines()
                         if line.startswith('name:')), '?')
            argument = f' (mission {name})'
        elif self.argument:
            argument = f' ({self.argument})'
        return f't={self.time - origin:.2f} s {self.service}{argument}'


def operator_commands(mission_events, safety_events, plans):
    """
    Return the OperatorCommands that produced a recorded run, in time order.

    ``plans`` is the text of every mission the mission node accepted (``mission/plan``), in
    order: the n-th mission start flies the n-th plan. A safety abort of cause 'commanded'
    was ``safety/abort`` (``mission abort``); a mission abort of cause 'commanded' that the
    supervisor did not forward was ``mission/abort``; resets of either stream were the
    stream's reset service. ReplayError if a start has no plan.
    """
    commands = []
    starts = [event for event in mission_events if event.kind == MISSION_STARTED]
    if len(plans) < len(starts):
        raise ReplayError(f'{len(starts)} mission starts but {len(plans)} mission texts '
                          '(mission/plan): the bag does not say what every start flew')
    commands += [OperatorCommand(event.time, 'mission/start', plan)
                 for event, plan in zip(starts, plans)]
    for event in mission_events:
        if event.kind == RESET:
            commands.append(OperatorCommand(event.time, 'mission/reset'))
        elif event.kind == ABORT and event.cause == COMMANDED and (
                FORWARDED_ABORT not in event.message):
            commands.append(OperatorCommand(event.time, 'mission/abort',
                                            event.message.split(': ', 1)[-1]))
    for event in safety_events:
        if event.kind == RESET:
            commands.append(OperatorCommand(event.time, 'safety/reset'))
        elif event.kind == ABORT and event.cause == COMMANDED:
            commands.append(OperatorCommand(event.time, 'safety/abort',
                                            event.message.removeprefix(SAFETY_ABORT_PREFIX)))
    # A reset is refused while the supervisor is latched: safety's first at the same time.
    order = {'safety/reset': 0, 'mission/reset': 1}
    return sorted(commands, key=lambda command: (command.time, order.get(command.service, 0)))


def lateness(samples, reports):
    """
    Return how much later (s) than at once a node heard a sensor, at worst.

    ``samples``: (stamp, value) of every reading the sensor published, in order;
    ``reports``: (stamp, value) of the reading the node said it held at that stamp (the
    depth in ``mission/state``). A report's age is its stamp minus the stamp of the latest
    sample of its value; a node that hears at once holds readings up to one sampling period
    old, so that period (the median interval) is taken off. A value can recur by chance
    (the buoy passes a depth on the way down and up): matches older than ``MATCH_WINDOW``
    are not ones (the supervisor would have aborted on a depth that stale). 0 when nothing
    matches.
    """
    stamps = {}
    for stamp, value in samples:
        stamps.setdefault(value, []).append(stamp)
    ages = []
    for stamp, value in reports:
        heard = [t for t in stamps.get(value, ()) if stamp - MATCH_WINDOW <= t <= stamp]
        if heard:
            ages.append(stamp - heard[-1])
    intervals = sorted(b[0] - a[0] for a, b in zip(samples, samples[1:]))
    period = intervals[len(intervals) // 2] if intervals else 0.0
    return max(0.0, max(ages, default=0.0) - period)


def stall(stamps):
    """
    Return how long (s) a node that reports periodically went quiet beyond its period, at worst.

    ``stamps``: the times of its reports (``mission/state``: at ``state_rate`` and at every
    transition), in order. The longest interval less the median one: a node starved of the
    CPU that long took no step meanwhile, so a transition it made then came that much late.
    0 for fewer than two reports.
    """
    intervals = sorted(b - a for a, b in zip(stamps, stamps[1:]))
    if not intervals:
        return 0.0
    return max(0.0, intervals[-1] - intervals[len(intervals) // 2])


def default_tolerance(control_period, clock_step, recorded_lateness=0.0):
    """
    Return the largest time difference (s) between a recorded and a replayed transition.

    A guard fires at the first control step (``control_period``, s) after its condition holds.
    The fresh node's steps have another phase than the recorded node's (up to one period),
    and a reading that arrived just before a step in one run may arrive just after it in the
    other (one period more). The fresh nodes' clock advances in steps of ``clock_step`` (s of
    bag time between two /clock messages), which stamps their inputs up to that much early.
    The fresh nodes hear each reading at its sample time; the recorded ones heard it up to
    ``recorded_lateness`` (s, see :func:`lateness` and :func:`stall`) later on their loaded
    machine.
    """
    return 2.0 * control_period + clock_step + recorded_lateness


@dataclass(frozen=True)
class Divergence:
    """The first difference in one stream: the recorded and replayed Transition (None: absent)."""

    stream: str
    index: int
    recorded: Transition
    replayed: Transition
    reason: str

    @property
    def time(self):
        """Return when the runs part, in s of bag time: the earlier of the two."""
        return min(t.time for t in (self.recorded, self.replayed) if t is not None)

    def describe(self, origin=0.0):
        """Return the report: the reason, then the recorded and the replayed transition."""
        def line(transition):
            return transition.describe(origin) if transition else '(none)'
        return (f'first divergence at t={self.time - origin:.2f} s, {self.stream} event '
                f'#{self.index + 1}: {self.reason}\n'
                f'  recorded: {line(self.recorded)}\n  replayed: {line(self.replayed)}')


@dataclass(frozen=True)
class Comparison:
    """The outcome of :func:`compare`."""

    matched: dict             # stream -> number of transitions reproduced
    largest_offset: float     # s, the largest |replayed - recorded| time among the matched
    ignored: int              # recorded transitions after ``until``: beyond what was replayed
    divergence: Divergence = None

    @property
    def same(self):
        """Whether the replay reproduced every compared transition."""
        return self.divergence is None


def _first_divergence(stream, recorded, replayed, tolerance, cut):
    offsets = []
    for index, expected in enumerate(recorded):
        if index >= len(replayed):
            return offsets, Divergence(stream, index, expected, None, 'not replayed')
        actual = replayed[index]
        if actual.key != expected.key:
            return offsets, Divergence(stream, index, expected, actual, 'different transition')
        offset = actual.time - expected.time
        if abs(offset) > tolerance:
            return offsets, Divergence(stream, index, expected, actual,
                                       f'{offset:+.2f} s apart (tolerance {tolerance:g} s)')
        offsets.append(abs(offset))
    extra = [t for t in replayed[len(recorded):] if t.time <= cut]
    if extra:
        return offsets, Divergence(stream, len(recorded), None, extra[0], 'extra transition')
    return offsets, None


def compare(recorded, replayed, tolerance, until=None):
    """
    Compare two runs' Transitions (each a list of both streams, in order); return a Comparison.

    Each stream is compared in order. Recorded transitions later than ``until`` - tolerance
    (s: the end of what was replayed) are ignored, and so are replayed ones that late beyond
    the recorded ones; the divergence is the earliest of the streams' first differences.
    """
    cut = float('inf') if until is None else until - tolerance
    matched, offsets, divergences, ignored = {}, [], [], 0
    for stream in (MISSION, SAFETY):
        mine = [t for t in recorded if t.stream == stream]
        kept = [t for t in mine if t.time <= cut]
        ignored += len(mine) - len(kept)
        found, divergence = _first_divergence(
            stream, kept, [t for t in replayed if t.stream == stream], tolerance, cut)
        matched[stream] = len(found)
        offsets += found
        if divergence is not None:
            divergences.append(divergence)
    first = min(divergences, key=lambda d: d.time) if divergences else None
    return Comparison(matched, max(offsets, default=0.0), ignored, first)
