"""
imu_driver: VectorNav VN-100 -> ``imu/data`` (sensor_msgs/Imu, REP 103 ENU/FLU).

On every (re)connection the driver sets the sensor's asynchronous output to ``$VNYMR``
(register 6 = 14) at ``rate_hz`` (register 7), then converts each YMR line from the
sensor's NED/FRD to ENU/FLU (see buoy_drivers.conversions) and publishes it. Covariances
follow REP 145: diagonal, from the *_stddev parameters (YMR provides all three quantities).
"""
import time

from buoy_runtime.parameters import floating, require
from sensor_msgs.msg import Imu

from . import conversions, diagnostics, driver_base
from .protocols import vn100


class ImuDriver(driver_base.SerialDriverNode):
    """VN-100 -> imu/data."""

    node_name = 'imu_driver'
    device = 'imu'
    default_frame = 'imu_link'
    default_baudrate = 115200
    default_rate_hz = 50.0
    polled = False
    frame_delimiter = b'\n'
    live_parameters = ('orientation_stddev', 'angular_velocity_stddev',
                       'linear_acceleration_stddev')

    device_parameters = (
        floating('orientation_stddev', 0.01,
                 'Standard deviation of roll, pitch and yaw, rad (0 = unknown)', 0.0, 3.2),
        floating('angular_velocity_stddev', 0.001,
                 'Standard deviation of each angular rate, rad/s (0 = unknown)', 0.0, 10.0),
        floating('linear_acceleration_stddev', 0.01,
                 'Standard deviation of each specific-force axis, m/s^2 (0 = unknown)',
                 0.0, 100.0),
    )

    def read_device_parameters(self) -> None:
        """Check rate_hz is a VN-100 output rate; build the REP 145 diagonal covariances."""
        rate = self.get_parameter('rate_hz').value
        rates = ', '.join(str(f) for f in vn100.ASYNC_FREQUENCIES_HZ)
        require(rate in vn100.ASYNC_FREQUENCIES_HZ, 'rate_hz',
                f'= {rate:g} is not a VN-100 output rate; use one of {rates}')
        self.output_rate = int(rate)
        self.orientation_covariance = conversions.diagonal_covariance(
            self.get_parameter('orientation_stddev').value)
        self.angular_velocity_covariance = conversions.diagonal_covariance(
            self.get_parameter('angular_velocity_stddev').value)
        self.linear_acceleration_covariance = conversions.diagonal_covariance(
            self.get_parameter('linear_acceleration_stddev').value)

    def make_parser(self):
        """Return the host-side VN-100 sentence parser."""
        return vn100.Vn100Parser(vn100.ROLE_HOST)

    def create_interfaces(self) -> list:
        """Create the imu/data publisher."""
        self.imu_publisher = self.create_lifecycle_publisher(Imu, 'imu/data', 10)
        return [self.imu_publisher]

    def on_connected(self) -> None:
        """Set the asynchronous output to YMR at the output rate."""
        self._write_register(vn100.REG_ASYNC_OUTPUT_TYPE, vn100.ADOR_YMR, 'output type')
        self._write_register(vn100.REG_ASYNC_OUTPUT_FREQUENCY, self.output_rate, 'output rate')

    def _write_register(self, register: int, value: int, kind: str) -> None:
        """Write ``value`` to ``register``; the reply echoes the register, or is an error."""
        def answers(reply) -> bool:
            return isinstance(reply, vn100.ErrorReply) or (
                isinstance(reply, vn100.RegisterReply) and reply.register == register)
        self.request(vn100.encode(vn100.WriteRegister(register, (str(value),))), kind, answers,
                     resends=driver_base.SETUP_RESENDS)

    def on_message(self, message, request, stamp) -> None:
        """Publish a YMR measurement; count and log an error reply."""
        if isinstance(message, vn100.ErrorReply):
            self.status.error(diagnostics.ERROR_DEVICE, time.monotonic())
            self.get_logger().warning(f'VN-100 error {message.code} ({message.name})'
                                      + (f' to the {request.kind} request' if request else ''),
                                      throttle_duration_sec=5.0)
            return
        if isinstance(message, vn100.YmrMeasurement):
            self.imu_publisher.publish(self.to_imu(message, stamp))

    def to_imu(self, ymr, stamp) -> Imu:
        """Convert a YMR measurement to sensor_msgs/Imu (ENU/FLU, REP 145 covariances)."""
        imu = Imu()
        imu.header.stamp = stamp
        imu.header.frame_id = self.frame_id
        w, x, y, z = conversions.enu_flu_from_ned_frd(ymr.yaw, ymr.pitch, ymr.roll)
        imu.orientation.w, imu.orientation.x, imu.orientation.y, imu.orientation.z = w, x, y, z
        av = conversions.flu_from_frd(ymr.angular_rate)
        imu.angular_velocity.x, imu.angular_velocity.y, imu.angular_velocity.z = av
        la = conversions.flu_from_frd(ymr.acceleration)
        imu.linear_acceleration.x, imu.linear_acceleration.y, imu.linear_acceleration.z = la
        imu.orientation_covariance = self.orientation_covariance
        imu.angular_velocity_covariance = self.angular_velocity_covariance
        imu.linear_acceleration_covariance = self.linear_acceleration_covariance
        return imu


def main(args=None):
    """Run the imu_driver executable."""
    driver_base.main(ImuDriver, args)
