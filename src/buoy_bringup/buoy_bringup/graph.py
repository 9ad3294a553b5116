"""
Node graph files: the one description of which nodes run together.

A graph file (YAML) is read by ``./buoy up`` (``buoy_bringup.launcher``) here and by
``ros2 launch buoy_bringup graph.launch.py graph:=NAME`` on a full ROS 2 install, so both
start the same processes with the same parameters. Format::

    description: free text
    namespace: ''             # default namespace of every node
    grace_period: 5.0         # s between SIGINT, SIGTERM and SIGKILL when stopping
    use_sim_time: false       # default of every node's use_sim_time (true: they follow /clock)
    nodes:
      - name: depth_driver        # node name (required)
        package: buoy_drivers     # package (required)
        executable: depth_driver  # executable in lib/<package> (required)
        namespace: ''             # overrides the graph's
        parameters:               # parameter files and inline values, applied in order
          - $(find-pkg-share buoy_drivers)/config/drivers.yaml
          - {port: $(env BUOY_DEVICE_DIR runs/devices)/depth}
        remappings: {depth: depth_raw}
        arguments: []             # extra command-line arguments, before --ros-args
        use_sim_time: false       # overrides the graph's
        required: false           # the whole graph stops when this node exits
        respawn: false            # restart this node when it exits...
        respawn_delay: 1.0        # ...after this many seconds
        enabled: true             # false: checked, not started; a string may say so, e.g.
                                  # $(env BUOY_FOXGLOVE false) (true or false after substitution)

Strings may use ``$(find-pkg-share PKG)`` and ``$(env NAME [DEFAULT])``, as in launch files.
This module imports no rclpy.
"""
import dataclasses
import os
import pathlib
import re

from ament_index_python.packages import get_package_share_directory, PackageNotFoundError
import yaml

SUBSTITUTION = re.compile(r'\$\((find-pkg-share|env)\s+([^)\s]+)(?:\s+([^)]*))?\)')
NAME = re.compile(r'^[A-Za-z][A-Za-z0-9_]*$')
NAMESPACE = re.compile(r'^(/?[A-Za-z][A-Za-z0-9_]*)*/?$|^$')
GRAPH_FIELDS = {'description', 'namespace', 'grace_period', 'use_sim_time', 'nodes'}
NODE_FIELDS = {
    'name',
    'package',
    'executable',
    'namespace',
    'parameters',
    'remappings',
    'arguments',
    'use_sim_time',
    'required',
    'respawn',
    'respawn_delay',
    'enabled',
}


class GraphError(ValueError):
    """A graph file is malformed; the message names the file, the node and the field."""


@dataclasses.dataclass(frozen=True)
class NodeSpec:
    """One node of a graph, with every substitution already resolved."""

    name: str
    package: str
    executable: str
    namespace: str = ''
    parameter_files: tuple = ()       # resolved paths, in order
    parameter_values: tuple = ()      # ((name, value), ...) applied after the files
    remappings: tuple = ()            # ((from, to), ...)
    arguments: tuple = ()
    use_sim_time: bool = False
    required: bool = False
    respawn: bool = False
    respawn_delay: float = 1.0

    @property
    def full_name(self) -> str:
        """Return the node's name with its namespace."""
        return (self.namespace.rstrip('/') + '/' + self.name) if self.namespace else self.name


@dataclasses.dataclass(frozen=True)
class Graph:
    """A parsed graph file: its nodes, in file order, and the stop grace period, s."""

    path: pathlib.Path
    description: str
    grace_period: float
    nodes: tuple


def package_share(package: str) -> pathlib.Path:
    """Return the share directory of an installed package, found through the ament index."""
    try:
        return pathlib.Path(get_package_share_directory(package))
    except PackageNotFoundError:
        raise LookupError(
            f"package '{package}' is not installed (not in AMENT_PREFIX_PATH)") from None


def resolve_graph_path(name_or_path: str) -> pathlib.Path:
    """Return a graph file path as given, or the name of a graph installed by buoy_bringup."""
    path = pathlib.Path(name_or_path)
    if path.suffix in ('.yaml', '.yml') or os.sep in name_or_path:
        if not path.is_file():
            raise GraphError(f'{path}: no such graph file')
        return path
    installed = package_share('buoy_bringup') / 'graphs' / f'{name_or_path}.yaml'
    if not installed.is_file():
        names = sorted(p.stem for p in installed.parent.glob('*.yaml'))
        raise GraphError(f"no graph named '{name_or_path}' (installed graphs: {', '.join(names)})")
    return installed


def load_graph(name_or_path: str) -> Graph:
    """Read, validate and resolve a graph file; raise GraphError naming what is wrong."""
    path = resolve_graph_path(name_or_path)
    try:
        document = yaml.safe_load(path.read_text())
    except yaml.YAMLError as error:
        raise GraphError(f'{path}: not valid YAML: {error}') from None
    return parse_graph(document, path)


def parse_graph(document, path: pathlib.Path) -> Graph:
    """Return the Graph of a loaded YAML ``document`` read from ``path``; GraphError if bad."""
    where = str(path)
    if not isinstance(document, dict):
        raise GraphError(f'{where}: a graph file is a mapping with a "nodes" list')
    _no_unknown_fields(document, GRAPH_FIELDS, where)
    namespace = _namespace(document.get('namespace', ''), where, 'namespace')
    grace = _number(document.get('grace_period', 5.0), where, 'grace_period', minimum=0.1)
    nodes = document.get('nodes')
    if not isinstance(nodes, list) or not nodes:
        raise GraphError(f'{where}: field "nodes": expected a non-empty list of nodes')
    sim_time = _bool(document.get('use_sim_time', False), where, 'use_sim_time')
    specs = [
        _parse_node(entry, index, namespace, sim_time, where) for index, entry in enumerate(nodes)
    ]
    seen = {}
    for spec in specs:
        if spec.full_name in seen:
            raise GraphError(
                f"{where}: node '{spec.name}': field 'name': "
                f'the name {spec.full_name} is used twice'
            )
        seen[spec.full_name] = spec
    enabled = tuple(spec for spec, entry in zip(specs, nodes) if _enabled(entry, where))
    return Graph(path, str(document.get('description', '')), grace, enabled)


def _parse_node(entry, index, graph_namespace, graph_sim_time, where) -> NodeSpec:
    if not isinstance(entry, dict):
        raise GraphError(f'{where}: node #{index + 1}: expected a mapping of fields')
    label = (
        f"node '{entry['name']}'" if isinstance(entry.get('name'), str) else f'node #{index + 1}'
    )
    at = f'{where}: {label}'
    _no_unknown_fields(entry, NODE_FIELDS, at)
    for field in ('name', 'package', 'executable'):
        value = entry.get(field)
        if not isinstance(value, str) or not NAME.match(value):
            raise GraphError(
                f"{at}: field '{field}': expected a ROS name (letters, digits, _), got {value!r}"
            )
    files, values = _parameters(entry.get('parameters', []), at)
    remappings = entry.get('remappings', {})
    if not isinstance(remappings, dict) or not all(
        isinstance(k, str) and isinstance(v, str) for k, v in remappings.items()
    ):
        raise GraphError(
            f"{at}: field 'remappings': expected a mapping of topic names to topic names"
        )
    arguments = entry.get('arguments', [])
    if not isinstance(arguments, list):
        raise GraphError(f"{at}: field 'arguments': expected a list of strings")
    respawn = _bool(entry.get('respawn', False), at, 'respawn')
    required = _bool(entry.get('required', False), at, 'required')
    if respawn and required:
        raise GraphError(
            f"{at}: fields 'required' and 'respawn': "
            'a node is either required or respawned, not both'
        )
    return NodeSpec(
        name=entry['name'],
        package=entry['package'],
        executable=entry['executable'],
        namespace=_namespace(entry.get('namespace', graph_namespace), at, 'namespace'),
        parameter_files=tuple(files),
        parameter_values=tuple(values),
        remappings=tuple(
            (substitute(k, at, 'remappings'), substitute(v, at, 'remappings'))
            for k, v in remappings.items()
        ),
        arguments=tuple(substitute(str(a), at, 'arguments') for a in arguments),
        use_sim_time=_bool(entry.get('use_sim_time', graph_sim_time), at, 'use_sim_time'),
        required=required,
        respawn=respawn,
        respawn_delay=_number(entry.get('respawn_delay', 1.0), at, 'respawn_delay', minimum=0.0),
    )


def _parameters(items, at):
    if not isinstance(items, list):
        raise GraphError(
            f"{at}: field 'parameters': expected a list of parameter files and mappings"
        )
    files, values = [], []
    for item in items:
        if isinstance(item, str):
            path = pathlib.Path(substitute(item, at, 'parameters'))
            if not path.is_file():
                raise GraphError(f"{at}: field 'parameters': no such parameter file {path}")
            files.append(str(path))
        elif isinstance(item, dict):
            for key, value in item.items():
                if not isinstance(key, str) or not re.match(r'^[A-Za-z][A-Za-z0-9_.]*$', key):
                    raise GraphError(f"{at}: field 'parameters': {key!r} is not a parameter name")
                values.append(
                    (key, substitute(value, at, 'parameters') if isinstance(value, str) else value)
                )
        else:
            raise GraphError(
                f"{at}: field 'parameters': expected a file path or a mapping, got {item!r}"
            )
    return files, values


def substitute(text: str, at: str, field: str) -> str:
    """Resolve ``$(find-pkg-share PKG)`` and ``$(env NAME [DEFAULT])`` in ``text``."""
    def replace(match):
        kind, argument, default = match.group(1), match.group(2), match.group(3)
        if kind == 'find-pkg-share':
            try:
                return str(package_share(argument))
            except LookupError as error:
                raise GraphError(f"{at}: field '{field}': {error}") from None
        if argument in os.environ:
            return os.environ[argument]
        if default is None:
            raise GraphError(
                f"{at}: field '{field}': "
                f'environment variable {argument} is not set and has no default'
            )
        return default.strip()
    return SUBSTITUTION.sub(replace, text)


def _enabled(entry, where):
    """Return a node's ``enabled``: true, false, or a string that is one after substitution."""
    at = f"{where}: node '{entry['name']}'"
    value = entry.get('enabled', True)
    if isinstance(value, str):
        text = substitute(value, at, 'enabled').strip()
        value = {'true': True, 'false': False}.get(text.lower(), text)
    return _bool(value, at, 'enabled')


def _no_unknown_fields(mapping, known, at):
    unknown = sorted(set(map(str, mapping)) - known)
    if unknown:
        raise GraphError(
            f"{at}: field '{unknown[0]}': unknown field (known: {', '.join(sorted(known))})"
        )


def _namespace(value, at, field):
    if not isinstance(value, str) or not NAMESPACE.match(value):
        raise GraphError(
            f"{at}: field '{field}': expected a namespace like 'buoy' or '/buoy', got {value!r}"
        )
    return ('/' + value.strip('/')) if value.strip('/') else ''


def _number(value, at, field, minimum):
    if isinstance(value, bool) or not isinstance(value, (int, float)) or value < minimum:
        raise GraphError(f"{at}: field '{field}': expected a number >= {minimum}, got {value!r}")
    return float(value)


def _bool(value, at, field):
    if not isinstance(value, bool):
        raise GraphError(f"{at}: field '{field}': expected true or false, got {value!r}")
    return value
