"""
The diagnostic_aggregator analyzers and the Foxglove layout that the packages ship.

Each is installed, parses, and names only statuses, topics and fields that exist
(docs/architecture.md is the list of statuses and topics; the message types give the fields).
"""
import importlib
import json
import pathlib
import re

from ament_index_python.packages import get_package_share_directory
import pytest
import yaml

REPO = pathlib.Path(__file__).resolve().parents[1]
ARCHITECTURE = (REPO / 'docs/architecture.md').read_text()
ANALYZERS = ('buoy_bringup', 'config/diagnostics_aggregator.yaml')
LAYOUT = ('buoy_log', 'config/foxglove_mission_layout.json')


def installed(package, relative):
    """Return the installed copy of a package's file (share/<package>/...)."""
    path = pathlib.Path(get_package_share_directory(package)) / relative
    assert path.is_file(), f'{relative} is not installed by {package}'
    return path


def documented_statuses():
    """Return the /diagnostics status names in docs/architecture.md, drivers expanded."""
    names = set()
    for name in re.findall(r'status\s+`([^`]+)`', ARCHITECTURE):
        if name == '<node>: <device>':
            drivers = re.findall(r'^\| (\w+)_driver \|', ARCHITECTURE, re.MULTILINE)
            names.update(f'{device}_driver: {device}' for device in drivers)
        else:
            names.add(name)
    return names


def generic_analyzers(group):
    """Yield (key, parameters) of each GenericAnalyzer of an analyzers mapping, in groups too."""
    for key, value in group.items():
        if not isinstance(value, dict):
            continue
        if value.get('type') == 'diagnostic_aggregator/AnalyzerGroup':
            yield from generic_analyzers(value.get('analyzers', {}))
        else:
            assert value.get('type') == 'diagnostic_aggregator/GenericAnalyzer', (key, value)
            assert value.get('path'), f'analyzer {key} has no path'
            yield key, value


def matches(analyzer, status):
    """Tell whether a GenericAnalyzer takes a status (startswith/contains/expected/name)."""
    return (any(status.startswith(prefix) for prefix in analyzer.get('startswith', []))
            or any(part in status for part in analyzer.get('contains', []))
            or status in analyzer.get('expected', []) or status in analyzer.get('name', []))


def test_the_analyzers_parse_and_take_every_documented_status_once():
    parameters = yaml.safe_load(installed(*ANALYZERS).read_text())['analyzers']['ros__parameters']
    assert parameters['path'] == 'Buoy'
    analyzers = dict(generic_analyzers(parameters))
    statuses = documented_statuses()
    assert {'plant', 'depth_driver: depth', 'wing_driver: wing'} <= statuses, statuses
    for status in statuses:
        takers = [key for key, analyzer in analyzers.items() if matches(analyzer, status)]
        assert len(takers) == 1, f"status '{status}' is taken by {takers or 'no analyzer'}"
    for key, analyzer in analyzers.items():
        for name in analyzer.get('expected', []):
            assert name in statuses, f"analyzer {key} expects '{name}', which no node publishes"
        for prefix in analyzer.get('startswith', []):
            assert any(s.startswith(prefix) for s in statuses), \
                f'analyzer {key}: {prefix} matches nothing'


def documented_type(topic):
    """Return the message class docs/architecture.md gives for a relative topic name."""
    pattern = rf'`{re.escape(topic)}`\s*\|?\s*(\w+)/(?:msg/)?(\w+)'
    found = re.search(pattern, ARCHITECTURE)
    assert found, f"topic '{topic}' (or its type) is not in docs/architecture.md"
    return getattr(importlib.import_module(f'{found.group(1)}.msg'), found.group(2))


def field_type(message_class, fields):
    """Walk ``fields`` through a message class; return the last one's type (KeyError if none)."""
    type_string = None
    for field in fields:
        types = message_class.get_fields_and_field_types()
        if field not in types:
            raise KeyError(f'{message_class.__name__} has no field {field!r}')
        type_string = types[field]
        if '/' in type_string:
            package, name = type_string.split('/')
            message_class = getattr(importlib.import_module(f'{package}.msg'), name)
    return type_string


def message_paths(config):
    """Yield each Foxglove message path ('/topic.field...') of one panel's configuration."""
    for entry in config.get('paths', []):
        yield entry['value']
    if 'xAxisPath' in config:
        yield config['xAxisPath']['value']


def panel_ids(node):
    """Return the panel ids at the leaves of a Foxglove mosaic layout tree."""
    if isinstance(node, str):
        return [node]
    return panel_ids(node['first']) + panel_ids(node['second'])


def test_the_layout_parses_and_plots_fields_that_exist():
    layout = json.loads(installed(*LAYOUT).read_text())
    panels = layout['configById']
    assert sorted(panel_ids(layout['layout'])) == sorted(panels)
    paths = [path for config in panels.values() for path in message_paths(config)]
    assert paths
    for path in paths:
        topic, *fields = path.split('.')
        assert topic.startswith('/') and fields, f'{path}: not /topic.field'
        kind = field_type(documented_type(topic[1:]), fields)
        assert kind in ('double', 'float', 'octet', 'uint8', 'int32', 'uint32', 'boolean'), \
            (path, kind)


@pytest.mark.parametrize('title', ['Depth', 'X-Z', 'Wing angle', 'Ballast', 'Pitch'])
def test_the_layout_has_the_mission_views(title):
    panels = json.loads(installed(*LAYOUT).read_text())['configById']
    assert any(config.get('title', '').startswith(title) for config in panels.values()), title
