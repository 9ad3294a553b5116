"""
Mission files: load, validate and convert to SI units (no ROS imports).

:func:`load_mission` reads YAML keeping every node's line, checks it against
:mod:`buoy_control.schema`, then checks the depths against each other and the water and
every timeout against the dynamics model (:mod:`buoy_control.plan`). Every problem found
is reported at once, each naming the file, the line and the key, in a :class:`MissionError`.
"""
from dataclasses import dataclass, field

import yaml

from . import schema
from .yaml_reader import child, compose, Problem, SchemaReader


class MissionError(ValueError):
    """A mission file that cannot be flown; ``problems`` lists every reason."""

    def __init__(self, source, problems):
        self.source = source
        self.problems = sorted(problems, key=lambda p: (p.line, p.key))
        super().__init__('\n'.join(self.lines()))

    def lines(self):
        """One 'FILE:LINE: KEY: message' per problem."""
        return [f'{self.source}:{p.line}: {p.key or "(file)"}: {p.message}' for p in self.problems]


class Record:
    """Values of a section in SI units, read as attributes (``limits.max_depth``)."""

    def __init__(self, values):
        self.__dict__.update(values)

    def __repr__(self):
        return f'Record({self.__dict__!r})'


@dataclass(frozen=True)
class Segment:
    """One mission segment: ``kind`` (argo_profile, glide, ascent, hold) and its values."""

    kind: str
    index: int
    values: Record

    @property
    def mode(self):
        """'glider' for a glide, 'argo' for every other segment."""
        return 'glider' if self.kind == 'glide' else 'argo'

    def key(self, name):
        """Return the dotted key of one of this segment's values, as problems name it."""
        return f'segments[{self.index}].{self.kind}.{name}'


@dataclass
class Mission:
    """A validated mission in SI units and radians; ``lines`` maps dotted keys to lines."""

    name: str
    water_depth: float
    vehicle: Record
    limits: Record
    segments: list
    source: str = '<mission>'
    lines: dict = field(default_factory=dict)

    def buoyancy_volume(self, net_buoyancy):
        """Ballast volume (m^3, + heavy) giving ``net_buoyancy`` (kg, + heavy)."""
        return net_buoyancy / self.vehicle.water_density

    @property
    def max_ascent_buoyancy(self):
        """Return the lightest the tank can make the buoy, kg of positive buoyancy."""
        return -self.vehicle.ballast_range[0] * self.vehicle.water_density


class _MissionReader(SchemaReader):
    """The schema reader with the mission's list of segments."""

    def segments(self, node, key):
        if node is None:
            return []
        if not isinstance(node, yaml.SequenceNode) or not node.value:
            self.problem(node, key, 'must be a non-empty list of segments '
                         f'({", ".join(schema.SEGMENTS)})')
            return []
        segments = []
        for index, item in enumerate(node.value):
            item_key = f'{key}[{index}]'
            items = self.mapping(item, item_key)
            if items is None:
                continue
            if len(items) != 1:
                self.problem(item, item_key, 'a segment is one key (its kind), got '
                             f'{len(items)}: {", ".join(map(str, items))}')
                continue
            (kind, (key_node, value_node)), = items.items()
            if kind not in schema.SEGMENTS:
                self.problem(key_node, f'{item_key}.{kind}', 'unknown segment kind (allowed: '
                             f'{", ".join(schema.SEGMENTS)})')
                continue
            dotted = f'{item_key}.{kind}'
            self.lines[dotted] = key_node.start_mark.line + 1
            if isinstance(value_node, yaml.ScalarNode) and self.value(value_node) is None:
                value_node = yaml.MappingNode('tag:yaml.org,2002:map', [],
                                              value_node.start_mark, value_node.end_mark)
            values = self.section(value_node, schema.SEGMENTS[kind], dotted)
            if values is not None:
                segments.append((index, kind, values))
        return segments


def _record(values):
    return Record({name: _record(v) if isinstance(v, dict) else v for name, v in values.items()})


def parse_mission(text, source='<mission>'):
    """
    Read and schema-check mission YAML; returns (Mission or None, problems).

    The Mission is returned whenever the file is a mapping, with None for every value in
    error, so that the depth checks can still report what they can.
    """
    loader, root, problems = compose(text)
    if loader is None:
        return None, problems
    if root is None:
        return None, [Problem(1, '', 'empty file: a mission needs name, water_depth, limits '
                              'and segments')]
    reader = _MissionReader(loader)
    values = reader.section(root, schema.MISSION, '')
    if values is None:
        return None, reader.problems
    segments_node = child(root, 'segments')
    if segments_node is None:
        reader.problem(root, 'segments', 'missing (required): a list of segments')
        segments = []
    else:
        reader.lines['segments'] = segments_node.start_mark.line + 1
        segments = reader.segments(segments_node, 'segments')
    mission = Mission(
        name=values['name'], water_depth=values['water_depth'],
        vehicle=_record(values['vehicle'] or {}), limits=_record(values['limits'] or {}),
        segments=[Segment(kind, index, _record(v)) for index, kind, v in segments],
        source=source, lines=reader.lines)
    return mission, reader.problems


def _known(*values):
    return all(value is not None for value in values)


def _check_depths(mission):
    """
    Depths against each other, max_depth and the water: the list of problems.

    Values already in error (None) are skipped, so that these checks add to the schema's.
    """
    problems = []
    limits, vehicle = mission.limits, mission.vehicle
    max_depth = getattr(limits, 'max_depth', None)
    surface_depth = getattr(limits, 'surface_depth', None)
    water = mission.water_depth
    density = getattr(vehicle, 'water_density', None)
    band = getattr(vehicle, 'ballast_range', None)

    def add(key, message):
        problems.append(Problem(mission.lines.get(key, 1), key, message))

    if _known(max_depth, water) and max_depth > water:
        add('limits.max_depth', f'{max_depth:g} m is deeper than the water '
            f'(water_depth {water:g} m)')
    heaviest = lightest = None
    if _known(band, density):
        if not band[0] < 0.0 < band[1]:
            add('vehicle.ballast_range', 'must contain neutral trim (0 mL): light < 0 < heavy')
        heaviest, lightest = band[1] * density, -band[0] * density

    def depth(segment, name):
        value = getattr(segment.values, name)
        key = segment.key(name)
        if _known(value, water) and value > water:
            add(key, f'{value:g} m is deeper than the water (water_depth {water:g} m)')
        elif _known(value, max_depth) and value > max_depth:
            add(key, f'{value:g} m is below limits.max_depth {max_depth:g} m')
        return value

    def buoyancy(segment, name, available, word):
        value = getattr(segment.values, name)
        if _known(value, available) and value > available + 1e-12:
            add(segment.key(name), f'{value:g} kg is more than the tank makes {word} '
                f'({available:.3f} kg from vehicle.ballast_range)')

    for segment in mission.segments:
        v = segment.values
        if segment.kind == 'argo_profile':
            park, profile = depth(segment, 'park_depth'), depth(segment, 'profile_depth')
            if _known(park, profile) and park > profile:
                add(segment.key('park_depth'), f'{park:g} m is below profile_depth {profile:g} m '
                    '(an Argo cycle parks above its profile depth)')
            if _known(park, v.park_dead_band, surface_depth) and (
                    park - v.park_dead_band <= surface_depth):
                add(segment.key('park_dead_band'), f'park_depth - park_dead_band reaches the '
                    f'surface ({surface_depth:g} m)')
            buoyancy(segment, 'descent_buoyancy', heaviest, 'heavy')
        elif segment.kind == 'glide':
            top, bottom = depth(segment, 'top'), depth(segment, 'bottom')
            if _known(top, bottom) and top >= bottom:
                add(segment.key('top'), f'band upside down: top {top:g} m must be shallower '
                    f'than bottom {bottom:g} m')
            if _known(top, surface_depth) and top < surface_depth:
                add(segment.key('top'), f'{top:g} m is above limits.surface_depth '
                    f'{surface_depth:g} m: the inflection would break the surface')
            buoyancy(segment, 'dive_buoyancy', heaviest, 'heavy')
            buoyancy(segment, 'climb_buoyancy', lightest, 'light')
        elif segment.kind == 'ascent':
            buoyancy(segment, 'buoyancy', lightest, 'light')
        elif segment.kind == 'hold':
            depth(segment, 'depth')
            if _known(heaviest, lightest):
                buoyancy(segment, 'transit_buoyancy', min(heaviest, lightest), 'either way')
    return problems


def load_mission(text, source='<mission>', physics=None):
    """
    Validate mission YAML text; returns a Mission or raises MissionError (all problems).

    With ``physics`` (a :class:`buoy_control.plan.Physics`) every timeout is also checked
    against the time the dynamics model needs at the commanded buoyancy.
    """
    mission, problems = parse_mission(text, source)
    if mission is None:
        raise MissionError(source, problems)
    problems += _check_depths(mission)
    if not problems and physics is not None:
        from .plan import plan_problems
        problems = plan_problems(mission, physics)
    if problems:
        raise MissionError(source, problems)
    return mission


def load_mission_file(path, physics=None):
    """Read and validate a mission file (see :func:`load_mission`)."""
    try:
        with open(path, encoding='utf-8') as stream:
            text = stream.read()
    except OSError as error:
        raise MissionError(path, [Problem(1, '', f'cannot read: {error.strerror}')]) from error
    except UnicodeDecodeError as error:
        raise MissionError(path, [Problem(1, '', f'not UTF-8 text: {error.reason}')]) from error
    return load_mission(text, path, physics)
