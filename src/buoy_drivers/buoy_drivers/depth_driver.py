"""
depth_driver: Keller Series 30 pressure transmitter -> ``pressure`` and ``depth``.

Polls channel P1 (absolute pressure, bar) with KELLER bus function 73 at ``rate_hz``
after initialising the transmitter (function 48) on every (re)connection. Publishes
``pressure`` (sensor_msgs/FluidPressure, Pa absolute) and ``depth`` (buoy_msgs/Depth,
m positive down): depth = (p - atmospheric_pressure) / (water_density * gravity).
"""
import time

from buoy_msgs.msg import Depth
from buoy_runtime.parameters import floating, integer
from sensor_msgs.msg import FluidPressure

from . import conversions, diagnostics, driver_base
from .protocols import keller

REQUEST_INIT = 'init'
REQUEST_PRESSURE = 'pressure'


class DepthDriver(driver_base.SerialDriverNode):
    """Keller Series 30 -> pressure, depth."""

    node_name = 'depth_driver'
    device = 'depth'
    default_frame = 'pressure_link'
    default_baudrate = 9600
    default_rate_hz = 10.0
    max_rate_hz = 50.0
    live_parameters = ('atmospheric_pressure', 'water_density', 'gravity', 'pressure_offset',
                       'pressure_stddev')

    device_parameters = (
        integer('address', 1, 'KELLER bus device address (250 = transparent, any device)',
                1, keller.TRANSPARENT_ADDRESS),
        floating('atmospheric_pressure', 101325.0, 'Air pressure at the free surface, Pa',
                 80000.0, 120000.0),
        floating('water_density', 1025.0, 'Density of the water column, kg/m^3', 990.0, 1050.0),
        floating('gravity', conversions.STANDARD_GRAVITY, 'Gravitational acceleration, m/s^2',
                 9.7, 9.9),
        floating('pressure_offset', 0.0, 'Calibration offset added to the measured pressure, Pa',
                 -10000.0, 10000.0),
        floating('pressure_stddev', 100.0, 'Standard deviation of the pressure, Pa (0 = unknown)',
                 0.0, 100000.0),
    )

    def read_device_parameters(self) -> None:
        """Read the bus address, the hydrostatic constants (Pa, kg/m^3, m/s^2) and the variance."""
        value = self.get_parameter
        self.address = value('address').value
        self.atmospheric_pressure = value('atmospheric_pressure').value
        self.water_density = value('water_density').value
        self.gravity = value('gravity').value
        self.pressure_offset = value('pressure_offset').value
        self.pressure_variance = value('pressure_stddev').value ** 2

    def make_parser(self):
        """Return the host-side KELLER bus parser (P1 in bar, PAA 33X 30 bar)."""
        return keller.KellerParser(keller.ROLE_HOST, keller.P1_PAA_33X_30_BAR)

    def create_interfaces(self) -> list:
        """Create the pressure and depth publishers."""
        self.pressure_publisher = self.create_lifecycle_publisher(FluidPressure, 'pressure', 10)
        self.depth_publisher = self.create_lifecycle_publisher(Depth, 'depth', 10)
        return [self.pressure_publisher, self.depth_publisher]

    def on_connected(self) -> None:
        """Initialise the transmitter (function 48)."""
        self.initialised = False
        self._request(keller.InitialiseRequest(self.address), REQUEST_INIT,
                      keller.InitialiseResponse, keller.FUNC_INITIALISE)

    def poll(self) -> None:
        """Read channel P1 (function 73), or initialise again first."""
        if not self.initialised:
            self.on_connected()
            return
        self._request(keller.ReadChannelRequest(self.address, keller.CHANNEL_P1), REQUEST_PRESSURE,
                      keller.ReadChannelResponse, keller.FUNC_READ_CHANNEL_FLOAT)

    def _request(self, packet, kind: str, response_type, function: int) -> None:
        """Send ``packet``; its response, or an exception to its function, answers it."""
        def answers(reply) -> bool:
            if self.address not in (keller.TRANSPARENT_ADDRESS, reply.address):
                return False
            return isinstance(reply, response_type) or (
                isinstance(reply, keller.ExceptionResponse) and reply.function == function)
        self.request(keller.encode(packet), kind, answers)

    def on_message(self, message, request, stamp) -> None:
        """Publish a P1 reading as pressure and depth; track initialisation and errors."""
        now = time.monotonic()
        if isinstance(message, keller.ExceptionResponse):
            self.status.error(diagnostics.ERROR_DEVICE, now)
            if message.code == keller.EXC_NOT_INITIALISED:
                self.initialised = False
            return
        if isinstance(message, keller.InitialiseResponse):
            self.initialised = True
            return
        if not isinstance(message, keller.ReadChannelResponse):
            return
        if message.channel_error(keller.CHANNEL_P1):
            self.status.set_fault('measurement', 'transmitter flags a pressure measuring error')
            return
        self.status.clear_fault('measurement')
        pressure = message.value * keller.PASCAL_PER_BAR + self.pressure_offset
        fluid = FluidPressure(fluid_pressure=pressure, variance=self.pressure_variance)
        fluid.header.stamp = stamp
        fluid.header.frame_id = self.frame_id
        depth = Depth(depth=conversions.depth_from_pressure(
                          pressure, self.atmospheric_pressure, self.water_density, self.gravity),
                      depth_variance=conversions.depth_variance(
                          self.pressure_variance, self.water_density, self.gravity),
                      pressure=pressure)
        depth.header = fluid.header
        self.pressure_publisher.publish(fluid)
        self.depth_publisher.publish(depth)


def main(args=None):
    """Run the depth_driver executable."""
    driver_base.main(DepthDriver, args)
