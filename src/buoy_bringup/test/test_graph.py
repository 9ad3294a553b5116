"""Graph files: validation errors name the file, the node and the field."""
import pathlib

from buoy_bringup.graph import GraphError, load_graph, parse_graph
import pytest
import yaml


def write(tmp_path, document) -> pathlib.Path:
    path = tmp_path / 'graph.yaml'
    path.write_text(document if isinstance(document, str) else yaml.safe_dump(document))
    return path


def node(**fields):
    base = {'name': 'depth_driver', 'package': 'buoy_drivers', 'executable': 'depth_driver'}
    base.update(fields)
    return base


def test_a_valid_graph_resolves_substitutions(tmp_path, monkeypatch):
    monkeypatch.setenv('BUOY_TEST_PORT', '/dev/ttyX')
    params = tmp_path / 'params.yaml'
    params.write_text('{}')
    path = write(
        tmp_path,
        {
            'namespace': 'buoy',
            'nodes': [
                node(
                    parameters=[
                        str(params),
                        {'port': '$(env BUOY_TEST_PORT)', 'rate': '$(env BUOY_UNSET_VAR 5)'},
                    ],
                    remappings={'depth': 'depth_raw'},
                    respawn=True,
                    respawn_delay=0.5,
                )
            ],
        },
    )
    graph = load_graph(str(path))
    spec = graph.nodes[0]
    assert spec.full_name == '/buoy/depth_driver'
    assert spec.parameter_files == (str(params),)
    assert dict(spec.parameter_values) == {'port': '/dev/ttyX', 'rate': '5'}
    assert spec.remappings == (('depth', 'depth_raw'),)
    assert spec.respawn and spec.respawn_delay == 0.5 and not spec.required


@pytest.mark.parametrize('bad_node, field', [
    (node(name='2bad'), 'name'),
    (node(package=None), 'package'),
    (node(respawn_delay='soon'), 'respawn_delay'),
    (node(respawn='yes'), 'respawn'),
    (node(required=True, respawn=True), 'required'),
    (node(remappings=['a:=b']), 'remappings'),
    (node(parameters=['no/such/file.yaml']), 'parameters'),
    (node(parameters=[{'port': '$(env BUOY_SURELY_UNSET_VARIABLE)'}]), 'parameters'),
    (node(colour='red'), 'colour'),
    (node(namespace='bad name'), 'namespace'),
    (node(enabled='$(env BUOY_SURELY_UNSET_VARIABLE)'), 'enabled'),
    (node(enabled='maybe'), 'enabled'),
])
def test_a_malformed_node_names_file_node_and_field(tmp_path, bad_node, field):
    path = write(tmp_path, {'nodes': [node(name='ok_node'), bad_node]})
    with pytest.raises(GraphError) as error:
        load_graph(str(path))
    message = str(error.value)
    assert str(path) in message
    assert f"'{field}'" in message
    assert f"node '{bad_node['name']}'" in message


def test_a_node_enabled_false_is_checked_but_not_started(tmp_path, monkeypatch):
    document = {'nodes': [node(), node(name='bridge', enabled='$(env BUOY_TEST_BRIDGE false)')]}
    path = write(tmp_path, document)
    assert [spec.name for spec in load_graph(str(path)).nodes] == ['depth_driver']
    monkeypatch.setenv('BUOY_TEST_BRIDGE', 'true')
    assert [spec.name for spec in load_graph(str(path)).nodes] == ['depth_driver', 'bridge']
    document['nodes'][1].update(enabled=False, parameters=['no/such/file.yaml'])
    with pytest.raises(GraphError, match="node 'bridge': field 'parameters'"):
        load_graph(str(write(tmp_path, document)))


def test_graph_level_errors(tmp_path):
    with pytest.raises(GraphError, match='not valid YAML'):
        load_graph(str(write(tmp_path, 'nodes: [\n')))
    with pytest.raises(GraphError, match='"nodes"'):
        load_graph(str(write(tmp_path, {'nodes': []})))
    with pytest.raises(GraphError, match="field 'grace_period'"):
        load_graph(str(write(tmp_path, {'grace_period': -1, 'nodes': [node()]})))
    with pytest.raises(GraphError, match='used twice'):
        parse_graph({'nodes': [node(), node()]}, pathlib.Path('g.yaml'))
    with pytest.raises(GraphError, match='no such graph file'):
        load_graph(str(tmp_path / 'missing.yaml'))


def test_installed_graphs_are_valid():
    from buoy_bringup.graph import package_share
    graphs = sorted((package_share('buoy_bringup') / 'graphs').glob('*.yaml'))
    assert graphs, 'buoy_bringup installs no graph'
    for path in graphs:
        assert load_graph(path.stem).nodes
