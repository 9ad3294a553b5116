"""
What a mission did, read from its bag: phases, depths, distance, glide angles, aborts, faults.

No rclpy: the messages are decoded with the definitions stored in the bag, and the phase
names come from the recorded ``MissionState`` definition's ``PHASE_*`` constants, so an old
bag is read with the numbering it was written with. Times are seconds from the first
message of the bag, on the clock the bag was recorded on (simulation time in simulation).

Keys of the dictionary :func:`summarize` returns (``summary.json`` of ``./buoy demo``):

- ``mission``: the mission's name ('' when the bag has no mission state);
- ``duration``: s, first to last message of the bag;
- ``phases``: one ``{phase, start, duration}`` per phase in order of entry, from the first
  phase that is not idle;
- ``final_phase``: the phase the mission ended in;
- ``max_depth``: m, positive down (plant truth, else the depth sensor);
- ``horizontal_distance``: m, X at the end minus X at the start (simulation truth only);
- ``yos``: one ``{yo, start, duration, glide_angle_deg, dive_angle_deg, climb_angle_deg}``
  per glide yo (a dive phase and the climb that follows it); angles from the truth over the
  steady middle of each leg (see :func:`leg_angle`), degrees below the horizontal;
- ``aborts``: one ``{time, reason, cause}`` per abort event;
- ``driver_faults``: ``{status name: {level name: count}}`` of every WARN, ERROR or STALE
  /diagnostics status seen.
"""
import math
import re

from .decode import DecodeError, Decoders

MISSION_STATE = 'buoy_msgs/msg/MissionState'
MISSION_EVENT = 'buoy_msgs/msg/MissionEvent'
PLANT_STATE = 'buoy_msgs/msg/PlantState'
DEPTH = 'buoy_msgs/msg/Depth'
DIAGNOSTICS = 'diagnostic_msgs/msg/DiagnosticArray'
STEADY_PART = (0.2, 0.8)   # the fraction of a glide leg taken as steady flight
LEVEL_NAMES = {1: 'WARN', 2: 'ERROR', 3: 'STALE'}
CONSTANT = re.compile(r'^\s*uint8\s+(PHASE|KIND)_([A-Z_]+)\s*=\s*(\d+)', re.MULTILINE)


def constants(definition: str, prefix: str) -> dict:
    """
    {value: lower-case name} of the ``uint8 PREFIX_NAME = value`` lines of a .msg text.

    Only the message's own text counts, not the definitions of its fields' types after it.
    """
    own = definition.split('\n' + '=' * 80)[0]
    return {int(value): name.lower().replace('_', ' ')
            for kind, name, value in CONSTANT.findall(own) if kind == prefix}


def leg_angle(points) -> float:
    """
    Glide angle (degrees below the horizontal) of one leg's (x, z) points, in m.

    The angle of the straight line through the middle ``STEADY_PART`` of the leg: the
    vertical distance over the horizontal one, so inflection transients at both ends do not
    count. NaN when the leg has fewer than three points or does not move horizontally.
    """
    begin, end = (int(len(points) * f) for f in STEADY_PART)
    steady = points[begin:end]
    if len(steady) < 3:
        return math.nan
    dx = abs(steady[-1][0] - steady[0][0])
    dz = abs(steady[-1][1] - steady[0][1])
    return math.degrees(math.atan2(dz, dx)) if dx > 0.0 else math.nan


class _Series:
    """The decoded messages the summary needs, in bag order."""

    def __init__(self, reader):
        topics, _, definitions = reader.topics()
        self.definitions = definitions
        self.by_type = {
            name: [n for n, info in topics.items() if info.type == name]
            for name in (MISSION_STATE, MISSION_EVENT, PLANT_STATE, DEPTH, DIAGNOSTICS)
        }
        wanted = {self._preferred(MISSION_STATE, 'mission/state'): MISSION_STATE,
                  self._preferred(MISSION_EVENT, 'mission/events'): MISSION_EVENT,
                  self._preferred(PLANT_STATE, 'plant/state'): PLANT_STATE,
                  self._preferred(DEPTH, 'depth'): DEPTH,
                  self._preferred(DIAGNOSTICS, 'diagnostics'): DIAGNOSTICS}
        wanted.pop(None, None)
        decoders = Decoders(definitions)
        self.rows = {type_name: [] for type_name in wanted.values()}
        self.start = self.end = None
        for message in reader.messages():
            self.start = message.log_time if self.start is None else self.start
            self.end = message.log_time
            type_name = wanted.get(message.topic)
            if type_name is None:
                continue
            try:
                decoded = decoders.decode(type_name, message.data)
            except DecodeError as error:
                reader.problems.append(f'{message.topic}: {error}')
                continue
            self.rows[type_name].append((message.log_time, decoded))

    def _preferred(self, type_name, name):
        names = sorted(self.by_type[type_name])
        for topic in names:
            if topic.strip('/') == name:
                return topic
        return names[0] if names else None

    def seconds(self, log_time) -> float:
        """Seconds from the bag's first message."""
        return (log_time - self.start) * 1e-9

    def get(self, type_name):
        return self.rows.get(type_name, [])


def _phases(series, names):
    """
    Return [(phase value, start s)] in order of entry, from the first phase that is not idle.

    The mission node idles until a mission starts; the mission's phases begin after.
    """
    idle = next((value for value, name in names.items() if name == 'idle'), None)
    entries = []
    for log_time, state in series.get(MISSION_STATE):
        if not entries and state.phase == idle:
            continue
        if not entries or entries[-1][0] != state.phase:
            entries.append((state.phase, series.seconds(log_time)))
    return entries


def _yos(series, entries, names):
    """One record per dive phase and the climb after it, with the truth's glide angles."""
    by_name = {name: value for value, name in names.items()}
    dive, climb = by_name.get('glide dive'), by_name.get('glide climb')
    truth = [(series.seconds(t), (m.x, m.z)) for t, m in series.get(PLANT_STATE)]
    end_time = series.seconds(series.end) if series.end is not None else 0.0
    spans = [(phase, start, entries[i + 1][1] if i + 1 < len(entries) else end_time)
             for i, (phase, start) in enumerate(entries)]

    def points(begin, end):
        return [xz for t, xz in truth if begin <= t < end]

    yos = []
    for i, (phase, start, end) in enumerate(spans):
        if phase != dive:
            continue
        climb_span = next((s for s in spans[i + 1:] if s[0] in (climb, dive)), None)
        climb_span = climb_span if climb_span and climb_span[0] == climb else None
        dive_angle = leg_angle(points(start, end))
        climb_angle = leg_angle(points(climb_span[1], climb_span[2])) if climb_span else math.nan
        finite = [a for a in (dive_angle, climb_angle) if not math.isnan(a)]
        finish = climb_span[2] if climb_span else end
        yos.append({'yo': len(yos) + 1, 'start': round(start, 2),
                    'duration': round(finish - start, 2),
                    'glide_angle_deg': _number(sum(finite) / len(finite) if finite else math.nan),
                    'dive_angle_deg': _number(dive_angle),
                    'climb_angle_deg': _number(climb_angle)})
    return yos


def _number(value, digits=2):
    """Return a JSON-ready float (None for NaN)."""
    return None if value is None or math.isnan(value) else round(float(value), digits) + 0.0


def summarize(reader) -> dict:
    """Return the summary of the mission recorded in ``reader``'s bag (see the module doc)."""
    series = _Series(reader)
    names = constants(series.definitions.get(MISSION_STATE, ''), 'PHASE')
    entries = _phases(series, names)
    end_time = series.seconds(series.end) if series.end is not None else 0.0
    phases = [
        {
            'phase': names.get(phase, f'phase {phase}'),
            'start': round(start, 2),
            'duration': round(
                (entries[i + 1][1] if i + 1 < len(entries) else end_time) - start, 2
            ),
        }
        for i, (phase, start) in enumerate(entries)
    ]
    truth = series.get(PLANT_STATE)
    if truth:
        max_depth = max(m.z for _, m in truth)
        distance = truth[-1][1].x - truth[0][1].x
    else:
        depths = [m.depth for _, m in series.get(DEPTH)]
        max_depth = max(depths) if depths else math.nan
        distance = math.nan
    kinds = constants(series.definitions.get(MISSION_EVENT, ''), 'KIND')
    aborts = [{'time': round(series.seconds(t), 2), 'reason': event.message,
               'cause': getattr(event, 'cause', '')}
              for t, event in series.get(MISSION_EVENT) if kinds.get(event.kind) == 'abort']
    faults = {}
    for _, array in series.get(DIAGNOSTICS):
        for status in array.status:
            level = LEVEL_NAMES.get(int.from_bytes(status.level, 'little')
                                    if isinstance(status.level, bytes) else status.level)
            if level:
                tally = faults.setdefault(status.name, {})
                tally[level] = tally.get(level, 0) + 1
    states = series.get(MISSION_STATE)
    return {
        'mission': states[-1][1].mission_name if states else '',
        'duration': round(end_time, 2),
        'phases': phases,
        'final_phase': phases[-1]['phase'] if phases else '',
        'max_depth': _number(max_depth),
        'horizontal_distance': _number(distance),
        'yos': _yos(series, entries, names),
        'aborts': aborts,
        'driver_faults': faults,
    }


def format_summary(summary: dict, model_angles=None) -> str:
    """
    Return the summary as a readable table.

    ``model_angles`` lists the model's angle per yo (deg).
    """
    lines = [f"mission {summary['mission'] or '(none)'}: {summary['duration']:.1f} s, "
             f"ended in {summary['final_phase'] or '(no mission state)'}", '',
             f"  {'phase':<18} {'start s':>9} {'duration s':>11}"]
    lines += [
        f"  {p['phase']:<18} {p['start']:>9.1f} {p['duration']:>11.1f}" for p in summary['phases']
    ]
    lines += ['', f"  maximum depth        {_text(summary['max_depth'], 'm')}",
              f"  horizontal distance  {_text(summary['horizontal_distance'], 'm')}"]
    if summary['yos']:
        lines += ['', f"  {'yo':>3} {'start s':>9} {'duration s':>11} {'glide deg':>10} "
                      f"{'dive deg':>9} {'climb deg':>10} {'model deg':>10}"]
        for i, yo in enumerate(summary['yos']):
            model = model_angles[i] if model_angles and i < len(model_angles) else None
            lines.append(f"  {yo['yo']:>3} {yo['start']:>9.1f} {yo['duration']:>11.1f} "
                         f"{_text(yo['glide_angle_deg']):>10} {_text(yo['dive_angle_deg']):>9} "
                         f"{_text(yo['climb_angle_deg']):>10} {_text(model):>10}")
    aborts = summary['aborts']
    lines += ['', '  aborts: ' + ('none' if not aborts else
                                  '; '.join(f"{a['time']:.1f} s {a['cause']}: {a['reason']}"
                                            for a in aborts))]
    faults = summary['driver_faults']
    lines.append('  driver faults seen: ' + ('none' if not faults else ', '.join(
        f"{name} ({', '.join(f'{level} x{count}' for level, count in sorted(tally.items()))})"
        for name, tally in sorted(faults.items()))))
    return '\n'.join(lines)


def _text(value, unit=''):
    return '-' if value is None else f'{value:.2f}{" " + unit if unit else ""}'
