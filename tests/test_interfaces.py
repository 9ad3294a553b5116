"""buoy_msgs between two separate processes over real DDS."""
import sys

from buoy_msgs.msg import WingState
from buoy_msgs.srv import StartMission

PEER = r"""
from buoy_msgs.msg import WingState
from buoy_msgs.srv import StartMission
from buoy_runtime.node import main
import rclpy


def start(request, response):
    response.success = request.mission_yaml.startswith('name:')
    response.mission_name = request.mission_yaml.split(':', 1)[1].strip()
    response.message = f'accepted {len(request.mission_yaml)} bytes'
    return response


def make_node():
    node = rclpy.create_node('interface_peer')
    publisher = node.create_publisher(WingState, 'wing/state', 10)

    def tick():
        message = WingState(angle=0.5, target=0.75, moving=True, torque_enabled=True,
                            hardware_error=WingState.HW_ERROR_OVERLOAD)
        message.header.stamp = node.get_clock().now().to_msg()
        message.header.frame_id = 'wing_link'
        publisher.publish(message)

    node.create_service(StartMission, 'mission/start', start)
    node.create_timer(0.05, tick)
    return node


main(make_node, 'interface_peer')   # the project's one node runtime: a clean stop on SIGINT
"""


def test_custom_message_and_service_cross_processes(
        processes, ros_node, wait_until, call_service):
    peer = processes.start([sys.executable, '-c', PEER], name='peer')
    received = []
    ros_node.create_subscription(WingState, 'wing/state', received.append, 10)
    assert wait_until(lambda: received, timeout=20, spin=ros_node), processes.output(peer)
    state = received[-1]
    assert (state.angle, state.target, state.moving, state.torque_enabled) == (
        0.5,
        0.75,
        True,
        True,
    )
    assert state.hardware_error == WingState.HW_ERROR_OVERLOAD == 32
    assert state.header.frame_id == 'wing_link' and state.header.stamp.sec > 0

    client = ros_node.create_client(StartMission, 'mission/start')
    response = call_service(ros_node, client, StartMission.Request(mission_yaml='name: tank_test'),
                            timeout=20)
    assert response is not None, 'mission/start did not answer'
    assert response.success and response.mission_name == 'tank_test'
    assert response.message == 'accepted 15 bytes'
    assert processes.stop(peer) == 0, processes.output(peer)
