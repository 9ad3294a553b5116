"""
Campaign files: read, validate and expand into runs (no ROS imports).

A campaign file (YAML) names the missions, the factors to vary and how (a grid of levels or
random draws), the number of runs and the measures to report; the package README lists every
key. It is read with the mission files' machinery (:mod:`buoy_control.mission`), so every
problem is reported at once, each naming the file, the line and the key, in a
:class:`CampaignError`.

Expansion is deterministic: the grid points are taken in the file's order, ``runs`` runs each;
run N's seed and its random draws depend only on the campaign's ``seed``, N and the factor's
key (:func:`expand`), never on the number of workers or the order runs finish in.
"""
from dataclasses import dataclass, field
import functools
import itertools
import math
import os
import zlib

from buoy_control import schema
from buoy_control.mission import load_mission, MissionError
from buoy_control.phases import Phase
from buoy_control.yaml_reader import child, compose, describe, key_line, Problem, SchemaReader
from buoy_model import load_parameters, ParameterError
from buoy_model.params import SCHEMA as PLANT_SCHEMA
import numpy as np
import yaml

from . import engine, sea

# The measures of a run (the engine's), and those a campaign reports when it names none.
DEFAULT_MEASURES = ('duration', 'time_to_surface_after_abort', 'park_rms', 'park_max', 'yos',
                    'distance', 'glide_angle', 'energy_J', 'energy_per_cycle_J', 'max_depth',
                    'first_failing_check')
MEASURES = DEFAULT_MEASURES + (
    'glide_angle_dive', 'glide_angle_climb', 'energy_pump_J', 'energy_servo_J',
    'energy_hotel_J', 'cycles', 'endurance_cycles') + tuple(
    f'energy_{phase.name.lower()}_J' for phase in Phase)
FAULT_KEYS = ('fault.kind', 'fault.phase', 'fault.time', 'fault.depth', 'fault.delay',
              'fault.duration', 'fault.value')
NO_FAULT = 'none'
# 'target.kind' of every fault the engine knows ('hull.leak', 'mission.silence', ...).
FAULT_KINDS = tuple(sorted(f'{target}.{kind}' for kind, targets in engine.FAULT_TARGETS.items()
                           for target in targets))
DISTRIBUTIONS = ('grid', 'choice', 'uniform', 'normal')
NORMAL_TRUNCATION = 3.0     # normal draws are redrawn beyond this many standard deviations
PHASES = tuple(phase.name.lower() for phase in Phase
               if phase not in (Phase.IDLE, Phase.COMPLETE))

CAMPAIGN = schema.Section({
    'name': schema.Text(doc='names the campaign in its outputs'),
    'description': schema.Text(default=''),
    'seed': schema.Integer(0, 2 ** 32 - 1, 0, doc='the campaign seed: every run derives from it'),
    'runs': schema.Integer(1, 1_000_000, 1, doc='runs per grid point'),
    'time_limit': schema.Number('s', 1.0, 1e7, None,
                                doc='a run not surfaced by then is lost; absent: the engine'),
    'plant_params': schema.Text(default=None, doc='model parameters file (as model.yaml)'),
    'control_params': schema.Text(default=None, doc='mission and safety parameters file'),
    'missions': None,       # a list of mission files, read by the loader
    'vary': None,           # a mapping of factors, read by the loader
    'measure': None,        # a list of measure names, read by the loader
}, required=True)


class CampaignError(MissionError):
    """A campaign file that cannot be run; ``problems`` lists every reason (file:line: key)."""


@dataclass(frozen=True)
class Factor:
    """One varied quantity: its key (the target), how it varies and its line in the file."""

    key: str
    kind: str               # constant, grid, choice, uniform, normal
    values: tuple           # the levels (constant, grid, choice) or the distribution's two
    line: int
    also: tuple = ()        # more targets that take the same value

    @property
    def targets(self):
        """Return every key this factor sets: its own, then those of ``also``."""
        return (self.key,) + self.also

    @property
    def is_grid(self):
        """Whether the factor's levels multiply the runs (a grid)."""
        return self.kind == 'grid'

    @property
    def is_discrete(self):
        """Whether the factor takes a few named levels (tables count runs per level)."""
        return self.kind in ('constant', 'grid', 'choice')


@dataclass(frozen=True)
class Run:
    """One run of a campaign: index, engine seed, the factors' values and what to fly."""

    index: int
    seed: int
    factors: dict
    spec: engine.RunSpec
    mission_text: str = None    # the mission with its ``mission.*`` factors applied, or None


@dataclass
class Campaign:
    """A validated campaign; ``expand`` gives its runs."""

    name: str
    description: str
    seed: int
    runs: int
    time_limit: float
    plant_params: str
    control_params: str
    missions: list          # mission file paths
    factors: list           # Factor, in file order
    measures: tuple
    source: str = '<campaign>'
    lines: dict = field(default_factory=dict)

    @property
    def grid(self):
        """Return the grid factors, the mission first when there are several."""
        return [f for f in self.factors if f.is_grid]

    @functools.cached_property
    def points(self):
        """Every combination of the grid factors' levels, as {key: level}, in file order."""
        keys = [f.key for f in self.grid]
        return [dict(zip(keys, levels))
                for levels in itertools.product(*(f.values for f in self.grid))]

    @property
    def size(self):
        """Return the number of runs: grid points times ``runs``."""
        return len(self.points) * self.runs

    def run(self, index):
        """Return run ``index`` (0-based); its values depend only on the file and the index."""
        if not 0 <= index < self.size:
            raise IndexError(f'run {index} is not in this campaign (0..{self.size - 1})')
        values = dict(self.points[index // self.runs])
        for factor in self.factors:
            if not factor.is_grid:
                values[factor.key] = draw(factor, self.seed, index)
        seed = int(np.random.SeedSequence([self.seed, index]).generate_state(1)[0])
        return build_run(self, index, seed, values)

    def expand(self):
        """Return every run, in index order."""
        return [self.run(index) for index in range(self.size)]


def draw(factor, seed, index):
    """Return a non-grid factor's value in run ``index``, drawn from (seed, index, key)."""
    if factor.kind == 'constant':
        return factor.values[0]
    rng = np.random.default_rng([seed, index, zlib.crc32(factor.key.encode('utf-8'))])
    if factor.kind == 'choice':
        return factor.values[int(rng.integers(len(factor.values)))]
    if factor.kind == 'uniform':
        low, high = factor.values
        return float(rng.uniform(low, high))
    mean, sd = factor.values
    while True:
        value = rng.normal(mean, sd)
        if abs(value - mean) <= NORMAL_TRUNCATION * sd:
            return float(value)


def build_run(campaign, index, seed, values):
    """Turn one run's factor values into the engine's RunSpec."""
    targets = {target: values[factor.key] for factor in campaign.factors
               for target in factor.targets}
    mission = targets.get('mission', campaign.missions[0])
    overrides = {key[len('plant.'):]: value for key, value in targets.items()
                 if key.startswith('plant.')}
    perturbations = {key[len('perturb.'):]: value for key, value in targets.items()
                     if key.startswith('perturb.')}
    if perturbations:
        overrides.update(sea.perturbation_overrides(perturbations, campaign.plant_params))
    mission_values = {key[len('mission.'):]: value for key, value in targets.items()
                      if key.startswith('mission.')}
    mission_text = None
    if mission_values:
        with open(mission, encoding='utf-8') as stream:
            mission_text = apply_mission_values(stream.read(), mission_values)
    faults = ()
    kind = targets.get('fault.kind', NO_FAULT)
    if kind != NO_FAULT:
        device, _, fault = kind.partition('.')
        faults = (engine.FaultSpec(
            kind=fault, target=device, at_phase=targets.get('fault.phase'),
            at_time=targets.get('fault.time'), at_depth=targets.get('fault.depth'),
            delay=targets.get('fault.delay', 0.0), duration=targets.get('fault.duration'),
            value=targets.get('fault.value', 0.0)),)
    spec = engine.RunSpec(
        mission=mission, seed=seed, plant_overrides=overrides,
        plant_params_file=campaign.plant_params, control_params_file=campaign.control_params,
        faults=faults, time_limit=campaign.time_limit, keep_trajectory=True)
    factors = {key: (os.path.basename(value) if key == 'mission' else value)
               for key, value in values.items()}
    return Run(index, seed, factors, spec, mission_text)


# --- mission factors: a dotted path into the mission YAML -------------------------------

def _path(key):
    """'segments[1].glide.wing_angle' -> ['segments', 1, 'glide', 'wing_angle']."""
    parts = []
    for part in key.split('.'):
        name, _, rest = part.partition('[')
        if name:
            parts.append(name)
        while rest:
            number, _, rest = rest.partition(']')
            parts.append(int(number))
            rest = rest.lstrip('[')
    return parts


def apply_mission_values(text, values):
    """Return mission YAML ``text`` with each dotted ``key: value`` of ``values`` set."""
    data = yaml.safe_load(text)
    for key, value in values.items():
        node, parts = data, _path(key)
        for part in parts[:-1]:
            node = node[part]
        node[parts[-1]] = value
    return yaml.safe_dump(data, sort_keys=False)


# --- reading -----------------------------------------------------------------------------

class _CampaignReader(SchemaReader):
    """The schema reader (buoy_control.yaml_reader), with the campaign's lists and factors."""

    def __init__(self, loader, directory, plant_keys):
        super().__init__(loader)
        self.directory = directory
        self.plant_keys = plant_keys

    def missions(self, node, root):
        """Mission file paths: relative to the campaign file, else buoy_control's missions."""
        if node is None or not isinstance(node, yaml.SequenceNode) or not node.value:
            self.problem(node or root, 'missions', 'must be a non-empty list of mission files')
            return []
        self.lines['missions'] = node.start_mark.line + 1
        paths = []
        for index, item in enumerate(node.value):
            key = f'missions[{index}]'
            name = self.value(item)
            if not isinstance(name, str) or not name.strip():
                self.problem(item, key, f'must be a mission file name, got {describe(name)}')
                continue
            path = find_mission(name, self.directory)
            if path is None:
                self.problem(item, key, f"no mission file '{name}' beside the campaign file "
                             "or in buoy_control's missions")
                continue
            try:
                with open(path, encoding='utf-8') as stream:
                    load_mission(stream.read(), path)
            except MissionError as error:
                self.problem(item, key, f'{path} is not a valid mission: '
                             f'{"; ".join(error.lines())}')
                continue
            paths.append(path)
        return paths

    def measures(self, node):
        if node is None:
            return DEFAULT_MEASURES
        if not isinstance(node, yaml.SequenceNode) or not node.value:
            self.problem(node, 'measure', 'must be a non-empty list of measures '
                         f'({", ".join(MEASURES)})')
            return DEFAULT_MEASURES
        names = []
        for index, item in enumerate(node.value):
            name = self.value(item)
            if name not in MEASURES:
                self.problem(item, f'measure[{index}]', f'unknown measure {describe(name)} '
                             f'(allowed: {", ".join(MEASURES)})')
            elif name in names:
                self.problem(item, f'measure[{index}]', f"'{name}' is listed twice")
            else:
                names.append(name)
        return tuple(names)

    def factors(self, node, line):
        if node is None:
            return []
        items = self.mapping(node, 'vary')
        if items is None:
            return []
        factors = []
        for key, (key_node, value_node) in items.items():
            dotted = f'vary.{key}'
            self.lines[dotted] = key_node.start_mark.line + 1
            if not isinstance(key, str) or not self.known_target(key_node, key, dotted):
                continue
            factor = self.factor(value_node, key, dotted, key_node.start_mark.line + 1)
            if factor is not None and all(
                    self.levels_allowed(value_node, factor, target, dotted)
                    for target in factor.targets):
                factors.append(factor)
        self.check_faults(line, factors)
        return factors

    def known_target(self, key_node, key, dotted):
        """Whether ``key`` names something a factor can set (else a problem is recorded)."""
        head, _, rest = key.partition('.')
        if key in FAULT_KEYS:
            return True
        if head == 'plant' and rest in self.plant_keys:
            return True
        if head == 'perturb' and rest in sea.PERTURBATIONS:
            return True
        if head == 'mission' and rest:
            try:
                _path(rest)
                return True
            except ValueError:
                pass
        if head == 'plant':
            message = (f"unknown model parameter '{rest}' (a number of buoy_model's "
                       'parameters: vehicle.mass, environment.current, ...)')
        elif head == 'perturb':
            message = (f"unknown perturbation '{rest}' (allowed: "
                       f'{", ".join(sea.PERTURBATIONS)})')
        else:
            message = ('unknown factor (allowed: plant.SECTION.KEY, perturb.NAME, '
                       f'mission.KEY, {", ".join(FAULT_KEYS)})')
        self.problem(key_node, dotted, message)
        return False

    def factor(self, node, key, dotted, line):
        """Read a Factor: a constant, or {grid|choice|uniform|normal: ...} (and ``also``)."""
        if isinstance(node, yaml.ScalarNode):
            return Factor(key, 'constant', (self.value(node),), line)
        items = self.mapping(node, dotted) if isinstance(node, yaml.MappingNode) else None
        also = ()
        if items is not None and 'also' in items:
            also = self.also(items.pop('also')[1], key, f'{dotted}.also')
            if also is None:
                return None
        if items is None or len(items) != 1:
            self.problem(node, dotted, 'must be a value, or one of '
                         f'{", ".join(f"{{{d}: ...}}" for d in DISTRIBUTIONS)}'
                         ' (and optionally also: [more keys])')
            return None
        (kind, (kind_node, values_node)), = items.items()
        where = f'{dotted}.{kind}'
        if kind not in DISTRIBUTIONS:
            self.problem(kind_node, where, f'unknown distribution (allowed: '
                         f'{", ".join(DISTRIBUTIONS)})')
            return None
        values = self.value(values_node)
        if not isinstance(values, list) or not values:
            self.problem(values_node, where, f'must be a non-empty list, got {describe(values)}')
            return None
        if kind in ('grid', 'choice'):
            if len(set(map(repr, values))) != len(values):
                self.problem(values_node, where, 'a level is listed twice')
                return None
            return Factor(key, kind, tuple(values), line, also)
        numbers = len(values) == 2 and all(
            not isinstance(v, bool) and isinstance(v, (int, float)) and math.isfinite(v)
            for v in values)
        if kind == 'uniform' and not (numbers and values[0] < values[1]):
            self.problem(values_node, where, f'must be [low, high] with low < high, got '
                         f'{describe(values)}')
            return None
        if kind == 'normal' and not (numbers and values[1] > 0):
            self.problem(values_node, where, f'must be [mean, standard deviation > 0], got '
                         f'{describe(values)}')
            return None
        if key in ('fault.kind', 'fault.phase'):
            self.problem(values_node, where, 'names a fault or a phase: use grid or choice')
            return None
        return Factor(key, kind, tuple(float(v) for v in values), line, also)

    def also(self, node, key, dotted):
        """Read the ``also`` keys of a factor: more targets of its kind (plant, mission, ...)."""
        keys = self.value(node)
        if not isinstance(keys, list) or not keys or not all(isinstance(k, str) for k in keys):
            self.problem(node, dotted, f'must be a list of keys, got {describe(keys)}')
            return None
        head = key.partition('.')[0]
        for index, other in enumerate(keys):
            where = f'{dotted}[{index}]'
            if other.partition('.')[0] != head or other in FAULT_KEYS or other == key:
                self.problem(node, where, f"'{other}' must be another {head}.* key")
                return None
            if not self.known_target(node, other, where):
                return None
        return tuple(keys)

    def levels_allowed(self, node, factor, key, dotted):
        """Check every level (or the distribution's reach) against what ``key`` takes."""
        reach = _reach(factor)
        head, _, rest = key.partition('.')
        problems = []
        for value in reach:
            message = None
            if key == 'fault.kind':
                if value != NO_FAULT and value not in FAULT_KINDS:
                    message = (f'unknown fault {describe(value)} (allowed: {NO_FAULT}, '
                               f'{", ".join(sorted(FAULT_KINDS))})')
            elif key == 'fault.phase':
                if value not in PHASES:
                    message = f'unknown phase {describe(value)} (allowed: {", ".join(PHASES)})'
            elif head == 'mission':
                continue
            elif isinstance(value, bool) or not isinstance(value, (int, float)):
                message = f'must be a number, got {describe(value)}'
            elif key in FAULT_KEYS and value < 0:
                message = f'{value:g} s: a time must not be negative'
            elif head == 'plant':
                low, high, unit = self.plant_keys[rest]
                if not low <= value <= high:
                    message = (f'{value:g} {unit} is outside {low:g}..{high:g} {unit}'
                               + (' (the normal reaches mean +- 3 sd)'
                                  if factor.kind == 'normal' else ''))
            if message:
                problems.append(message)
        for message in problems:
            self.problem(node, dotted, message)
        return not problems

    def check_faults(self, line, factors):
        """Check that a fault has its kind and a time to strike (problems on the 'vary' line)."""
        keys = {f.key for f in factors}
        if keys & set(FAULT_KEYS) and 'fault.kind' not in keys:
            self.problems.append(Problem(line, 'vary.fault.kind', 'missing: the other '
                                         'fault.* keys describe a fault that fault.kind names'))
        if 'fault.kind' in keys:
            if not keys & {'fault.phase', 'fault.time', 'fault.depth'}:
                self.problems.append(Problem(
                    line, 'vary.fault.phase', 'missing: when the fault strikes (fault.phase, '
                    'fault.time s after the start, or fault.depth)'))


def _reach(factor):
    """Return the values that bound a factor: its levels, or its distribution's ends."""
    if factor.kind != 'normal':
        return factor.values
    mean, sd = factor.values
    return (mean - NORMAL_TRUNCATION * sd, mean + NORMAL_TRUNCATION * sd)


def check_model_factors(reader, campaign):
    """
    Give the model each plant or perturbation factor's levels (or reach), one at a time.

    buoy_model's own validation then names what the ranges alone cannot see: a value against
    the other parameters (a pendulum outside the hull), or a perturbation taking a parameter
    out of its range. The plant parameters file is checked first, on its line.
    """
    try:
        load_parameters(campaign.plant_params)
    except (ParameterError, OSError) as error:
        reader.problems.append(Problem(campaign.lines.get('plant_params', 1), 'plant_params',
                                       str(error)))
        return
    for factor in campaign.factors:
        heads = {target.partition('.')[0] for target in factor.targets}
        if not heads & {'plant', 'perturb'}:
            continue
        for value in _reach(factor):
            overrides = {target[len('plant.'):]: value for target in factor.targets
                         if target.startswith('plant.')}
            perturbations = {target[len('perturb.'):]: value for target in factor.targets
                             if target.startswith('perturb.')}
            try:
                if perturbations:
                    overrides.update(sea.perturbation_overrides(perturbations,
                                                                campaign.plant_params))
                load_parameters(campaign.plant_params, overrides)
            except (ParameterError, ValueError) as error:
                reader.problems.append(Problem(factor.line, f'vary.{factor.key}',
                                               f'{value!r}: the model refuses it: {error}'))
                break


def check_mission_factors(reader, campaign):
    """Apply each mission factor's levels (or bounds) to each mission and validate the result."""
    for factor in campaign.factors:
        if not factor.key.startswith('mission.'):
            continue
        dotted = f'vary.{factor.key}'
        keys = [target[len('mission.'):] for target in factor.targets]
        reach = _reach(factor)
        for path in campaign.missions:
            with open(path, encoding='utf-8') as stream:
                text = stream.read()
            for value in reach:
                try:
                    varied = apply_mission_values(text, {key: value for key in keys})
                except (KeyError, IndexError, TypeError):
                    reader.problems.append(Problem(factor.line, dotted, f"{' or '.join(keys)} "
                                                   f'is not a key of {os.path.basename(path)}'))
                    break
                try:
                    load_mission(varied, path)
                except MissionError as error:
                    found = '; '.join(f'{p.key}: {p.message}' for p in error.problems)
                    reader.problems.append(Problem(factor.line, dotted, f'{value!r} makes '
                                                   f'{os.path.basename(path)} invalid: {found}'))
                    break


def find_mission(name, directory):
    """Return the path of mission file ``name``: beside the campaign, else in buoy_control."""
    candidates = [os.path.join(directory, name)]
    try:
        from ament_index_python.packages import get_package_share_directory
        candidates.append(os.path.join(get_package_share_directory('buoy_control'),
                                       'missions', name))
    except (ImportError, LookupError):
        pass
    return next((os.path.abspath(p) for p in candidates if os.path.isfile(p)), None)


def plant_number_keys():
    """{'section.key': (low, high, unit)} of the model's numeric parameters."""
    return {f'{section}.{key}': (spec.low, spec.high, spec.unit or '')
            for section, specs in PLANT_SCHEMA.items() for key, spec in specs.items()
            if spec.kind == 'number'}


def load_campaign(text, source='<campaign>'):
    """Validate campaign YAML text; returns a Campaign or raises CampaignError (all problems)."""
    loader, root, problems = compose(text)
    if loader is None:
        raise CampaignError(source, problems)
    if root is None:
        raise CampaignError(source, [Problem(1, '', 'empty file: a campaign needs name '
                                             'and missions')])
    directory = os.path.dirname(os.path.abspath(source))
    reader = _CampaignReader(loader, directory, plant_number_keys())
    values = reader.section(root, CAMPAIGN, '')
    if values is None:
        raise CampaignError(source, reader.problems)
    missions = reader.missions(child(root, 'missions'), root)
    factors = reader.factors(child(root, 'vary'), key_line(root, 'vary'))
    if len(missions) > 1:
        factors.insert(0, Factor('mission', 'grid', tuple(missions),
                                 reader.lines.get('missions', 1)))
    files = {}
    for name in ('plant_params', 'control_params'):
        given = values[name]
        files[name] = None
        if given is not None:
            path = os.path.join(directory, given)
            if not os.path.isfile(path):
                reader.problems.append(Problem(reader.lines[name], name,
                                               f"no file '{given}' beside the campaign file"))
            files[name] = os.path.abspath(path)
    campaign = Campaign(
        name=values['name'], description=values['description'], seed=values['seed'],
        runs=values['runs'], time_limit=values['time_limit'],
        plant_params=files['plant_params'], control_params=files['control_params'],
        missions=missions, factors=factors, measures=reader.measures(child(root, 'measure')),
        source=source, lines=reader.lines)
    check_mission_factors(reader, campaign)
    if not any(p.key == 'plant_params' for p in reader.problems):
        check_model_factors(reader, campaign)
    if reader.problems:
        raise CampaignError(source, reader.problems)
    return campaign


def load_campaign_file(path):
    """Read and validate a campaign file (see :func:`load_campaign`)."""
    try:
        with open(path, encoding='utf-8') as stream:
            text = stream.read()
    except OSError as error:
        raise CampaignError(path, [Problem(1, '', f'cannot read: {error.strerror}')]) from error
    except UnicodeDecodeError as error:
        raise CampaignError(path, [Problem(1, '', f'not UTF-8 text: {error.reason}')]) from error
    return load_campaign(text, path)
