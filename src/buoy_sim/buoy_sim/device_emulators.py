"""
device_emulators: the buoy's five serial devices on ptys, and the ``inject_fault`` service.

A thin node around :class:`buoy_sim.device_rack.DeviceRack`: the devices appear as
symlinks ``<device_dir>/{depth,imu,hull,wing,ballast}`` for the drivers' ``port``
parameters, measure a scripted :class:`~buoy_sim.device_rack.DiveProfile`, and take faults
from ``inject_fault`` (buoy_msgs/srv/InjectFault). On shutdown every pty and link is removed.
The ``plant`` node (plant_node.py) runs the same devices driven by the dynamics instead.
"""
import math

from buoy_runtime import node
from buoy_runtime.parameters import declare, floating

from .device_rack import DiveProfile
from .rack_node import RackNode


class DeviceEmulators(RackNode):
    """The device_emulators node: the five devices measuring a scripted dive."""

    def __init__(self, **kwargs):
        super().__init__('device_emulators', **kwargs)
        self.declare_rack_parameters()
        value = declare(
            self,
            (
                floating('max_depth', 5.0, 'Deepest point of the scripted dive, m', 0.0, 100.0),
                floating(
                    'period', 120.0, 'Duration of one scripted dive and climb, s', 1.0, 86400.0
                ),
                floating(
                    'pitch_amplitude',
                    math.radians(10.0),
                    'Largest scripted pitch, rad (nose-down diving, nose-up climbing)',
                    0.0,
                    math.pi / 2,
                ),
            ),
        )
        self.start_rack(DiveProfile(max_depth=value['max_depth'], period=value['period'],
                                    pitch_amplitude=value['pitch_amplitude']))


def main(args=None):
    """Run the device_emulators executable."""
    node.main(DeviceEmulators, 'device_emulators', args)
