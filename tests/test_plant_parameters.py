"""The plant's configuration is a ROS 2 parameters file: --params-file, get, set, clear errors."""
from pathlib import Path

from ament_index_python.packages import get_package_share_directory
from buoy_model import load_parameters
from buoy_model.params import default_parameter_file
from buoy_sim.plant_node import NODE_PARAMETERS
import pytest
from rcl_interfaces.msg import Parameter, ParameterType, ParameterValue
from rcl_interfaces.srv import GetParameters, SetParameters
import yaml

pytestmark = pytest.mark.slow

PLANT_FILE = Path(get_package_share_directory('buoy_sim')) / 'config' / 'plant.yaml'


def start_plant(processes, python, tmp_path, user_file):
    """Start the plant with the package's parameters file, then ``user_file``."""
    path = tmp_path / 'mine.yaml'
    path.write_text(user_file)
    return processes.start([python, '-m', 'buoy_bringup.executables', 'buoy_sim', 'plant',
                            '--ros-args', '--params-file', str(PLANT_FILE),
                            '--params-file', str(path), '-p', f'device_dir:={tmp_path / "dev"}'],
                           name='plant')


def test_the_shipped_files_hold_the_node_defaults_and_the_model():
    node_block = yaml.safe_load(PLANT_FILE.read_text())['plant']['ros__parameters']
    for spec in NODE_PARAMETERS:
        assert node_block[spec.name] == spec.default, spec.name
    model_block = yaml.safe_load(default_parameter_file().read_text())['/**']['ros__parameters']
    assert load_parameters()['vehicle.mass'] == model_block['vehicle']['mass']


@pytest.mark.parametrize('user_file, words', [
    ('plant:\n  ros__parameters:\n    vehicle:\n      mass: 2000.0\n',
     ['vehicle.mass', 'out of range', '1000']),
    ('plant:\n  ros__parameters:\n    wing:\n      chord: 1.5\n', ['wing.chord', 'vehicle.span']),
    ('plant:\n  ros__parameters:\n    hydrodynamics:\n      model: cfd\n',
     ['hydrodynamics.model', 'quasi_steady, table']),
    ('plant:\n  ros__parameters:\n    speed: 500.0\n', ['speed', 'out of range']),
])
def test_a_bad_value_in_a_params_file_stops_the_plant_naming_the_key(
        tmp_path, processes, python, wait_until, user_file, words):
    plant = start_plant(processes, python, tmp_path, user_file)
    assert wait_until(lambda: plant.poll() is not None, timeout=60)
    output = processes.output(plant)
    assert plant.returncode == 2, output
    for word in words:
        assert word in output, (word, output)


def test_params_file_values_are_the_nodes_parameters_and_read_only(
        tmp_path, processes, python, ros_node, wait_until, call_service):
    user_file = 'plant:\n  ros__parameters:\n    speed: 2.0\n    wing:\n      chord: 0.12\n'
    plant = start_plant(processes, python, tmp_path, user_file)
    get = ros_node.create_client(GetParameters, '/plant/get_parameters')
    reply = call_service(ros_node, get, GetParameters.Request(
        names=['wing.chord', 'speed', 'vehicle.mass']), timeout=60)
    assert reply is not None, processes.output(plant)
    values = [value.double_value for value in reply.values]
    assert values == [0.12, 2.0, 14.7]
    set_ = ros_node.create_client(SetParameters, '/plant/set_parameters')
    change = Parameter(name='speed', value=ParameterValue(type=ParameterType.PARAMETER_DOUBLE,
                                                          double_value=5.0))
    reply = call_service(ros_node, set_, SetParameters.Request(parameters=[change]))
    assert reply is not None, '/plant/set_parameters did not answer'
    result = reply.results[0]
    assert not result.successful and 'read-only' in result.reason
    assert processes.stop(plant) == 0, processes.output(plant)
