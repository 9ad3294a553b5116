"""
buoy_bringup's launch file (launch/graph.launch.py): which launch_ros action starts each node.

launch and launch_ros come with a system ROS 2 Jazzy, not with the PyPI wheels: where they do
not import, the tests that evaluate the launch description are skipped. The check that every
package the launch file starts by name is an exec_depend needs neither.
"""
import ast
import importlib.util
import pathlib
import xml.etree.ElementTree as ElementTree

import pytest

REPO = pathlib.Path(__file__).resolve().parents[1]
LAUNCH_FILE = REPO / 'src/buoy_bringup/launch/graph.launch.py'


def test_every_package_the_launch_file_starts_by_name_is_an_exec_depend():
    started = {keyword.value.value for node in ast.walk(ast.parse(LAUNCH_FILE.read_text()))
               if isinstance(node, ast.Call) for keyword in node.keywords
               if keyword.arg == 'package' and isinstance(keyword.value, ast.Constant)}
    root = ElementTree.parse(REPO / 'src/buoy_bringup/package.xml').getroot()
    declared = {element.text for tag in ('depend', 'exec_depend') for element in root.iter(tag)}
    assert 'diagnostic_aggregator' in started
    assert started <= declared, started - declared


def graph_actions(graph, aggregator='true'):
    """Return the launch context and the actions the launch file makes for ``graph``."""
    launch = pytest.importorskip('launch', reason='launch comes with a system ROS 2 Jazzy')
    pytest.importorskip('launch_ros', reason='launch_ros comes with a system ROS 2 Jazzy')
    spec = importlib.util.spec_from_file_location('graph_launch', LAUNCH_FILE)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    description = module.generate_launch_description()
    context = launch.LaunchContext()
    context.launch_configurations.update({'graph': graph, 'aggregator': aggregator})
    opaque, = (entity for entity in description.entities
               if isinstance(entity, launch.actions.OpaqueFunction))
    return context, opaque.execute(context)


@pytest.mark.parametrize('graph', ['sim', 'hil', 'vehicle'])
def test_the_drivers_start_as_lifecycle_nodes_and_the_other_nodes_as_nodes(graph):
    context, actions = graph_actions(graph)
    from launch_ros.actions import LifecycleNode, Node
    nodes = [action for action in actions if isinstance(action, Node)]
    drivers = {node.node_executable for node in nodes if node.node_package == 'buoy_drivers'}
    assert drivers >= {'wing_driver', 'ballast_driver'}
    for node in nodes:
        assert isinstance(node, LifecycleNode) == (node.node_package == 'buoy_drivers'), (
            node.node_package, node.node_executable)


@pytest.mark.parametrize('aggregator, started', [('true', True), ('false', False)])
def test_the_aggregator_runs_beside_the_graph_unless_turned_off(aggregator, started):
    context, actions = graph_actions('vehicle', aggregator)
    from launch_ros.actions import Node
    aggregators = [action for action in actions if isinstance(action, Node)
                   and action.node_package == 'diagnostic_aggregator']
    assert len(aggregators) == 1
    assert aggregators[0].condition.evaluate(context) is started
