"""
The vehicle's static frames (no ROS): the mechanical description in ``config/frames.yaml``.

Each frame has a parent (``base_link``, the sphere's geometric centre, REP 103 FLU, or
another frame of the file), an origin ``xyz`` in the parent (m) and an orientation ``rpy``
(rad, fixed axes roll about x, then pitch about y, then yaw about z: URDF's and tf2's
``setRPY``). :func:`load_frames` reads and checks a file and returns the transforms the
frames node publishes on /tf_static; every problem is named ``file:line: key: message``.
"""
import math
import pathlib
import re

from buoy_control.yaml_reader import compose, Problem, YamlReader
from buoy_sim.frames import BODY_FRAME, Transform
import yaml

FRAME_KEYS = ('parent', 'xyz', 'rpy')
REQUIRED_KEYS = ('parent', 'xyz')
FRAME_NAME = re.compile(r'[A-Za-z][A-Za-z0-9_]*')


class FramesError(ValueError):
    """A frames file that cannot be used; the message lists every problem, one a line."""


def quaternion_from_rpy(roll: float, pitch: float, yaw: float) -> tuple:
    """Return the quaternion (x, y, z, w) of fixed-axis roll, pitch, yaw (rad), as tf2."""
    cr, sr = math.cos(roll / 2.0), math.sin(roll / 2.0)
    cp, sp = math.cos(pitch / 2.0), math.sin(pitch / 2.0)
    cy, sy = math.cos(yaw / 2.0), math.sin(yaw / 2.0)
    return (sr * cp * cy - cr * sp * sy,
            cr * sp * cy + sr * cp * sy,
            cr * cp * sy - sr * sp * cy,
            cr * cp * cy + sr * sp * sy)


def _triple(node, key: str, names: str, reader: YamlReader):
    """Return three finite numbers of a YAML sequence node, or None (a problem)."""
    values = reader.value(node)
    if not isinstance(values, list) or len(values) != 3 or not all(
            isinstance(value, (int, float)) and not isinstance(value, bool)
            and math.isfinite(value) for value in values):
        reader.problem(node, key, f'must be three finite numbers [{names}]')
        return None
    return tuple(float(value) for value in values)


def _frame(name: str, node, reader: YamlReader):
    """Return (parent node, parent, xyz, rpy) of one frame's mapping, or None (problems)."""
    key = f'frames.{name}'
    items = reader.mapping(node, key, FRAME_KEYS)
    if items is None:
        return None
    missing = [field for field in REQUIRED_KEYS if field not in items]
    for field in missing:
        reader.problem(node, f'{key}.{field}', 'missing')
    parent_node = items['parent'][1] if 'parent' in items else None
    parent = None
    if parent_node is not None:
        if isinstance(parent_node, yaml.ScalarNode) and FRAME_NAME.fullmatch(parent_node.value):
            parent = parent_node.value
        else:
            reader.problem(parent_node, f'{key}.parent', 'must be a frame name')
    xyz = _triple(items['xyz'][1], f'{key}.xyz', 'x, y, z', reader) if 'xyz' in items else None
    rpy = (0.0, 0.0, 0.0)
    if 'rpy' in items:
        rpy = _triple(items['rpy'][1], f'{key}.rpy', 'roll, pitch, yaw', reader)
    if missing or parent is None or xyz is None or rpy is None:
        return None
    return parent_node, parent, xyz, rpy


def _check_tree(frames: dict, reader: YamlReader) -> None:
    """Every frame must reach base_link through its parents, with no loop."""
    for name, (parent_node, parent, _, _) in frames.items():
        seen = [name]
        while parent != BODY_FRAME:
            if parent not in frames:
                reader.problem(parent_node, f'frames.{name}.parent',
                               f"'{parent}' is neither {BODY_FRAME} nor a frame of the file")
                break
            if parent in seen:
                reader.problem(parent_node, f'frames.{name}.parent',
                               f"loop: {' -> '.join(seen + [parent])}")
                break
            seen.append(parent)
            parent = frames[parent][1]


def _frames(root, reader: YamlReader) -> dict:
    """{name: (parent node, parent, xyz, rpy)} of the file's root node (problems recorded)."""
    if root is None:
        reader.problems.append(Problem(1, 'frames', 'missing (the file is empty)'))
        return {}
    if not isinstance(root, yaml.MappingNode):
        reader.problem(root, '', 'must be a mapping with the key frames')
        return {}
    items = reader.mapping(root, '', ('frames',))
    if 'frames' not in items:
        reader.problem(root, 'frames', 'missing')
        return {}
    frames_node = items['frames'][1]
    if not isinstance(frames_node, yaml.MappingNode) or not frames_node.value:
        reader.problem(frames_node, 'frames', 'must be a mapping of at least one frame name')
        return {}
    frames = {}
    for key_node, value_node in frames_node.value:
        name = key_node.value
        if not isinstance(key_node, yaml.ScalarNode) or not FRAME_NAME.fullmatch(name):
            reader.problem(key_node, f'frames.{name}', 'not a frame name (a letter, then '
                           'letters, digits or _)')
        elif name == BODY_FRAME:
            reader.problem(key_node, f'frames.{name}', 'is the root every frame hangs from')
        elif name in frames:
            reader.problem(key_node, f'frames.{name}', 'duplicate frame')
        else:
            frame = _frame(name, value_node, reader)
            if frame is not None:
                frames[name] = frame
    if not reader.problems:
        _check_tree(frames, reader)
    return frames


def parse_frames(text: str, source: str) -> tuple:
    """Return the Transforms of a frames file's ``text``; FramesError names every problem."""
    loader, root, problems = compose(text)
    frames = {}
    if loader is not None:
        reader = YamlReader(loader)
        frames = _frames(root, reader)
        problems = reader.problems
    if problems:
        raise FramesError('\n'.join(
            f'{source}:{p.line}: {p.key or "(file)"}: {p.message}' for p in problems))
    return tuple(Transform(parent, name, xyz, quaternion_from_rpy(*rpy))
                 for name, (_, parent, xyz, rpy) in frames.items())


def load_frames(path) -> tuple:
    """Return the Transforms of the frames file at ``path``; FramesError names every problem."""
    path = pathlib.Path(path)
    try:
        text = path.read_text(encoding='utf-8')
    except OSError as error:
        raise FramesError(f'{path}: cannot read the frames file: {error.strerror}') from None
    return parse_frames(text, str(path))
