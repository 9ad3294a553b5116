"""
Message definitions and type hashes of installed interfaces, found through the ament index.

The full definition text is assembled exactly as rosbag2 (Jazzy) does for its `ros2msg`
schemas: the type's own `.msg` text, then for each dependency not yet emitted, in sorted
order and depth first, a newline, a line of 80 `=`, a line `MSG: <dependency as written>`
and that dependency's text. The RIHS01 type hash is the one rosidl generated at build time
into `share/<package>/msg/<Name>.json`.
"""
from dataclasses import dataclass
import json
import os
from pathlib import Path
import re

DELIMITER = '=' * 80 + '\n'
TYPE_NAME = re.compile(r'^([a-zA-Z0-9_]+)/(?:msg/)?([a-zA-Z0-9_]+)$')
FIELD_TYPE = re.compile(r'(?:^|\n)\s*([a-zA-Z0-9_/]+)(?:\[[^\]]*\])?\s+')
PRIMITIVE_TYPES = frozenset((
    'bool', 'byte', 'char', 'float32', 'float64', 'int8', 'uint8', 'int16', 'uint16',
    'int32', 'uint32', 'int64', 'uint64', 'string'))


class UnknownTypeError(LookupError):
    """A message type whose definition is not installed (or whose name is malformed)."""


@dataclass(frozen=True)
class MessageDefinition:
    """What a bag stores about a message type."""

    type_name: str      # pkg/msg/Name
    encoding: str       # 'ros2msg'
    text: str           # full definition text, dependencies included
    type_hash: str      # 'RIHS01_<hex>', or '' when the package ships no hash


def split_type_name(type_name):
    """Return (package, Name) of 'pkg/msg/Name' or 'pkg/Name'; UnknownTypeError otherwise."""
    match = TYPE_NAME.match(type_name)
    if not match:
        raise UnknownTypeError(f"message type name '{type_name}' is not of the form pkg/msg/Name")
    return match.group(1), match.group(2)


def canonical_type_name(type_name):
    """'pkg/Name' or 'pkg/msg/Name' -> 'pkg/msg/Name'."""
    package, name = split_type_name(type_name)
    return f'{package}/msg/{name}'


def msg_dependencies(text, package):
    """Non-primitive field types named in a .msg text, as rosbag2 finds them, sorted."""
    found = set()
    for match in FIELD_TYPE.finditer(text):
        field_type = match.group(1)
        if field_type in PRIMITIVE_TYPES:
            continue
        found.add(field_type if '/' in field_type else f'{package}/{field_type}')
    return sorted(found)


class DefinitionStore:
    """Looks message definitions up in the share/ directories of an ament prefix path."""

    def __init__(self, prefixes=None):
        if prefixes is None:
            prefixes = [p for p in os.environ.get('AMENT_PREFIX_PATH', '').split(os.pathsep) if p]
        self.prefixes = [Path(p) for p in prefixes]
        self._texts = {}
        self._definitions = {}

    def share_directory(self, package):
        """Return the share/<package> directory of the first prefix that registers the package."""
        for prefix in self.prefixes:
            marker = prefix / 'share' / 'ament_index' / 'resource_index' / 'packages' / package
            if marker.exists():
                return prefix / 'share' / package
        raise UnknownTypeError(
            f"interface package '{package}' is not installed in AMENT_PREFIX_PATH "
            f"({os.pathsep.join(str(p) for p in self.prefixes) or 'empty'})")

    def msg_text(self, type_name):
        """Return the .msg file text of one type, unchanged."""
        package, name = split_type_name(type_name)
        key = (package, name)
        if key not in self._texts:
            path = self.share_directory(package) / 'msg' / f'{name}.msg'
            if not path.is_file():
                raise UnknownTypeError(f"no definition of '{type_name}': {path} does not exist")
            self._texts[key] = path.read_text(encoding='utf-8')
        return self._texts[key]

    def full_text(self, type_name):
        """Return the rosbag2 `ros2msg` schema text of a type, dependencies included."""
        emitted = set()

        def append(dependency_name):
            package, _ = split_type_name(dependency_name)
            text = self.msg_text(dependency_name)
            for dependency in msg_dependencies(text, package):
                if dependency not in emitted:
                    emitted.add(dependency)
                    text += '\n' + DELIMITER + f'MSG: {dependency}\n' + append(dependency)
            return text

        return append(type_name)

    def type_hash(self, type_name):
        """RIHS01 hash from share/<pkg>/msg/<Name>.json; '' if the file holds none."""
        package, name = split_type_name(type_name)
        path = self.share_directory(package) / 'msg' / f'{name}.json'
        if not path.is_file():
            return ''
        try:
            hashes = json.loads(path.read_text(encoding='utf-8'))['type_hashes']
        except (ValueError, KeyError) as error:
            raise UnknownTypeError(f'{path}: not a rosidl type description ({error})') from error
        wanted = canonical_type_name(type_name)
        for entry in hashes:
            if entry.get('type_name') == wanted:
                return entry.get('hash_string', '')
        return ''

    def definition(self, type_name):
        """Return the MessageDefinition of a type (cached)."""
        wanted = canonical_type_name(type_name)
        if wanted not in self._definitions:
            self._definitions[wanted] = MessageDefinition(
                wanted, 'ros2msg', self.full_text(wanted), self.type_hash(wanted))
        return self._definitions[wanted]
