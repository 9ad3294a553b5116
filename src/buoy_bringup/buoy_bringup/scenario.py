"""
Fault scenarios: load and validate scenario files, judge a run from what was seen (no ROS).

A scenario file (YAML, units SI: seconds of simulation time, metres) names a mission, a
fault, when it strikes and what must follow::

    name: leak                      # default: the file's stem
    description: the hull floods mid-hold
    mission: tank_hold.yaml         # a shipped mission, a path beside the file, or inline
    strike: {phase: hold, depth: 1.5}   # every condition given must hold
    fault: {device: hull, fault: leak, duration: 4.0}   # or {kill: mission}
    expect: {cause: leak, latch_within: 30, surface_within: 300}

``strike`` takes ``after`` (s since the mission started), ``phase`` (a mission phase, entered)
and ``depth`` (m, the buoy at or below it), at least one, all of which must hold, and
``timeout`` (s, default 600) for them to come. ``fault`` is an ``inject_fault`` request of
the plant (``device``, ``fault``, ``duration`` s, 0 = until cleared, ``value``, 0 = the
fault's default) or ``kill``: the node of the graph whose process gets SIGKILL.

``expect`` names one outcome:

- ``cause``: an abort latched with this safety supervisor cause within ``latch_within`` s
  of the strike (default 30), the buoy shallower than ``surface_depth`` m (default 0.4)
  within ``surface_within`` s of the latch (default 300); the bag holds the abort event
  with that cause in the scenario's time range;
- ``complete: true``: the mission completed within ``complete_within`` s of the strike
  (default 600), nothing latched, and the bag holds the mission's completion and no abort;
- ``deadman: true`` alone: the actuator drivers' dead-man tripped (seen on /diagnostics and
  in the bag) and the buoy surfaced within ``surface_within`` s of the strike, with no
  supervisor to latch. With ``cause`` or ``complete``, ``deadman: true`` adds the trip to
  that outcome's conditions.

``graph_overrides: {respawn: {NODE: false}}`` flies the scenario on a sim graph of its own
whose nodes named there respawn (or not) as given, instead of the graph file's setting.

:func:`load_scenario` reports every problem at once, each naming the file, the line and the
key (a :class:`ScenarioError`), as mission files do; :func:`judge` turns an
:class:`Observation` into a verdict; :func:`read_outcomes` reads what a bag shows of the
outcomes (aborts, completions, dead-man trips).
"""
from dataclasses import dataclass, field
import math
import pathlib

from buoy_control.mission import load_mission, MissionError
from buoy_control.phases import Phase
from buoy_control.safety import CAUSES
from buoy_control.yaml_reader import compose, Problem, YamlReader
from buoy_log.decode import DecodeError, Decoders
from buoy_log.reader import BagError, BagReader
from buoy_log.summary import constants
from buoy_sim.emulators.ballast_emulator import BallastEmulator
from buoy_sim.emulators.dynamixel_emulator import DynamixelEmulator
from buoy_sim.emulators.faults import FAULT_CLEAR, LINE_FAULTS
from buoy_sim.emulators.hull_emulator import HullEmulator
from buoy_sim.emulators.keller_emulator import KellerEmulator
from buoy_sim.emulators.vn100_emulator import Vn100Emulator
from buoy_sim.plant_source import PLANT_DEVICE, PLANT_FAULTS
import yaml

DEVICE_FAULTS = {emulator.device: LINE_FAULTS | emulator.device_faults for emulator in (
    KellerEmulator, Vn100Emulator, HullEmulator, DynamixelEmulator, BallastEmulator)}
DEVICE_FAULTS[PLANT_DEVICE] = PLANT_FAULTS
PHASES = {phase.name.lower(): phase for phase in Phase
          if phase not in (Phase.IDLE, Phase.COMPLETE, Phase.ABORT)}
SAFETY_EVENTS = '/safety/events'
KEYS = {
    '': ('name', 'description', 'mission', 'strike', 'fault', 'expect', 'graph_overrides'),
    'strike': ('after', 'phase', 'depth', 'timeout'),
    'fault': ('device', 'fault', 'duration', 'value', 'kill'),
    'expect': ('cause', 'complete', 'deadman', 'latch_within', 'surface_within',
               'surface_depth', 'complete_within'),
    'graph_overrides': ('respawn',),
}
REQUIRED = ('mission', 'strike', 'fault', 'expect')
NUMBERS = {  # key: (low, high, default, unit)
    'strike.after': (0.0, 1e6, None, 's'),
    'strike.depth': (0.0, 12000.0, None, 'm'),
    'strike.timeout': (1.0, 1e6, 600.0, 's'),
    'fault.duration': (0.0, 1e6, 0.0, 's'),
    'fault.value': (0.0, 1e6, 0.0, ''),
    'expect.latch_within': (0.1, 1e5, 30.0, 's'),
    'expect.surface_within': (1.0, 1e6, 300.0, 's'),
    'expect.surface_depth': (0.0, 10.0, 0.4, 'm'),
    'expect.complete_within': (1.0, 1e6, 600.0, 's'),
}
ACTUATOR_DRIVERS = ('wing_driver', 'ballast_driver')   # the drivers with a dead-man
MISSION_EVENTS = '/mission/events'
DIAGNOSTICS = '/diagnostics'


class ScenarioError(ValueError):
    """A scenario file that cannot be run; ``problems`` lists every reason."""

    def __init__(self, source, problems):
        self.source = source
        self.problems = sorted(problems, key=lambda p: (p.line, p.key))
        super().__init__('\n'.join(f'{source}:{p.line}: {p.key or "(file)"}: {p.message}'
                                   for p in self.problems))


@dataclass(frozen=True)
class Strike:
    """When the fault strikes: every condition given (None: not a condition) holds."""

    after: float = None      # s of simulation time since the mission started
    phase: Phase = None      # the mission is in this phase
    depth: float = None      # m, the buoy (plant truth) at or below it
    timeout: float = 600.0   # s of simulation time for the conditions to come

    def holds(self, elapsed, phase, depth):
        """Whether they hold ``elapsed`` s into the mission, in ``phase``, at ``depth`` m."""
        return ((self.after is None or elapsed >= self.after)
                and (self.phase is None or phase == self.phase)
                and (self.depth is None or (depth is not None and depth >= self.depth)))

    def describe(self):
        """Say the conditions in words."""
        parts = ([f'{self.after:g} s in'] if self.after is not None else []) + (
            [f'in {self.phase.name.lower()}'] if self.phase is not None else []) + (
            [f'at {self.depth:g} m'] if self.depth is not None else [])
        return ', '.join(parts)


@dataclass(frozen=True)
class Fault:
    """An inject_fault request (device, fault, duration s, value) or a node to SIGKILL."""

    device: str = ''
    fault: str = ''
    duration: float = 0.0
    value: float = 0.0
    kill: str = ''

    def describe(self):
        """Say the fault in words."""
        if self.kill:
            return f'SIGKILL {self.kill}'
        lasting = f' {self.duration:g} s' if self.duration else ''
        return f'{self.device} {self.fault}{lasting}'


@dataclass(frozen=True)
class Expect:
    """
    The outcome and the times (s of simulation time) it may take.

    ``cause``: the abort's cause ('' if none is expected); ``complete``: the mission
    completes; ``deadman``: the drivers' dead-man trips (alone: the buoy surfaces anyway).
    """

    cause: str
    latch_within: float = 30.0
    surface_within: float = 300.0
    surface_depth: float = 0.4
    complete: bool = False
    deadman: bool = False
    complete_within: float = 600.0

    def describe(self):
        """Say the outcome in words (the table's 'expected' column)."""
        outcome = self.cause or ('complete' if self.complete else 'surfaced')
        return outcome + (' +deadman' if self.deadman else '')


@dataclass(frozen=True)
class Scenario:
    """A validated scenario; ``mission_yaml`` is the mission's text, as mission/start takes it."""

    name: str
    description: str
    mission_yaml: str
    mission_name: str
    strike: Strike
    fault: Fault
    expect: Expect
    source: str = '<scenario>'
    respawn: tuple = ()     # ((node, respawns), ...) of graph_overrides, sorted; () = none

    @property
    def own_graph(self):
        """Whether the scenario needs a graph of its own (it overrides the graph file)."""
        return bool(self.respawn)


class _Reader(YamlReader):
    """The problem-collecting YAML reader with the scenario's keys and values."""

    def section(self, node, key):
        """{name: (key node, value node)} of a mapping with only KEYS[key]; None if not one."""
        return self.mapping(node, key, KEYS[key])

    def text(self, items, key, dotted, choices=None):
        if key not in items:
            return None
        node = items[key][1]
        value = self.value(node)
        if not isinstance(value, str) or not value.strip():
            self.problem(node, dotted, f'must be a non-empty string, got {value!r}')
            return None
        if choices is not None and value not in choices:
            self.problem(node, dotted, f"'{value}' is not one of: {', '.join(choices)}")
            return None
        return value

    def flag(self, items, key, dotted):
        """Return a boolean key's value (False if absent or not a boolean)."""
        if key not in items:
            return False
        node = items[key][1]
        value = self.value(node)
        if not isinstance(value, bool):
            self.problem(node, dotted, f'must be true or false, got {value!r}')
            return False
        return value

    def number(self, items, key, dotted):
        low, high, default, unit = NUMBERS[dotted]
        if key not in items:
            return default
        node = items[key][1]
        value = self.value(node)
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(
                value):
            self.problem(node, dotted, f'must be a number ({unit or "no unit"}), got {value!r}')
            return default
        if not low <= value <= high:
            self.problem(node, dotted, f'{value:g} {unit} is outside {low:g}..{high:g} {unit}'
                         .replace('  ', ' '))
            return default
        return float(value)


def _compose(text, source):
    loader, root, problems = compose(text)
    if problems:
        raise ScenarioError(source, problems)
    return loader, root


def _mission(reader, items, text, source, mission_dirs, physics):
    """
    Return (mission text, mission name) of the ``mission`` key, or (None, None).

    An inline mission keeps its place: its text is the scenario's own, blank before it and
    indented as there, so its problems name the scenario file's lines (``mission.KEY``).
    """
    node = items['mission'][1]
    if isinstance(node, yaml.MappingNode):
        start, end = node.start_mark, node.end_mark
        mission_text = '\n' * start.line + ' ' * start.column + text[start.index:end.index]
        where = source
    else:
        name = reader.text(items, 'mission', 'mission')
        if name is None:
            return None, None
        bases = [pathlib.Path(source).parent] + [pathlib.Path(d) for d in mission_dirs]
        found = next((base / name for base in bases if (base / name).is_file()), None)
        if found is None:
            reader.problem(node, 'mission', f"no mission file '{name}' beside the scenario or "
                           f"in {', '.join(str(d) for d in mission_dirs) or 'no mission dir'}")
            return None, None
        mission_text, where = found.read_text(encoding='utf-8'), str(found)
    try:
        mission = load_mission(mission_text, where, physics)
    except MissionError as error:
        for problem in error.problems:
            if where == source:
                reader.problems.append(Problem(problem.line, f'mission.{problem.key}'.rstrip('.'),
                                               problem.message))
            else:
                reader.problem(node, 'mission', f'{where}:{problem.line}: '
                               f'{problem.key or "(file)"}: {problem.message}')
        return None, None
    return mission_text, mission.name


def load_scenario(text, source='<scenario>', mission_dirs=(), killable=None, physics=None):
    """
    Validate scenario YAML; returns a Scenario or raises ScenarioError (every problem).

    ``mission_dirs``: where mission file names are looked for after the scenario's own
    directory; ``killable``: the node names a ``kill`` may name (None: any); ``physics`` (a
    buoy_control.plan.Physics) checks the mission's timeouts against the dynamics model.
    """
    loader, root = _compose(text, source)
    if root is None:
        raise ScenarioError(source, [Problem(1, '', 'empty file: a scenario needs '
                                     + ', '.join(REQUIRED))])
    reader = _Reader(loader)
    items = reader.section(root, '')
    if items is None:
        raise ScenarioError(source, reader.problems)
    for key in REQUIRED:
        if key not in items:
            reader.problem(root, key, 'missing (required)')
    name = reader.text(items, 'name', 'name') or pathlib.Path(source).stem
    description = reader.text(items, 'description', 'description') or ''
    mission_yaml = mission_name = None
    if 'mission' in items:
        mission_yaml, mission_name = _mission(reader, items, text, source, mission_dirs,
                                              physics)
    sections = {key: reader.section(items[key][1], key) if key in items else None
                for key in ('strike', 'fault', 'expect')}
    strike = _strike(reader, sections['strike'], items)
    fault = _fault(reader, sections['fault'], items, killable)
    expect = _expect(reader, sections['expect'], items)
    respawn = _graph_overrides(reader, items, killable)
    if reader.problems:
        raise ScenarioError(source, reader.problems)
    return Scenario(name, description, mission_yaml, mission_name, strike, fault, expect, source,
                    respawn)


def _strike(reader, items, parent):
    if items is None:
        return None
    phase = reader.text(items, 'phase', 'strike.phase', list(PHASES))
    strike = Strike(reader.number(items, 'after', 'strike.after'),
                    PHASES[phase] if phase else None,
                    reader.number(items, 'depth', 'strike.depth'),
                    reader.number(items, 'timeout', 'strike.timeout'))
    if not any(k in items for k in ('after', 'phase', 'depth')):
        reader.problem(parent['strike'][1], 'strike', 'needs at least one of after, phase, depth')
    return strike


def _fault(reader, items, parent, killable):
    if items is None:
        return None
    if 'kill' in items:
        others = sorted(set(items) - {'kill'})
        if others:
            reader.problem(items['kill'][0], 'fault.kill',
                           f'a kill takes no {", ".join(others)}')
        node = reader.text(items, 'kill', 'fault.kill',
                           sorted(killable) if killable is not None else None)
        return Fault(kill=node or '')
    node = parent['fault'][1]
    for key in ('device', 'fault'):
        if key not in items:
            reader.problem(node, f'fault.{key}', 'missing (required, or give kill: NODE)')
    device = reader.text(items, 'device', 'fault.device', sorted(DEVICE_FAULTS))
    name = None
    if device is not None:
        name = reader.text(items, 'fault', 'fault.fault',
                           sorted(DEVICE_FAULTS[device] - {FAULT_CLEAR}))
    return Fault(device or '', name or '', reader.number(items, 'duration', 'fault.duration'),
                 reader.number(items, 'value', 'fault.value'))


def _expect(reader, items, parent):
    if items is None:
        return None
    flags = {key: reader.flag(items, key, f'expect.{key}') for key in ('complete', 'deadman')}
    if 'cause' not in items and not flags['complete'] and not flags['deadman']:
        reader.problem(parent['expect'][1], 'expect.cause',
                       'missing (required, or give complete: true or deadman: true)')
    if 'cause' in items and flags['complete']:
        reader.problem(items['complete'][0], 'expect.complete',
                       'a mission that completes latches no cause: give one of cause, complete')
    cause = reader.text(items, 'cause', 'expect.cause', list(CAUSES))
    return Expect(cause or '', reader.number(items, 'latch_within', 'expect.latch_within'),
                  reader.number(items, 'surface_within', 'expect.surface_within'),
                  reader.number(items, 'surface_depth', 'expect.surface_depth'),
                  flags['complete'], flags['deadman'],
                  reader.number(items, 'complete_within', 'expect.complete_within'))


def _graph_overrides(reader, items, killable):
    """Return graph_overrides' respawn pairs, sorted: ((node, respawns), ...)."""
    if 'graph_overrides' not in items:
        return ()
    overrides = reader.section(items['graph_overrides'][1], 'graph_overrides')
    if overrides is None:
        return ()
    if 'respawn' not in overrides:
        reader.problem(items['graph_overrides'][1], 'graph_overrides.respawn',
                       'missing (required: {NODE: true or false, ...})')
        return ()
    node = overrides['respawn'][1]
    if not isinstance(node, yaml.MappingNode) or not node.value:
        reader.problem(node, 'graph_overrides.respawn',
                       'must be a non-empty mapping of node names to true or false')
        return ()
    respawn = {}
    for key_node, value_node in node.value:
        dotted = f'graph_overrides.respawn.{key_node.value}'
        if killable is not None and key_node.value not in killable:
            reader.problem(key_node, dotted, f"no node '{key_node.value}' that may respawn "
                           f"(there are: {', '.join(sorted(killable))})")
            continue
        value = reader.value(value_node)
        if not isinstance(value, bool):
            reader.problem(value_node, dotted, f'must be true or false, got {value!r}')
            continue
        respawn[key_node.value] = value
    return tuple(sorted(respawn.items()))


def load_scenario_file(path, **kwargs):
    """Read and validate a scenario file (see :func:`load_scenario`)."""
    try:
        text = pathlib.Path(path).read_text(encoding='utf-8')
    except OSError as error:
        raise ScenarioError(str(path), [Problem(1, '', f'cannot read: {error.strerror}')])
    except UnicodeDecodeError as error:
        raise ScenarioError(str(path), [Problem(1, '', f'not UTF-8 text: {error.reason}')])
    return load_scenario(text, str(path), **kwargs)


def load_scenarios(directory, names=(), **kwargs):
    """
    Load the ``*.yaml`` scenarios of ``directory`` (all, or those ``names``), sorted by name.

    ScenarioError with every problem of every file; ValueError naming an unknown name or a
    name two files share.
    """
    scenarios, problems = [], []
    for path in sorted(pathlib.Path(directory).glob('*.yaml')):
        try:
            scenarios.append(load_scenario_file(path, **kwargs))
        except ScenarioError as error:
            problems.append(str(error))
    if problems:
        raise ValueError('\n'.join(problems))
    by_name = {}
    for scenario in scenarios:
        if scenario.name in by_name:
            raise ValueError(f"scenario name '{scenario.name}' in both "
                             f'{by_name[scenario.name].source} and {scenario.source}')
        by_name[scenario.name] = scenario
    unknown = [name for name in names if name not in by_name]
    if unknown:
        raise ValueError(f"no scenario {', '.join(repr(n) for n in unknown)} in {directory} "
                         f"(there are: {', '.join(sorted(by_name))})")
    return [by_name[name] for name in names] if names else sorted(
        scenarios, key=lambda s: s.name)


@dataclass
class Observation:
    """
    What the runner saw of one scenario; times in s of simulation time (None: never).

    ``early_cause``: an abort that latched before the fault struck; ``struck``: the strike
    conditions came and the fault was injected; ``latch_after``: strike to latch;
    ``surface_after``: latch (strike, for the ``deadman`` outcome alone) to the buoy
    shallower than the expected surface depth; ``completed_after``: strike to the mission's
    COMPLETE; ``deadman_after``: strike to the first dead-man trip an actuator driver
    reported on /diagnostics; ``bag_causes``: causes of the abort events of the bag in the
    scenario's time range (None: not read yet); ``bag_completed``: the bag holds a mission
    complete event there; ``bag_deadman``: the drivers whose dead-man trips the bag shows
    there; ``bag_error``: why the bag could not be read; ``wall_time``: wall s the scenario
    took, its clean-up included.
    """

    early_cause: str = None
    struck: bool = False
    cause: str = None
    latch_after: float = None
    surface_after: float = None
    completed_after: float = None
    deadman_after: float = None
    bag_causes: list = None
    bag_completed: bool = False
    bag_deadman: list = field(default_factory=list)
    bag_error: str = ''
    wall_time: float = None
    notes: list = field(default_factory=list)


@dataclass(frozen=True)
class Verdict:
    """Pass or fail, and every reason for a failure."""

    passed: bool
    failures: tuple


def judge(scenario, seen):
    """Return the Verdict of ``scenario`` from an Observation ``seen``."""
    expect = scenario.expect
    if seen.early_cause is not None:
        failures = [f'aborted ({seen.early_cause}) before the fault struck']
    elif not seen.struck:
        failures = [f'the strike conditions ({scenario.strike.describe()}) never came '
                    f'within {scenario.strike.timeout:g} s']
    elif expect.cause:
        failures = _judge_latch(expect, seen)
    elif expect.complete:
        failures = _judge_complete(expect, seen)
    else:
        failures = _surfaced(expect, seen, 'the fault')
    if expect.deadman and seen.struck and seen.deadman_after is None:
        failures.append(f'no dead-man trip of {" or ".join(ACTUATOR_DRIVERS)} after the fault')
    failures += _judge_bag(expect, seen)
    return Verdict(not failures, tuple(failures))


def _surfaced(expect, seen, since):
    if seen.surface_after is None:
        return [f'not at the surface (< {expect.surface_depth:g} m) within '
                f'{expect.surface_within:g} s of {since}']
    if seen.surface_after > expect.surface_within:
        return [f'surfaced after {seen.surface_after:.1f} s > {expect.surface_within:g} s']
    return []


def _judge_latch(expect, seen):
    if seen.cause is None:
        return [f'no abort latched within {expect.latch_within:g} s of the fault']
    failures = []
    if seen.cause != expect.cause:
        failures.append(f'latched {seen.cause}, expected {expect.cause}')
    if seen.latch_after is None or seen.latch_after > expect.latch_within:
        failures.append(f'latched after {seen.latch_after:.1f} s > {expect.latch_within:g} s')
    return failures + _surfaced(expect, seen, 'the latch')


def _judge_complete(expect, seen):
    if seen.cause is not None:
        return [f'latched {seen.cause}, expected the mission to complete']
    if seen.completed_after is None:
        return [f'the mission did not complete within {expect.complete_within:g} s of the fault']
    if seen.completed_after > expect.complete_within:
        return [f'completed after {seen.completed_after:.1f} s > {expect.complete_within:g} s']
    return []


def _judge_bag(expect, seen):
    if seen.bag_error:
        return [f'bag: {seen.bag_error}']
    if seen.bag_causes is None:
        return ['bag: not read']
    failures = []
    if expect.cause and expect.cause not in seen.bag_causes:
        failures.append(f'bag: no abort with cause {expect.cause} in its time range '
                        f'(aborts: {", ".join(seen.bag_causes) or "none"})')
    if expect.complete and (seen.bag_causes or not seen.bag_completed):
        failures.append('bag: ' + (f'aborts ({", ".join(seen.bag_causes)})' if seen.bag_causes
                                   else 'no mission complete event') + ' in its time range')
    if expect.deadman and not seen.bag_deadman:
        failures.append('bag: no dead-man trip in its time range')
    return failures


def bag_matches(expect, seen):
    """Whether the bag shows the expected outcome (the table's 'bag' column)."""
    return seen.bag_causes is not None and not _judge_bag(expect, seen)


@dataclass(frozen=True)
class BagOutcomes:
    """
    What a bag shows of faults and their outcomes; times in s of the bag's log time.

    ``aborts``: [(t, cause)] of the supervisor's abort events; ``completions``: [t] of the
    mission's complete events; ``mission_events``: how many mission events there are;
    ``deadman_trips``: [(t, driver)] whenever an actuator driver's ``deadman_trips`` count
    (its /diagnostics) went up.
    """

    aborts: list
    completions: list
    mission_events: int
    deadman_trips: list


def read_outcomes(path):
    """
    Read a bag's BagOutcomes. Times are the bag's log times (simulation time in simulation).

    BagError if the bag cannot be read or has problems (a damaged file, a message that does
    not decode), or lacks the safety or mission events topic.
    """
    reader = BagReader(path)
    topics, _, definitions = reader.topics()
    for topic in (SAFETY_EVENTS, MISSION_EVENTS):
        if topic not in topics:
            raise BagError(f'{path}: no {topic} topic')
    kinds = {name: value for value, name in constants(
        definitions.get(topics[SAFETY_EVENTS].type, ''), 'KIND').items()}
    decoders, aborts, completions, events, trips, last_trips = (
        Decoders(definitions), [], [], 0, [], {})
    wanted = {SAFETY_EVENTS, MISSION_EVENTS} | ({DIAGNOSTICS} & set(topics))
    try:
        for message in reader.messages(topics=wanted):
            decoded = decoders.decode(message.type, message.data)
            t = message.log_time * 1e-9
            if message.topic == SAFETY_EVENTS and decoded.kind == kinds.get('abort'):
                aborts.append((t, decoded.cause))
            elif message.topic == MISSION_EVENTS:
                events += 1
                if decoded.kind == kinds.get('mission complete'):
                    completions.append(t)
            elif message.topic == DIAGNOSTICS:
                trips += _new_trips(decoded, t, last_trips)
    except DecodeError as error:
        raise BagError(f'{path}: {error}') from error
    if reader.problems:
        raise BagError(f'{path}: ' + '; '.join(reader.problems))
    return BagOutcomes(aborts, completions, events, trips)


def _new_trips(array, t, last_trips):
    """[(t, driver)] for each actuator driver whose deadman_trips count went up."""
    found = []
    for status in array.status:
        driver = status.name.split(':')[0]
        if driver not in ACTUATOR_DRIVERS:
            continue
        count = next((v.value for v in status.values if v.key == 'deadman_trips'), None)
        if count is None or not count.isdigit():
            continue
        if int(count) > last_trips.get(driver, 0):
            found.append((t, driver))
        last_trips[driver] = int(count)
    return found


def _seen(seen):
    """Return the table's 'seen' column: the cause latched, complete or surfaced; a trip."""
    outcome = seen.early_cause or seen.cause or (
        'complete' if seen.completed_after is not None else
        'surfaced' if seen.surface_after is not None else '-')
    return outcome + (' +deadman' if seen.deadman_after is not None else '')


def format_table(rows):
    """
    Return the pass/fail table of rows of (Scenario, Observation, Verdict), one line each.

    Columns: name, outcome expected / seen (a cause, complete or surfaced; +deadman for a
    dead-man trip), time to latch, time to surface (s of simulation time), whether the bag
    shows the expected outcome, wall s, PASS or FAIL; the failures below it.
    """
    def seconds(value):
        return '-' if value is None else f'{value:.1f}'

    header = ('scenario', 'expected', 'seen', 'latch s', 'surface s', 'bag', 'wall s', 'result')
    lines = [[s.name, s.expect.describe(), _seen(o), seconds(o.latch_after),
              seconds(o.surface_after), 'ok' if bag_matches(s.expect, o) else 'NO',
              '-' if o.wall_time is None else f'{o.wall_time:.0f}',
              'PASS' if v.passed else 'FAIL'] for s, o, v in rows]
    widths = [max(len(str(c)) for c in column) for column in zip(header, *lines)]
    text = ['  '.join(f'{c:<{w}}' for c, w in zip(line, widths)).rstrip()
            for line in [header] + lines]
    text.insert(1, '  '.join('-' * w for w in widths))
    for s, o, v in rows:
        text += [f'{s.name}: {failure}' for failure in v.failures]
        text += [f'{s.name}: note: {note}' for note in o.notes]
    passed = sum(v.passed for _, _, v in rows)
    text.append(f'{passed} of {len(rows)} scenarios passed')
    return '\n'.join(text)
