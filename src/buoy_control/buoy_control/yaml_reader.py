"""
YAML files read node by node, every problem kept with its line and key (no ROS).

:func:`compose` parses the text (a problem if it is not YAML); :class:`YamlReader` collects
:class:`Problem` s while the nodes are walked (mappings with their allowed and repeated keys);
:class:`SchemaReader` reads a mapping against a :mod:`buoy_control.schema` Section into SI
values, keeping each key's line. One reader for the mission files (:mod:`buoy_control.mission`),
the scenario files (``buoy_bringup.scenario``) and the campaign files (``buoy_campaign``).
"""
from dataclasses import dataclass
import math

import yaml

from . import schema


@dataclass(frozen=True)
class Problem:
    """One thing wrong in a mission file: 1-based line, dotted key, what is wrong."""

    line: int
    key: str
    message: str


def compose(text):
    """Return (loader, root node or None for an empty text, []) or (None, None, [Problem])."""
    try:
        loader = yaml.SafeLoader(text)
        try:
            return loader, loader.get_single_node(), []
        finally:
            loader.dispose()
    except yaml.MarkedYAMLError as error:
        mark = error.problem_mark or error.context_mark
        line = mark.line + 1 if mark is not None else 1
        return None, None, [Problem(line, '', f'not valid YAML: {error.problem or error}')]
    except yaml.YAMLError as error:
        return None, None, [Problem(1, '', f'not valid YAML: {error}')]


def child(root, name):
    """Return the value node of ``name`` in a mapping node, or None."""
    return next((value for key, value in root.value
                 if isinstance(key, yaml.ScalarNode) and key.value == name), None)


def key_line(root, name):
    """Return the line of ``name`` in a mapping node (1 if absent)."""
    return next((key.start_mark.line + 1 for key, _ in root.value
                 if isinstance(key, yaml.ScalarNode) and key.value == name), 1)


class YamlReader:
    """Collects the problems of one file while its composed YAML nodes are read."""

    def __init__(self, loader):
        self.loader = loader
        self.problems = []

    def problem(self, node, key, message):
        """Record a Problem at ``node``'s line."""
        self.problems.append(Problem(node.start_mark.line + 1, key, message))

    def value(self, node):
        """Return the Python value of a node."""
        return self.loader.construct_object(node, deep=True)

    def mapping(self, node, key, allowed=None):
        """
        {name: (key node, value node)} of a mapping node, or None (problem recorded).

        ``allowed``: the only names it may have (None: any); an unknown or a repeated name
        is a problem, and left out.
        """
        if not isinstance(node, yaml.MappingNode):
            self.problem(node, key, f'must be a mapping, got {describe(self.value(node))}')
            return None
        items = {}
        for key_node, value_node in node.value:
            name = self.value(key_node)
            dotted = f'{key}.{name}' if key else str(name)
            if allowed is not None and name not in allowed:
                self.problem(key_node, dotted, f'unknown key (allowed: {", ".join(allowed)})')
            elif name in items:
                self.problem(key_node, dotted, 'duplicate key (first on line '
                             f'{items[name][0].start_mark.line + 1})')
            else:
                items[name] = (key_node, value_node)
        return items


class SchemaReader(YamlReader):
    """Reads mappings against a :mod:`buoy_control.schema` Section into SI values."""

    def __init__(self, loader):
        super().__init__(loader)
        self.lines = {}             # dotted key -> line, of every value read (or defaulted)

    def section(self, node, spec, key):
        """Read a schema.Section; returns {name: SI value} (None for values in error)."""
        items = self.mapping(node, key)
        if items is None:
            return None
        values = {}
        for name, (key_node, _) in items.items():
            if name not in spec.fields:
                allowed = ', '.join(sorted(spec.fields))
                self.problem(key_node, f'{key}.{name}' if key else str(name),
                             f'unknown key (allowed: {allowed})')
        for name, field_spec in spec.fields.items():
            if field_spec is None:
                continue
            dotted = f'{key}.{name}' if key else name
            if name in items:
                key_node, value_node = items[name]
                self.lines[dotted] = key_node.start_mark.line + 1
                values[name] = self.field(value_node, field_spec, dotted)
            else:
                self.lines[dotted] = node.start_mark.line + 1
                values[name] = self.missing(node, field_spec, dotted)
        return values

    def missing(self, parent, spec, key):
        """Return the default of an absent field (a problem if it is required)."""
        if isinstance(spec, schema.Section):
            if spec.required:
                self.problem(parent, key, 'missing (required section)')
                return None
            return {name: self.missing(parent, sub, f'{key}.{name}')
                    for name, sub in spec.fields.items()}
        if spec.default is schema.REQUIRED:
            self.problem(parent, key, 'missing (required)')
            return None
        return scaled(spec, spec.default)

    def field(self, node, spec, key):
        """Return a field's SI value (None, problem recorded, if it is wrong)."""
        if isinstance(spec, schema.Section):
            return self.section(node, spec, key)
        if isinstance(spec, schema.Pair):
            return self.pair(node, spec, key)
        if not isinstance(node, yaml.ScalarNode):
            self.problem(node, key, f'must be {expected(spec)}, got a '
                         f'{"list" if isinstance(node, yaml.SequenceNode) else "mapping"}')
            return None
        value = self.value(node)
        if isinstance(spec, schema.Text):
            if not isinstance(value, str) or not value.strip():
                self.problem(node, key, f'must be a non-empty string, got {describe(value)}')
                return None
            return value
        if isinstance(spec, schema.Integer):
            if isinstance(value, bool) or not isinstance(value, int):
                self.problem(node, key, f'must be a whole number, got {describe(value)}')
                return None
            if not spec.low <= value <= spec.high:
                self.problem(node, key, f'{value} is outside {spec.low}..{spec.high}')
                return None
            return value
        if (isinstance(value, bool) or not isinstance(value, (int, float))
                or not math.isfinite(value)):
            self.problem(node, key, f'must be a number ({spec.unit}), got {describe(value)}')
            return None
        if not spec.low <= value <= spec.high:
            self.problem(node, key, f'{value:g} {spec.unit} is outside '
                         f'{spec.low:g}..{spec.high:g} {spec.unit}')
            return None
        return float(value) * spec.scale

    def pair(self, node, spec, key):
        """Return a [low, high] field's SI values (None, problem recorded, if wrong)."""
        value = self.value(node)
        if (not isinstance(value, list) or len(value) != 2
                or any(isinstance(v, bool) or not isinstance(v, (int, float)) for v in value)):
            self.problem(node, key, f'must be [low, high] in {spec.unit}, got {describe(value)}')
            return None
        low, high = value
        if not spec.low_bound <= low < high <= spec.high_bound:
            self.problem(node, key, f'[{low:g}, {high:g}] {spec.unit} must have low < high, '
                         f'both within {spec.low_bound:g}..{spec.high_bound:g} {spec.unit}')
            return None
        return (low * spec.scale, high * spec.scale)


def scaled(spec, value):
    """Convert a default in file units converted to SI (None stays None)."""
    if value is None or isinstance(spec, (schema.Text, schema.Integer)):
        return value
    if isinstance(spec, schema.Pair):
        return tuple(v * spec.scale for v in value)
    return value * spec.scale


def expected(spec):
    """Say what a field must be, in words."""
    if isinstance(spec, schema.Number):
        return f'a number ({spec.unit})'
    if isinstance(spec, schema.Integer):
        return 'a whole number'
    return 'a string'


def describe(value):
    """Show a value as an error message does: its YAML type and text."""
    kind = {bool: 'boolean', str: 'string', int: 'integer', float: 'number', list: 'list',
            dict: 'mapping', type(None): 'null'}.get(type(value), type(value).__name__)
    text = repr(value)
    return f'{kind} {text[:40]}' if value is not None else 'null'
