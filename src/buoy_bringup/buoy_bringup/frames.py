"""
The vehicle's static frames (no ROS): the mechanical description in ``config/frames.yaml``.

Each frame has a parent (``base_link``, the sphere's geometric centre, REP 103 FLU, or
another frame of the file), an origin ``xyz`` in the parent (m) and an orientation ``rpy``
(rad, fixed axes roll about x, then pitch about y, then yaw about z: URDF's and tf2's
``setRPY``). :func:`load_frames` reads and checks a file and returns the transforms the
frames node publishes on /tf_static; every problem is named ``file:line: key: message``.
"""
from dataclasses import dataclass
import math
import pathlib
import re

import yaml

BODY_FRAME = 'base_link'
FRAME_KEYS = ('parent', 'xyz', 'rpy')
REQUIRED_KEYS = ('parent', 'xyz')
FRAME_NAME = re.compile(r'[A-Za-z][A-Za-z0-9_]*')


class FramesError(ValueError):
    """A frames file that cannot be used; the message lists every problem, one a line."""


@dataclass(frozen=True)
class StaticFrame:
    """``child`` fixed in ``parent``: translation (m) and rotation quaternion (x, y, z, w)."""

    parent: str
    child: str
    translation: tuple
    rotation: tuple = (0.0, 0.0, 0.0, 1.0)


def quaternion_from_rpy(roll: float, pitch: float, yaw: float) -> tuple:
    """Return the quaternion (x, y, z, w) of fixed-axis roll, pitch, yaw (rad), as tf2."""
    cr, sr = math.cos(roll / 2.0), math.sin(roll / 2.0)
    cp, sp = math.cos(pitch / 2.0), math.sin(pitch / 2.0)
    cy, sy = math.cos(yaw / 2.0), math.sin(yaw / 2.0)
    return (sr * cp * cy - cr * sp * sy,
            cr * sp * cy + sr * cp * sy,
            cr * cp * sy - sr * sp * cy,
            cr * cp * cy + sr * sp * sy)


class _Problems:
    """The problems found in one file, each at the line of the YAML node it concerns."""

    def __init__(self, source: str):
        self.source = source
        self.lines = []

    def add(self, node, key: str, message: str) -> None:
        self.lines.append(f'{self.source}:{node.start_mark.line + 1}: {key}: {message}')


def _triple(node, key: str, names: str, problems: _Problems):
    """Return three finite numbers of a YAML sequence node, or None (a problem)."""
    values = yaml.SafeLoader('').construct_object(node, deep=True)
    if not isinstance(values, list) or len(values) != 3 or not all(
            isinstance(value, (int, float)) and not isinstance(value, bool)
            and math.isfinite(value) for value in values):
        problems.add(node, key, f'must be three finite numbers [{names}]')
        return None
    return tuple(float(value) for value in values)


def _frame(name: str, node, problems: _Problems):
    """Return (parent node, parent, xyz, rpy) of one frame's mapping, or None (problems)."""
    key = f'frames.{name}'
    if not isinstance(node, yaml.MappingNode):
        problems.add(node, key, 'must be a mapping with parent, xyz and rpy')
        return None
    items = {}
    for key_node, value_node in node.value:
        field = f'{key}.{key_node.value}'
        if key_node.value not in FRAME_KEYS:
            problems.add(key_node, field, f'unknown key (allowed: {", ".join(FRAME_KEYS)})')
        elif key_node.value in items:
            problems.add(key_node, field, 'duplicate key')
        else:
            items[key_node.value] = value_node
    missing = [field for field in REQUIRED_KEYS if field not in items]
    for field in missing:
        problems.add(node, f'{key}.{field}', 'missing')
    parent_node = items.get('parent')
    parent = None
    if parent_node is not None:
        if isinstance(parent_node, yaml.ScalarNode) and FRAME_NAME.fullmatch(parent_node.value):
            parent = parent_node.value
        else:
            problems.add(parent_node, f'{key}.parent', 'must be a frame name')
    xyz = _triple(items['xyz'], f'{key}.xyz', 'x, y, z', problems) if 'xyz' in items else None
    rpy = (0.0, 0.0, 0.0)
    if 'rpy' in items:
        rpy = _triple(items['rpy'], f'{key}.rpy', 'roll, pitch, yaw', problems)
    if missing or parent is None or xyz is None or rpy is None:
        return None
    return parent_node, parent, xyz, rpy


def _check_tree(frames: dict, problems: _Problems) -> None:
    """Every frame must reach base_link through its parents, with no loop."""
    for name, (parent_node, parent, _, _) in frames.items():
        seen = [name]
        while parent != BODY_FRAME:
            if parent not in frames:
                problems.add(parent_node, f'frames.{name}.parent',
                             f"'{parent}' is neither {BODY_FRAME} nor a frame of the file")
                break
            if parent in seen:
                problems.add(parent_node, f'frames.{name}.parent',
                             f"loop: {' -> '.join(seen + [parent])}")
                break
            seen.append(parent)
            parent = frames[parent][1]


def parse_frames(text: str, source: str) -> tuple:
    """Return the StaticFrames of a frames file's ``text``; FramesError names every problem."""
    problems = _Problems(source)
    try:
        root = yaml.compose(text, Loader=yaml.SafeLoader)
    except yaml.YAMLError as error:
        mark = getattr(error, 'problem_mark', None)
        line = mark.line + 1 if mark is not None else 1
        raise FramesError(f'{source}:{line}: (file): not valid YAML: {error}') from None
    if root is None:
        raise FramesError(f'{source}:1: frames: missing (the file is empty)')
    if not isinstance(root, yaml.MappingNode):
        raise FramesError(f'{source}:{root.start_mark.line + 1}: (file): must be a mapping '
                          'with the key frames')
    frames_node = None
    for key_node, value_node in root.value:
        if key_node.value != 'frames':
            problems.add(key_node, key_node.value, 'unknown key (allowed: frames)')
        elif frames_node is not None:
            problems.add(key_node, 'frames', 'duplicate key')
        else:
            frames_node = value_node
    if frames_node is None:
        problems.add(root, 'frames', 'missing')
    elif not isinstance(frames_node, yaml.MappingNode) or not frames_node.value:
        problems.add(frames_node, 'frames', 'must be a mapping of at least one frame name')
    else:
        frames = {}
        for key_node, value_node in frames_node.value:
            name = key_node.value
            if not isinstance(key_node, yaml.ScalarNode) or not FRAME_NAME.fullmatch(name):
                problems.add(key_node, f'frames.{name}', 'not a frame name (a letter, then '
                             'letters, digits or _)')
            elif name == BODY_FRAME:
                problems.add(key_node, f'frames.{name}', 'is the root every frame hangs from')
            elif name in frames:
                problems.add(key_node, f'frames.{name}', 'duplicate frame')
            else:
                frame = _frame(name, value_node, problems)
                if frame is not None:
                    frames[name] = frame
        if not problems.lines:
            _check_tree(frames, problems)
    if problems.lines:
        raise FramesError('\n'.join(problems.lines))
    return tuple(StaticFrame(parent, name, xyz, quaternion_from_rpy(*rpy))
                 for name, (_, parent, xyz, rpy) in frames.items())


def load_frames(path) -> tuple:
    """Return the StaticFrames of the frames file at ``path``; FramesError names every problem."""
    path = pathlib.Path(path)
    try:
        text = path.read_text(encoding='utf-8')
    except OSError as error:
        raise FramesError(f'{path}: cannot read the frames file: {error.strerror}') from None
    return parse_frames(text, str(path))
