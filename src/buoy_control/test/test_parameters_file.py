"""config/control.yaml lists every parameter of the mission and safety nodes at its default."""
import pathlib

from buoy_control import mission_node, safety_node
import pytest
import yaml

CONFIG = pathlib.Path(__file__).resolve().parents[1] / 'config' / 'control.yaml'
NODES = {'mission': mission_node.PARAMETERS, 'safety': safety_node.PARAMETERS}


@pytest.fixture(scope='module')
def config():
    return yaml.safe_load(CONFIG.read_text())


def test_the_file_has_exactly_the_two_nodes(config):
    assert set(config) == set(NODES)


@pytest.mark.parametrize('name', sorted(NODES))
def test_every_declared_parameter_is_in_the_file_at_its_default(name, config):
    values = config[name]['ros__parameters']
    defaults = {spec.name: spec.default for spec in NODES[name]}
    assert set(values) == set(defaults), \
        f'missing: {set(defaults) - set(values)}, unknown: {set(values) - set(defaults)}'
    for key, default in defaults.items():
        assert type(values[key]) is type(default) and values[key] == default, (key, values[key])
