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


def test_a_reading_before_simulation_time_begins_is_not_taken():
    # A node respawned on simulation time hears the drivers before its first /clock: a
    # reading taken "at 0 s" was as old as the simulation at the first check, and a
    # respawned supervisor latched "stale: hull 373.0 s > 10 s" (./buoy chaos, seed 20).
    import rclpy
    from buoy_control.ros_io import SensorInputs
    from buoy_control.sensors import Sensors
    from buoy_msgs.msg import HullStatus, WingState
    from rclpy.parameter import Parameter

    context = rclpy.Context()
    rclpy.init(context=context)
    try:
        for sim_time, taken in ((True, False), (False, True)):
            node = rclpy.create_node('inputs', context=context, parameter_overrides=[
                Parameter('use_sim_time', value=sim_time)])
            sensors = Sensors()
            inputs = SensorInputs(node, sensors)
            callbacks = {s.topic_name.lstrip('/'): s.callback
                         for name, s in inputs.by_sensor.items() if name != 'imu'}
            callbacks['hull/status'](HullStatus(internal_pressure=100000.0))
            callbacks['wing/state'](WingState(angle=1.0, min_angle=-1.5, max_angle=1.5))
            assert (sensors.heard['hull'] is not None) == taken
            assert (sensors.hull_pressure == 100000.0) == taken
            assert (sensors.wing_angle == 1.0) == taken
            node.destroy_node()
    finally:
        rclpy.shutdown(context=context)


def test_depth_and_hull_readings_call_the_urgent_check_and_the_others_do_not():
    # The supervisor checks over-depth and a leak on the reading itself: a leak waited for
    # the next 20 Hz check (23 ms median in the abort_latency benchmark) before.
    import rclpy
    from buoy_control.ros_io import SensorInputs
    from buoy_control.sensors import Sensors
    from buoy_msgs.msg import BallastState, Depth, HullStatus, WingState

    context = rclpy.Context()
    rclpy.init(context=context)
    try:
        node = rclpy.create_node('urgent', context=context)
        sensors, urgent = Sensors(), []
        inputs = SensorInputs(node, sensors, on_urgent=lambda: urgent.append(
            (sensors.leak, sensors.depth)))
        callbacks = {s.topic_name.lstrip('/'): s.callback
                     for name, s in inputs.by_sensor.items() if name != 'imu'}
        callbacks['wing/state'](WingState(angle=1.0, min_angle=-1.5, max_angle=1.5))
        callbacks['ballast/state'](BallastState(min_volume=-5e-4, max_volume=5e-4))
        assert urgent == []
        callbacks['hull/status'](HullStatus(internal_pressure=100000.0, leak=True))
        callbacks['depth'](Depth(depth=9.5))
        assert urgent == [(True, None), (True, 9.5)]     # each reading taken before its check
        node.destroy_node()
    finally:
        rclpy.shutdown(context=context)
