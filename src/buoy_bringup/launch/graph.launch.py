"""
Start a node graph with ros2 launch: ``ros2 launch buoy_bringup graph.launch.py graph:=sim``.

It reads the same graph files as ``./buoy up`` (buoy_bringup.graph), so both start the
same nodes with the same parameters, remappings and restart rules. The drivers start as
launch_ros LifecycleNodes (``ros2 lifecycle`` and launch's lifecycle events work on them), and
diagnostic_aggregator beside the graph unless ``aggregator:=false``.
"""
from typing import List

from buoy_bringup.graph import load_graph, package_share
from buoy_runtime.dds import apply_network_mode
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument, OpaqueFunction, SetLaunchConfiguration, Shutdown
from launch.conditions import IfCondition
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import LifecycleNode, Node
from launch_ros.parameter_descriptions import ParameterValue

# Every node of these packages is an rclpy LifecycleNode (buoy_drivers.driver_base); it
# configures and activates itself (its ``autostart``), launch only follows its transitions.
LIFECYCLE_PACKAGES = ('buoy_drivers',)


def _literal(value):
    """
    Return a graph file's parameter value in a form launch_ros passes on unchanged.

    launch_ros reads a plain str as YAML (`123` would become an int, `true` a bool), so
    strings and lists of strings go as typed ParameterValues.
    """
    if isinstance(value, str):
        return ParameterValue(value, value_type=str)
    if isinstance(value, (list, tuple)) and value and all(isinstance(v, str) for v in value):
        return ParameterValue(list(value), value_type=List[str])
    return value


def _graph_nodes(context):
    graph = load_graph(LaunchConfiguration('graph').perform(context))
    actions = [SetLaunchConfiguration('sigterm_timeout', str(graph.grace_period))]
    for spec in graph.nodes:
        node_class = LifecycleNode if spec.package in LIFECYCLE_PACKAGES else Node
        actions.append(
            node_class(
                package=spec.package,
                executable=spec.executable,
                name=spec.name,
                namespace=spec.namespace,
                parameters=[
                    *spec.parameter_files,
                    {name: _literal(value) for name, value in spec.parameter_values},
                    {'use_sim_time': spec.use_sim_time},
                ],
                remappings=list(spec.remappings),
                arguments=list(spec.arguments),
                respawn=spec.respawn,
                respawn_delay=spec.respawn_delay,
                on_exit=(
                    Shutdown(reason=f'required node {spec.full_name} exited')
                    if spec.required
                    else None
                ),
                output='screen',
                emulate_tty=True,
            )
        )
    actions.append(
        Node(
            package='diagnostic_aggregator',
            executable='aggregator_node',
            name='analyzers',
            parameters=[str(package_share('buoy_bringup') / 'config/diagnostics_aggregator.yaml')],
            condition=IfCondition(LaunchConfiguration('aggregator')),
            output='screen',
        )
    )
    return actions


def generate_launch_description():
    """Return the launch description of the graph named by the ``graph`` argument."""
    apply_network_mode()   # BUOY_DDS: DDS on loopback unless multihost (docs/network.md)
    return LaunchDescription(
        [
            DeclareLaunchArgument(
                'graph',
                default_value='sim',
                description='a graph installed by buoy_bringup (sim, vehicle) or a YAML file path',
            ),
            DeclareLaunchArgument(
                'aggregator',
                default_value='true',
                description='start diagnostic_aggregator on /diagnostics (/diagnostics_agg)',
            ),
            OpaqueFunction(function=_graph_nodes),
        ]
    )
