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
- ``yos``: one record per glide yo (a dive phase and the climb that follows it): ``yo``,
  ``start``, ``duration`` (s), and for each leg (``dive_``, ``climb_``) ``..._angle_deg``, the
  glide angle through the water on the leg's steady part (see :func:`leg_angle`; None: no
  steady part, or no truth), ``..._steady_s``, how long that part is, and, when a model is
  given (:func:`summarize`), ``..._model_deg``, the same measured on the model flown through
  the same actuator motion from the same start;
- ``aborts``: one ``{time, reason, cause}`` per abort event;
- ``driver_faults``: ``{status name: {level name: count}}`` of every WARN, ERROR or STALE
  /diagnostics status seen;
- ``energy`` (when a power model is given, :func:`summarize`; else None): J from the first
  phase that is not idle to the end, by the campaign engine's keys (``buoy_model.energy``):
  ``energy_J``, ``energy_pump_J``, ``energy_servo_J``, ``energy_hotel_J``, ``energy_<phase>_J``
  for each phase flown (``energy_park_J``, ``energy_glide_dive_J``, ...), ``cycles`` (Argo
  surfacings plus glide yos climbed), ``energy_per_cycle_J`` and ``endurance_cycles`` (the
  battery in such cycles; None without a cycle). Integrated from the actuators' recorded
  states: between two ``ballast/state`` samples of which one reports a flow, the pump moved
  the volume between them at its rate (the largest flow of the bag), what the ballast lost
  pushed out against the ``depth`` pressure above ATMOSPHERE; the servo moves while
  ``wing/state`` says ``moving`` and holds with ``torque_enabled``, each state held until
  the next.
"""
import math
import re

import numpy as np

from .decode import DecodeError, Decoders

MISSION_STATE = 'buoy_msgs/msg/MissionState'
MISSION_EVENT = 'buoy_msgs/msg/MissionEvent'
PLANT_STATE = 'buoy_msgs/msg/PlantState'
DEPTH = 'buoy_msgs/msg/Depth'
DIAGNOSTICS = 'diagnostic_msgs/msg/DiagnosticArray'
WING_STATE = 'buoy_msgs/msg/WingState'
BALLAST_STATE = 'buoy_msgs/msg/BallastState'
WING_AT_TARGET = math.radians(1.0)   # rad: the servo has arrived
PUMP_AT_TARGET = 1e-6      # m^3: the pump has arrived
STEADY_ACCELERATION = 2e-3  # m/s^2: at most this vertical acceleration through the water
ACCELERATION_SPAN = 2.0    # s, the acceleration is the heave's change over this span
STEADY_MINIMUM = 5.0       # s: a shorter steady part is no steady part
MODEL_STEP = 0.05          # s, the model's step when flown through a leg
LEVEL_NAMES = {1: 'WARN', 2: 'ERROR', 3: 'STALE'}
ATMOSPHERE = 101325.0     # Pa, the depth driver's atmospheric_pressure (gauge = p - this)
CONSTANT = re.compile(r'^\s*uint8\s+(PHASE|KIND)_([A-Z_]+)\s*=\s*(\d+)', re.MULTILINE)


def constants(definition: str, prefix: str) -> dict:
    """
    {value: lower-case name} of the ``uint8 PREFIX_NAME = value`` lines of a .msg text.

    Only the message's own text counts, not the definitions of its fields' types after it.
    """
    own = definition.split('\n' + '=' * 80)[0]
    return {int(value): name.lower().replace('_', ' ')
            for kind, name, value in CONSTANT.findall(own) if kind == prefix}


def steady_samples(times, heave, wing_arrived, pump_arrived):
    """
    Return which samples are steady flight: actuators at their targets, little acceleration.

    ``times`` (s) and ``heave`` (m/s, vertical speed through the water) are the truth's
    samples, ``wing_arrived``/``pump_arrived`` booleans at the same samples. The vertical
    acceleration is the heave's change across ACCELERATION_SPAN, centred on the sample.
    """
    times, heave = np.asarray(times, dtype=float), np.asarray(heave, dtype=float)
    half = ACCELERATION_SPAN / 2
    ahead = np.interp(times + half, times, heave)
    behind = np.interp(times - half, times, heave)
    span = np.minimum(times + half, times[-1]) - np.maximum(times - half, times[0])
    with np.errstate(divide='ignore', invalid='ignore'):
        acceleration = np.where(span > 0, (ahead - behind) / span, np.inf)
    return (np.asarray(wing_arrived) & np.asarray(pump_arrived)
            & (np.abs(acceleration) <= STEADY_ACCELERATION))


def leg_angle(times, forward, heave, steady):
    """
    Return (glide angle through the water in degrees below the horizontal, steady seconds).

    From the mean velocity through the water (``forward`` horizontal, ``heave`` down, m/s)
    over the ``steady`` samples; the angle is NaN when they last less than STEADY_MINIMUM.
    Dive and climb angles are both positive (the climb's is measured above the horizontal).
    """
    times = np.asarray(times, dtype=float)
    steady = np.asarray(steady, dtype=bool)
    if times.size < 2:
        return math.nan, 0.0
    step = np.median(np.diff(times))
    seconds = float(np.count_nonzero(steady) * step)
    if seconds < STEADY_MINIMUM:
        return math.nan, seconds
    along = abs(float(np.mean(np.asarray(forward)[steady])))
    down = abs(float(np.mean(np.asarray(heave)[steady])))
    return math.degrees(math.atan2(down, along)), seconds


class _Series:
    """The decoded messages the summary needs, in bag order."""

    def __init__(self, reader):
        topics, _, definitions = reader.topics()
        self.definitions = definitions
        self.by_type = {
            name: [n for n, info in topics.items() if info.type == name]
            for name in (MISSION_STATE, MISSION_EVENT, PLANT_STATE, DEPTH, DIAGNOSTICS,
                         WING_STATE, BALLAST_STATE)
        }
        wanted = {self._preferred(MISSION_STATE, 'mission/state'): MISSION_STATE,
                  self._preferred(WING_STATE, 'wing/state'): WING_STATE,
                  self._preferred(BALLAST_STATE, 'ballast/state'): BALLAST_STATE,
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


class _Truth:
    """The plant's truth as arrays, with whether the actuators had arrived at each sample."""

    def __init__(self, series):
        rows = [(series.seconds(t), m.x, m.z, m.theta, m.u, m.w, m.q, m.wing_angle,
                 m.ballast_volume) for t, m in series.get(PLANT_STATE)]
        data = np.array(rows, dtype=float).reshape(-1, 9)
        self.times = data[:, 0]
        self.states = data[:, 1:7]
        self.wing, self.ballast = data[:, 7], data[:, 8]
        self.wing_arrived = self._arrived(series, WING_STATE, 'angle', 'target', WING_AT_TARGET)
        self.pump_arrived = self._arrived(series, BALLAST_STATE, 'volume', 'target_volume',
                                          PUMP_AT_TARGET)

    def _arrived(self, series, type_name, value, target, tolerance):
        """At each truth sample, the actuator's last state was at its target (True: none)."""
        rows = [(series.seconds(t), abs(getattr(m, value) - getattr(m, target)) <= tolerance)
                for t, m in series.get(type_name)]
        if not rows:
            return np.ones(self.times.size, dtype=bool)
        times = np.array([r[0] for r in rows])
        arrived = np.array([r[1] for r in rows])
        index = np.searchsorted(times, self.times, side='right') - 1
        return np.where(index >= 0, arrived[np.maximum(index, 0)], False)

    def leg(self, begin, end, model=None):
        """(angle deg, steady s, model angle deg) of the leg flown in [begin, end) s."""
        chosen = (self.times >= begin) & (self.times < end)
        if np.count_nonzero(chosen) < 3:
            return math.nan, 0.0, math.nan
        times = self.times[chosen]
        forward, heave = through_water(self.states[chosen])
        steady = steady_samples(times, heave, self.wing_arrived[chosen],
                                self.pump_arrived[chosen])
        angle, seconds = leg_angle(times, forward, heave, steady)
        if model is None:
            return angle, seconds, math.nan
        grid = np.arange(times[0], times[-1] + 1e-9, MODEL_STEP)
        history = model(self.states[chosen][0], np.interp(grid, times, self.wing[chosen]),
                        np.interp(grid, times, self.ballast[chosen]), MODEL_STEP)
        flown = np.array([np.interp(times, grid, history[:, k]) for k in range(6)]).T
        model_forward, model_heave = through_water(flown)
        model_steady = steady_samples(times, model_heave, self.wing_arrived[chosen],
                                      self.pump_arrived[chosen])
        return angle, seconds, leg_angle(times, model_forward, model_heave, model_steady)[0]


def through_water(states):
    """Return (forward, heave) m/s through the water of states rows [X, Z, theta, u, w, q]."""
    theta, u, w = states[:, 2], states[:, 3], states[:, 4]
    return (u * np.cos(theta) - w * np.sin(theta), u * np.sin(theta) + w * np.cos(theta))


def _yos(series, entries, names, model):
    """One record per dive phase and the climb after it, with each leg's steady angle."""
    by_name = {name: value for value, name in names.items()}
    dive, climb = by_name.get('glide dive'), by_name.get('glide climb')
    truth = _Truth(series)
    end_time = series.seconds(series.end) if series.end is not None else 0.0
    spans = [(phase, start, entries[i + 1][1] if i + 1 < len(entries) else end_time)
             for i, (phase, start) in enumerate(entries)]
    yos = []
    for i, (phase, start, end) in enumerate(spans):
        if phase != dive:
            continue
        climb_span = next((s for s in spans[i + 1:] if s[0] in (climb, dive)), None)
        climb_span = climb_span if climb_span and climb_span[0] == climb else None
        record = {'yo': len(yos) + 1, 'start': round(start, 2)}
        legs = {'dive': (start, end), 'climb': climb_span[1:] if climb_span else None}
        for leg, span in legs.items():
            angle, seconds, flown = (truth.leg(*span, model) if span
                                     else (math.nan, 0.0, math.nan))
            record[f'{leg}_angle_deg'] = _number(angle)
            record[f'{leg}_steady_s'] = round(seconds, 1)
            if model is not None:
                record[f'{leg}_model_deg'] = _number(flown)
        finish = climb_span[2] if climb_span else end
        record['duration'] = round(finish - start, 2)
        yos.append(record)
    return yos


def _held(samples, times):
    """Values of ``samples`` [(time, value)] held from each sample to the next, at ``times``."""
    if not samples:
        return None
    at = np.array([time for time, _ in samples])
    index = np.searchsorted(at, times, side='right') - 1
    return [samples[i][1] if i >= 0 else samples[0][1] for i in index]


def _pump_rates(samples):
    """
    [(time, (running fraction, m^3/s pushed out))] from ballast samples (time, volume, flow).

    Between two samples of which one reports a flow the pump moved the volume between
    them, at the largest flow reported (the pump's rate); a flow-less pair is a pump at rest
    (the volume's noise is no water moved).
    """
    rate = max((abs(flow) for _, _, flow in samples), default=0.0)
    found = []
    for (t0, v0, f0), (t1, v1, f1) in zip(samples, samples[1:]):
        span = t1 - t0
        if span <= 0.0 or not (f0 or f1) or rate == 0.0:
            found.append((t0, (0.0, 0.0)))
            continue
        found.append((t0, (min(1.0, abs(v1 - v0) / rate / span), max(0.0, v0 - v1) / span)))
    if samples:
        found.append((samples[-1][0], (0.0, 0.0)))
    return found


def _energy(series, entries, names, power):
    """Return the energy measures of the mission's flight (see the module doc), or None."""
    if power is None or not entries:
        return None
    start, end = entries[0][1], series.seconds(series.end)
    wing = [(series.seconds(t), (m.moving, m.torque_enabled)) for t, m in series.get(WING_STATE)]
    flows = _pump_rates([(series.seconds(t), m.volume, m.flow_rate)
                         for t, m in series.get(BALLAST_STATE)])
    pressures = [(series.seconds(t), m.pressure) for t, m in series.get(DEPTH)]
    grid = sorted({start, end} | {t for samples in (wing, flows, pressures)
                                  for t, _ in samples if start < t < end}
                  | {t for _, t in entries})
    grid = np.array(grid)
    begins, durations = grid[:-1], np.diff(grid)
    labels = {value: name.replace(' ', '_') for value, name in names.items()}
    phase = _held([(t, labels.get(p, f'phase_{p}')) for p, t in entries], begins)
    servo = _held(wing, begins) or [(False, False)] * len(begins)
    pump = _held(flows, begins) or [(0.0, 0.0)] * len(begins)
    pressure = _held(pressures, begins) or [ATMOSPHERE] * len(begins)
    for k, duration in enumerate(durations):
        moving, torque = servo[k]
        running, out = pump[k]
        power.add(running * duration, out * duration,
                  max(0.0, pressure[k] - ATMOSPHERE), duration if moving else 0.0, torque,
                  duration, phase[k])
    sequence = [names.get(p) for p, _ in entries]
    cycles = sequence.count('surface') + sum(
        1 for a, b in zip(sequence, sequence[1:]) if a == 'glide climb' and b != 'abort')
    return {key: _number(value) for key, value in power.measures(cycles).items()}


def _number(value, digits=2):
    """Return a JSON-ready float (None for NaN)."""
    return None if value is None or math.isnan(value) else round(float(value), digits) + 0.0


def summarize(reader, model=None, power=None) -> dict:
    """
    Return the summary of the mission recorded in ``reader``'s bag (see the module doc).

    ``model(state, wing_angles, ballast_volumes, dt)`` -> state history (N, 6), e.g.
    buoy_model's ``Dynamics.integrate_inputs``: the model each glide leg is flown on too.
    ``power``: a fresh ``buoy_model.energy.PowerModel``, integrated over the flight.
    """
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
        'yos': _yos(series, entries, names, model),
        'aborts': aborts,
        'driver_faults': faults,
        'energy': _energy(series, entries, names, power),
    }


def format_summary(summary: dict) -> str:
    """
    Return the summary as a readable table.

    Per yo, one line per leg: the steady part's angle, the model flown the same way
    (``..._model_deg``) and the model's steady glide (``..._steady_model_deg``) when present.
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
        lines += ['', '  glide angles through the water on the steady part of each leg (deg '
                  'below/above the horizontal):',
                  f"  {'yo':>3} {'start s':>9} {'duration s':>11}  {'leg':<6}{'measured':>15} "
                  f"{'model flown':>12} {'steady s':>9} {'steady glide':>13}"]
        for yo in summary['yos']:
            for k, leg in enumerate(('dive', 'climb')):
                head = (f"  {yo['yo']:>3} {yo['start']:>9.1f} {yo['duration']:>11.1f}  " if k == 0
                        else ' ' * 28)
                angle = yo.get(f'{leg}_angle_deg')
                measured = _text(angle) if angle is not None else 'no steady part'
                model = _text(yo.get(f'{leg}_model_deg'))
                steady_glide = _text(yo.get(f'{leg}_steady_model_deg'))
                lines.append(f'{head}{leg:<6}{measured:>15} {model:>12} '
                             f"{yo.get(f'{leg}_steady_s', 0.0):>9.1f} {steady_glide:>13}")
    aborts = summary['aborts']
    lines += ['', '  aborts: ' + ('none' if not aborts else
                                  '; '.join(f"{a['time']:.1f} s {a['cause']}: {a['reason']}"
                                            for a in aborts))]
    faults = summary['driver_faults']
    lines.append('  driver faults seen: ' + ('none' if not faults else ', '.join(
        f"{name} ({', '.join(f'{level} x{count}' for level, count in sorted(tally.items()))})"
        for name, tally in sorted(faults.items()))))
    energy = summary.get('energy')
    if energy:
        lines.append(f"  energy               {energy['energy_J']:.0f} J (pump "
                     f"{energy['energy_pump_J']:.0f}, servo {energy['energy_servo_J']:.0f}, "
                     f"hotel {energy['energy_hotel_J']:.0f}), {energy['cycles']:.0f} cycles, "
                     f"{_text(energy['energy_per_cycle_J'], 'J')} per cycle")
    return '\n'.join(lines)


def _text(value, unit=''):
    return '-' if value is None else f'{value:.2f}{" " + unit if unit else ""}'
