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
fault's default) or ``kill``: the node of the graph whose process gets SIGKILL. ``expect``
gives the abort ``cause`` (a safety supervisor cause), ``latch_within`` (s from the strike
to the latch, default 30), ``surface_within`` (s from the latch until the buoy is shallower
than ``surface_depth`` m, defaults 300 and 0.4). The bag must also be intact: readable, with
the abort event and that cause in the scenario's time range.

:func:`load_scenario` reports every problem at once, each naming the file, the line and the
key (a :class:`ScenarioError`), as mission files do; :func:`judge` turns an
:class:`Observation` into a verdict; :func:`bag_aborts` reads the aborts of a bag.
"""
from dataclasses import dataclass, field
import math
import pathlib

from buoy_control.mission import load_mission, MissionError, Problem
from buoy_control.phases import Phase
from buoy_control.safety import CAUSES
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
    '': ('name', 'description', 'mission', 'strike', 'fault', 'expect'),
    'strike': ('after', 'phase', 'depth', 'timeout'),
    'fault': ('device', 'fault', 'duration', 'value', 'kill'),
    'expect': ('cause', 'latch_within', 'surface_within', 'surface_depth'),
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
}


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
    """The outcome: the abort's cause, and the times (s of simulation time) it may take."""

    cause: str
    latch_within: float = 30.0
    surface_within: float = 300.0
    surface_depth: float = 0.4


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


class _Reader:
    """Collects the problems of one file while reading its composed YAML nodes."""

    def __init__(self, loader):
        self.loader = loader
        self.problems = []

    def problem(self, node, key, message):
        self.problems.append(Problem(node.start_mark.line + 1, key, message))

    def mapping(self, node, key):
        """{name: (key node, value node)} of a mapping with only KEYS[key]; None if not one."""
        if not isinstance(node, yaml.MappingNode):
            self.problem(node, key, 'must be a mapping')
            return None
        items = {}
        for key_node, value_node in node.value:
            name = key_node.value
            dotted = f'{key}.{name}' if key else name
            if name not in KEYS[key]:
                self.problem(key_node, dotted, f'unknown key (allowed: {", ".join(KEYS[key])})')
            elif name in items:
                self.problem(key_node, dotted, 'duplicate key')
            else:
                items[name] = (key_node, value_node)
        return items

    def text(self, items, key, dotted, choices=None):
        if key not in items:
            return None
        node = items[key][1]
        value = self.loader.construct_object(node, deep=True)
        if not isinstance(value, str) or not value.strip():
            self.problem(node, dotted, f'must be a non-empty string, got {value!r}')
            return None
        if choices is not None and value not in choices:
            self.problem(node, dotted, f"'{value}' is not one of: {', '.join(choices)}")
            return None
        return value

    def number(self, items, key, dotted):
        low, high, default, unit = NUMBERS[dotted]
        if key not in items:
            return default
        node = items[key][1]
        value = self.loader.construct_object(node, deep=True)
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
    try:
        loader = yaml.SafeLoader(text)
        try:
            return loader, loader.get_single_node()
        finally:
            loader.dispose()
    except yaml.MarkedYAMLError as error:
        mark = error.problem_mark or error.context_mark
        raise ScenarioError(source, [Problem(mark.line + 1 if mark else 1, '',
                                             f'not valid YAML: {error.problem or error}')])
    except yaml.YAMLError as error:
        raise ScenarioError(source, [Problem(1, '', f'not valid YAML: {error}')])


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
    items = reader.mapping(root, '')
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
    sections = {key: reader.mapping(items[key][1], key) if key in items else None
                for key in ('strike', 'fault', 'expect')}
    strike = _strike(reader, sections['strike'], items)
    fault = _fault(reader, sections['fault'], items, killable)
    expect = _expect(reader, sections['expect'], items)
    if reader.problems:
        raise ScenarioError(source, reader.problems)
    return Scenario(name, description, mission_yaml, mission_name, strike, fault, expect, source)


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
    if 'cause' not in items:
        reader.problem(parent['expect'][1], 'expect.cause', 'missing (required)')
    cause = reader.text(items, 'cause', 'expect.cause', list(CAUSES))
    return Expect(cause or '', reader.number(items, 'latch_within', 'expect.latch_within'),
                  reader.number(items, 'surface_within', 'expect.surface_within'),
                  reader.number(items, 'surface_depth', 'expect.surface_depth'))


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
    ``surface_after``: latch to the buoy shallower than the expected surface depth;
    ``bag_causes``: causes of the abort events of the bag in the scenario's time range
    (None: not read yet); ``bag_error``: why the bag could not be read; ``wall_time``: wall
    s the scenario took, its clean-up included.
    """

    early_cause: str = None
    struck: bool = False
    cause: str = None
    latch_after: float = None
    surface_after: float = None
    bag_causes: list = None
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
    expect, failures = scenario.expect, []
    if seen.early_cause is not None:
        failures.append(f'aborted ({seen.early_cause}) before the fault struck')
    elif not seen.struck:
        failures.append(f'the strike conditions ({scenario.strike.describe()}) never came '
                        f'within {scenario.strike.timeout:g} s')
    elif seen.cause is None:
        failures.append(f'no abort latched within {expect.latch_within:g} s of the fault')
    else:
        if seen.cause != expect.cause:
            failures.append(f'latched {seen.cause}, expected {expect.cause}')
        if seen.latch_after is None or seen.latch_after > expect.latch_within:
            failures.append(f'latched after {seen.latch_after:.1f} s > {expect.latch_within:g} s')
        if seen.surface_after is None:
            failures.append(f'not at the surface (< {expect.surface_depth:g} m) within '
                            f'{expect.surface_within:g} s of the latch')
        elif seen.surface_after > expect.surface_within:
            failures.append(f'surfaced after {seen.surface_after:.1f} s > '
                            f'{expect.surface_within:g} s')
    if seen.bag_error:
        failures.append(f'bag: {seen.bag_error}')
    elif seen.bag_causes is None:
        failures.append('bag: not read')
    elif expect.cause not in seen.bag_causes:
        failures.append(f'bag: no abort with cause {expect.cause} in its time range '
                        f'(aborts: {", ".join(seen.bag_causes) or "none"})')
    return Verdict(not failures, tuple(failures))


def bag_aborts(path):
    """
    Return the aborts the safety supervisor recorded in a bag: [(time s, cause)], in order.

    Times are the bag's log times (simulation time in simulation). BagError if the bag
    cannot be read or has problems (a damaged file, a message that does not decode).
    """
    reader = BagReader(path)
    topics, _, definitions = reader.topics()
    if SAFETY_EVENTS not in topics:
        raise BagError(f'{path}: no {SAFETY_EVENTS} topic')
    kinds = {name: value for value, name in constants(
        definitions.get(topics[SAFETY_EVENTS].type, ''), 'KIND').items()}
    decoders, aborts = Decoders(definitions), []
    try:
        for message in reader.messages(topics={SAFETY_EVENTS}):
            event = decoders.decode(message.type, message.data)
            if event.kind == kinds.get('abort'):
                aborts.append((message.log_time * 1e-9, event.cause))
    except DecodeError as error:
        raise BagError(f'{path}: {error}') from error
    if reader.problems:
        raise BagError(f'{path}: ' + '; '.join(reader.problems))
    return aborts


def format_table(rows):
    """
    Return the pass/fail table of rows of (Scenario, Observation, Verdict), one line each.

    Columns: name, cause expected / seen, time to latch, time to surface (s of simulation
    time), whether the bag holds the abort, wall s, PASS or FAIL; the failures below it.
    """
    def seconds(value):
        return '-' if value is None else f'{value:.1f}'

    header = ('scenario', 'expected', 'seen', 'latch s', 'surface s', 'bag', 'wall s', 'result')
    lines = [[s.name, s.expect.cause, o.early_cause or o.cause or '-', seconds(o.latch_after),
              seconds(o.surface_after),
              'ok' if o.bag_causes is not None and s.expect.cause in o.bag_causes else 'NO',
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
