"""config/drivers.yaml lists every parameter of every driver, with values the drivers accept."""
import pathlib

from buoy_drivers.ballast_driver import BallastDriver
from buoy_drivers.depth_driver import DepthDriver
from buoy_drivers.hull_driver import HullDriver
from buoy_drivers.imu_driver import ImuDriver
from buoy_drivers.wing_driver import WingDriver
import pytest
from rclpy.parameter import Parameter
import yaml

CONFIG = pathlib.Path(__file__).resolve().parents[1] / 'config' / 'drivers.yaml'
DRIVERS = (DepthDriver, ImuDriver, HullDriver, WingDriver, BallastDriver)


@pytest.fixture(scope='module')
def config():
    return yaml.safe_load(CONFIG.read_text())


def test_the_file_has_exactly_the_five_drivers(config):
    assert set(config) == {driver.node_name for driver in DRIVERS}


@pytest.mark.parametrize('driver_class', DRIVERS, ids=lambda cls: cls.node_name)
def test_every_declared_parameter_is_in_the_file_and_accepted(driver_class, config, ros_node):
    values = config[driver_class.node_name]['ros__parameters']
    overrides = [Parameter(name, value=value) for name, value in values.items()]
    overrides.append(Parameter('autostart', value=False))   # do not open the port here
    node = driver_class(context=ros_node.context, parameter_overrides=overrides)
    try:
        declared = set(node._parameters) - {
            'use_sim_time',
            'start_type_description_service',
        }  # rclpy's own
        assert declared == set(
            values
        ), f'missing: {declared - set(values)}, unknown: {set(values) - declared}'
        for name, value in values.items():
            if name != 'autostart':
                assert node.get_parameter(name).value == value
        for name in declared:
            assert node.describe_parameter(name).description, f'{name} has no description'
    finally:
        node.destroy_node()
