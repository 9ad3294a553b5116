"""
What the nodes that own a :class:`~buoy_sim.device_rack.DeviceRack` share (device_emulators.

Plant).

Parameters ``device_dir`` and ``seed``, the ``inject_fault`` service (buoy_msgs/srv/InjectFault)
and removing every pty link when the node is destroyed.
"""

import time

from buoy_msgs.srv import InjectFault
from buoy_runtime.entities import LeanEntities
from buoy_runtime.parameters import declare, integer, text
from rclpy.node import Node

from .device_rack import DeviceRack, DEVICES


class RackNode(LeanEntities, Node):
    """
    A node that runs the five emulated devices.

    Subclasses call :meth:`start_rack` with their values.
    """

    rack = None

    def declare_rack_parameters(self) -> None:
        """Declare ``device_dir`` and ``seed``."""
        declare(
            self,
            (
                text(
                    'device_dir',
                    'runs/devices',
                    'Directory of the device symlinks (created if missing)',
                ),
                integer('seed', 0, "Seed of the emulators' noise", 0, 2**31 - 1),
            ),
        )

    def start_rack(self, values, clock=time.monotonic, speed=1.0, devices=DEVICES) -> DeviceRack:
        """Start ``devices`` measuring ``values`` on ``clock`` (see DeviceRack); offer faults."""
        self.rack = DeviceRack(self.get_parameter('device_dir').value, values, clock=clock,
                               seed=self.get_parameter('seed').value, speed=speed,
                               devices=devices).start()
        self.create_service(InjectFault, 'inject_fault', self.on_inject_fault)
        self.get_logger().info(f'devices ready in {self.rack.device_dir}: '
                               + ', '.join(sorted(self.rack.bridges)))
        return self.rack

    def inject(self, device: str, fault: str, duration: float, value: float) -> str:
        """Inject a fault (see DeviceRack.inject); return what was done; ValueError if bad."""
        return self.rack.inject(device, fault, duration, value)

    def on_inject_fault(self, request, response):
        """Serve ``inject_fault``: inject into one device; a bad request fails with the reason."""
        try:
            response.message = self.inject(
                request.device, request.fault, request.duration, request.value
            )
            response.success = True
            self.get_logger().info(f'fault injected: {response.message}')
        except ValueError as error:
            response.success = False
            response.message = str(error)
            self.get_logger().warning(f'inject_fault refused: {error}')
        return response

    def destroy_node(self):
        """Stop the rack (removing its pty links) before the node goes."""
        if self.rack is not None:
            self.rack.stop()
        return super().destroy_node()
