"""``ros2 param set`` on a running driver: applied at once or refused with the reason (DDS)."""
import os

from buoy_drivers.protocols import hull
from buoy_msgs.msg import HullStatus
from lifecycle_msgs.msg import Transition
import pytest
from rcl_interfaces.srv import GetParameters, SetParameters
from rclpy.parameter import Parameter

pytestmark = pytest.mark.slow

DRIVER = 'from buoy_drivers.hull_driver import main; main()'
READING = hull.encode(hull.HullReading(101000.0, 21.5, 0.4, False))


@pytest.fixture
def board(tmp_path):
    """Open a real pty behind ``<tmp>/hull``; the test writes the board's lines to its master."""
    master, slave = os.openpty()
    link = tmp_path / 'hull'
    os.symlink(os.ttyname(slave), link)
    os.close(slave)
    yield master, str(link)
    os.close(master)


def test_live_parameters_apply_and_the_others_are_refused_with_the_reason(
        board, processes, python, ros_node, wait_until, call_service, change_state):
    master, port = board
    driver = processes.start([python, '-c', DRIVER, '--ros-args', '-p', f'port:={port}',
                              '-p', 'rate_hz:=5.0'], name='hull_driver')
    statuses = []
    ros_node.create_subscription(HullStatus, 'hull/status', statuses.append, 10)
    setter = ros_node.create_client(SetParameters, 'hull_driver/set_parameters')
    getter = ros_node.create_client(GetParameters, 'hull_driver/get_parameters')
    assert wait_until(lambda: setter.service_is_ready() and getter.service_is_ready(),
                      timeout=30, spin=ros_node), processes.output(driver)

    def frames_of(frame_id):
        os.write(master, READING)        # the board streams while the test waits
        return statuses and statuses[-1].header.frame_id == frame_id
    assert wait_until(lambda: frames_of('hull_link'), timeout=30, spin=ros_node), \
        processes.output(driver)

    def set_parameters(**values):
        request = SetParameters.Request(
            parameters=[Parameter(k, value=v).to_parameter_msg() for k, v in values.items()])
        reply = call_service(ros_node, setter, request, timeout=20)
        assert reply is not None, 'set_parameters: no answer'
        return reply.results[0]

    applied = set_parameters(frame_id='hull_frame')
    assert applied.successful, applied.reason
    assert wait_until(lambda: frames_of('hull_frame'), timeout=10, spin=ros_node), \
        'a live parameter takes effect at once'

    refused = set_parameters(baudrate=9600)
    assert not refused.successful
    assert 'baudrate cannot change while the driver is configured' in refused.reason
    read_only = set_parameters(autostart=False)
    assert not read_only.successful and 'read-only' in read_only.reason
    out_of_range = set_parameters(rate_hz=1000.0)
    assert not out_of_range.successful
    values = call_service(ros_node, getter, GetParameters.Request(names=['baudrate', 'autostart']))
    assert values is not None, 'get_parameters: no answer'
    assert [v.integer_value for v in values.values[:1]] == [115200]
    assert values.values[1].bool_value is True, 'nothing refused was stored'

    for transition in (Transition.TRANSITION_DEACTIVATE, Transition.TRANSITION_CLEANUP):
        assert change_state(ros_node, 'hull_driver', transition, timeout=20)
    unconfigured = set_parameters(baudrate=9600)
    assert unconfigured.successful, 'unconfigured, every change is kept for the next configure'
    assert driver.poll() is None
