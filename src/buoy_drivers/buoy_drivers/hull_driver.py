"""
hull_driver: hull-status board -> ``hull/{pressure,temperature,humidity,status}``.

On every (re)connection the driver sets the board's streaming rate to ``rate_hz``
(``$HULC,RATE``) and publishes each ``$HULL`` reading. A wet leak contact is an ERROR on
/diagnostics (and ``leak`` in hull/status) for as long as the board reports it.
"""
import time

from buoy_msgs.msg import HullStatus
from buoy_runtime.parameters import floating
from sensor_msgs.msg import FluidPressure, RelativeHumidity, Temperature

from . import diagnostics, driver_base
from .link import reply_of
from .protocols import ascii_line, hull

FAULT_LEAK = 'leak'


class HullDriver(driver_base.SerialDriverNode):
    """Hull-status board -> hull/*."""

    node_name = 'hull_driver'
    device = 'hull'
    default_frame = 'hull_link'
    default_baudrate = 115200
    default_rate_hz = 2.0
    max_rate_hz = hull.MAX_RATE_HZ
    default_timeout = 2.0
    polled = False
    frame_delimiter = b'\n'
    live_parameters = ('pressure_stddev', 'temperature_stddev', 'humidity_stddev')

    device_parameters = (
        floating('pressure_stddev', 50.0,
                 'Standard deviation of the internal pressure, Pa (0 = unknown)', 0.0, 10000.0),
        floating('temperature_stddev', 0.5,
                 'Standard deviation of the temperature, degC (0 = unknown)', 0.0, 10.0),
        floating('humidity_stddev', 0.03,
                 'Standard deviation of the relative humidity, 0..1 (0 = unknown)', 0.0, 1.0),
    )

    def read_device_parameters(self) -> None:
        """Read the variances of pressure (Pa^2), temperature (degC^2) and humidity."""
        self.pressure_variance = self.get_parameter('pressure_stddev').value ** 2
        self.temperature_variance = self.get_parameter('temperature_stddev').value ** 2
        self.humidity_variance = self.get_parameter('humidity_stddev').value ** 2

    def make_parser(self):
        """Return the hull-board line parser."""
        return hull.HullParser()

    def create_interfaces(self) -> list:
        """Create the four hull/* publishers."""
        publisher = self.create_lifecycle_publisher
        self.pressure_publisher = publisher(FluidPressure, 'hull/pressure', 10)
        self.temperature_publisher = publisher(Temperature, 'hull/temperature', 10)
        self.humidity_publisher = publisher(RelativeHumidity, 'hull/humidity', 10)
        self.status_publisher = self.create_lifecycle_publisher(HullStatus, 'hull/status', 10)
        return [self.pressure_publisher, self.temperature_publisher, self.humidity_publisher,
                self.status_publisher]

    def on_connected(self) -> None:
        """Set the board's streaming rate."""
        self.request(hull.encode(hull.SetRate(self.get_parameter('rate_hz').value)), 'rate',
                     reply_of(hull.RateAck, ascii_line.DeviceError),
                     resends=driver_base.SETUP_RESENDS)

    def on_message(self, message, request, stamp) -> None:
        """Publish a reading on the four topics; a wet leak contact is a fault."""
        if isinstance(message, ascii_line.DeviceError):
            self.status.error(diagnostics.ERROR_DEVICE, time.monotonic())
            self.get_logger().warning(f'hull board error {message.code}: {message.reason}',
                                      throttle_duration_sec=5.0)
            return
        if not isinstance(message, hull.HullReading):
            return
        if message.leak:
            self.status.set_fault(FAULT_LEAK, 'LEAK: the hull leak contact is wet')
        else:
            self.status.clear_fault(FAULT_LEAK)
        pressure = FluidPressure(fluid_pressure=message.internal_pressure,
                                 variance=self.pressure_variance)
        temperature = Temperature(temperature=message.temperature,
                                  variance=self.temperature_variance)
        humidity = RelativeHumidity(relative_humidity=message.relative_humidity,
                                    variance=self.humidity_variance)
        status = HullStatus(internal_pressure=message.internal_pressure,
                            temperature=message.temperature,
                            relative_humidity=message.relative_humidity, leak=message.leak)
        for msg in (pressure, temperature, humidity, status):
            msg.header.stamp = stamp
            msg.header.frame_id = self.frame_id
        self.pressure_publisher.publish(pressure)
        self.temperature_publisher.publish(temperature)
        self.humidity_publisher.publish(humidity)
        self.status_publisher.publish(status)


def main(args=None):
    """Run the hull_driver executable."""
    driver_base.main(HullDriver, args)
