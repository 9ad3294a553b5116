"""buoy_control.ros_io: the IMU's orientation and rates read in place from its CDR bytes."""
from buoy_control.ros_io import imu_reading
import pytest
from rclpy.serialization import serialize_message
from sensor_msgs.msg import Imu


@pytest.mark.parametrize('frame_id', ['', 'a', 'imu', 'imu_link', 'imu_link_x', 'a' * 23])
def test_the_reading_is_the_messages_orientation_and_rates_whatever_the_frame_ids_length(
        frame_id):
    message = Imu()
    message.header.frame_id = frame_id
    message.header.stamp.sec, message.header.stamp.nanosec = 1234, 567
    q, w = message.orientation, message.angular_velocity
    q.x, q.y, q.z, q.w = 0.1, -0.2, 0.3, 0.927
    w.x, w.y, w.z = 0.01, -0.02, 0.03
    message.orientation_covariance[0] = 99.0          # neighbours that must not leak in
    message.angular_velocity_covariance[0] = 98.0
    message.linear_acceleration.x = 9.81
    assert imu_reading(serialize_message(message)) == (0.1, -0.2, 0.3, 0.927, 0.01, -0.02, 0.03)
