"""
What one run is made of, read from the files the ROS graph reads (no ROS).

The mission and safety nodes' parameters come from ``buoy_control/config/control.yaml``, the
drivers' from ``buoy_drivers/config/drivers.yaml`` and the plant node's step rate from
``buoy_sim/config/plant.yaml``, each overlaid key by key by a user file as ``--params-file``
would. The mission is validated and planned as the mission node does it, with the physics
its ``plant_params`` name. The slow parts (the plan's physics, a mission and its plan) are
kept per process: a campaign flies many runs of few missions.
"""
import math
import os

from buoy_model import params

ROS_PARAMETERS = 'ros__parameters'
_PHYSICS = {}
_MISSIONS = {}


class ConfigurationError(ValueError):
    """A parameters file or a mission the engine cannot fly, with the file and key named."""


def share_file(package, *parts):
    """Return the path of a file installed in ``package``'s share directory."""
    from ament_index_python.packages import get_package_share_directory
    return os.path.join(get_package_share_directory(package), *parts)


def read_mapping(path, expected):
    """Return the YAML mapping in ``path``; a ConfigurationError names the file and why."""
    try:
        return params.read_mapping(path, expected)
    except params.ParameterError as error:
        raise ConfigurationError(str(error)) from error


def _read_nodes(path):
    data = read_mapping(path, 'not a ROS 2 parameters file (a mapping of nodes)')
    nodes = {}
    for node, body in data.items():
        block = body.get(ROS_PARAMETERS) if isinstance(body, dict) else None
        if not isinstance(block, dict):
            raise ConfigurationError(f'{path}: node {node!r} has no {ROS_PARAMETERS} mapping')
        nodes[str(node).lstrip('/')] = block
    return nodes


def node_parameters(package, file_name, user_path=None):
    """
    ``{node: {parameter: value}}`` of a package's shipped parameters file, then ``user_path``.

    The shipped file lists every parameter of its nodes with its default; the user file may
    name only the ones to change, and an unknown node or parameter in it is an error.
    """
    shipped = _read_nodes(share_file(package, 'config', file_name))
    if user_path is None:
        return shipped
    for node, block in _read_nodes(user_path).items():
        if node not in shipped:
            raise ConfigurationError(f'{user_path}: unknown node {node!r}; known: '
                                     f'{", ".join(sorted(shipped))}')
        for key, value in block.items():
            if key not in shipped[node]:
                raise ConfigurationError(f'{user_path}: unknown parameter {node}.{key}; '
                                         f'known: {", ".join(sorted(shipped[node]))}')
            shipped[node][key] = value
    return shipped


def plant_node_parameters():
    """Return the plant node's own parameters (step_rate, initial_depth, ...)."""
    block = node_parameters('buoy_sim', 'plant.yaml')['plant']
    return {key: value for key, value in block.items() if not isinstance(value, dict)}


def physics_for(plant_params):
    """Return the mission node's planning physics for ``plant_params`` ('': defaults)."""
    if plant_params not in _PHYSICS:
        from buoy_control.plan import Physics
        dynamics = None
        if plant_params:
            from buoy_model import Dynamics, load_parameters
            dynamics = Dynamics(load_parameters(plant_params))
        _PHYSICS[plant_params] = Physics(dynamics)
    return _PHYSICS[plant_params]


def mission_and_plan(path, plant_params):
    """
    (text, Mission, Plan) of a mission file, validated and planned as the mission node does.

    Raises :class:`buoy_control.mission.MissionError` (file, line, key) for a bad file.
    """
    from buoy_control.mission import load_mission, MissionError, Problem
    from buoy_control.plan import make_plan
    try:
        with open(path, encoding='utf-8') as stream:
            text = stream.read()
    except OSError as error:
        raise MissionError(path, [Problem(1, '', f'cannot read: {error.strerror}')]) from error
    key = (os.path.abspath(path), text, plant_params)
    if key not in _MISSIONS:
        physics = physics_for(plant_params)
        mission = load_mission(text, path, physics)
        _MISSIONS[key] = (text, mission, make_plan(mission, physics))
    return _MISSIONS[key]


def period(rate, name):
    """Return 1 / ``rate`` s, or ConfigurationError naming the parameter."""
    if not (isinstance(rate, (int, float)) and math.isfinite(rate) and rate > 0):
        raise ConfigurationError(f'{name} must be a positive rate in Hz, got {rate!r}')
    return 1.0 / rate
