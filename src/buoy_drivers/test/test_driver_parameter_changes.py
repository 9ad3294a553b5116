"""``ros2 param set`` on a running driver: applied at once or refused with the reason (DDS)."""
import os

from buoy_drivers.protocols import hull
from buoy_msgs.msg import HullStatus
from lifecycle_msgs.msg import Transition
from lifecycle_msgs.srv import ChangeState
import pytest
from rclpy.parameter import Parameter
from rclpy.parameter_client import AsyncParameterClient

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


def call(node, wait_until, future, what):
    assert wait_until(future.done, timeout=20, spin=node), f'{what}: no answer'
    return future.result()


def test_live_parameters_apply_and_the_others_are_refused_with_the_reason(
        board, processes, python, ros_node, wait_until):
    master, port = board
    driver = processes.start([python, '-c', DRIVER, '--ros-args', '-p', f'port:={port}',
                              '-p', 'rate_hz:=5.0'], name='hull_driver')
    statuses = []
    ros_node.create_subscription(HullStatus, 'hull/status', statuses.append, 10)
    client = AsyncParameterClient(ros_node, 'hull_driver')
    assert wait_until(lambda: client.services_are_ready(), timeout=30, spin=ros_node), \
        processes.output(driver)

    def frames_of(frame_id):
        os.write(master, READING)        # the board streams while the test waits
        return statuses and statuses[-1].header.frame_id == frame_id
    assert wait_until(lambda: frames_of('hull_link'), timeout=30, spin=ros_node), \
        processes.output(driver)

    def set_parameters(**values):
        future = client.set_parameters([Parameter(k, value=v) for k, v in values.items()])
        return call(ros_node, wait_until, future, 'set_parameters').results[0]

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
    values = call(ros_node, wait_until, client.get_parameters(['baudrate', 'autostart']), 'get')
    assert [v.integer_value for v in values.values[:1]] == [115200]
    assert values.values[1].bool_value is True, 'nothing refused was stored'

    change = ros_node.create_client(ChangeState, 'hull_driver/change_state')
    for transition in (Transition.TRANSITION_DEACTIVATE, Transition.TRANSITION_CLEANUP):
        assert wait_until(change.service_is_ready, timeout=20, spin=ros_node)
        result = call(ros_node, wait_until, change.call_async(
            ChangeState.Request(transition=Transition(id=transition))), 'change_state')
        assert result.success
    unconfigured = set_parameters(baudrate=9600)
    assert unconfigured.successful, 'unconfigured, every change is kept for the next configure'
    assert driver.poll() is None
