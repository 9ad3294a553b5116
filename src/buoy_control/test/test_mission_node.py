"""``ros2 param set`` on the running mission node: rates live and checked, the rest read-only."""
import statistics

from buoy_msgs.msg import MissionState
import pytest
from rcl_interfaces.srv import GetParameters

pytestmark = pytest.mark.slow

NODE = 'from buoy_control.mission_node import main; main()'


def test_the_rates_apply_live_a_bad_pair_and_the_read_only_ones_are_refused(
        processes, python, ros_node, wait_until, call_service, set_parameter):
    mission = processes.start([python, '-c', NODE], name='mission')
    states = []
    ros_node.create_subscription(MissionState, 'mission/state', states.append, 50)
    assert wait_until(lambda: states, timeout=90, spin=ros_node), processes.output(mission)
    getter = ros_node.create_client(GetParameters, 'mission/get_parameters')

    too_fast = set_parameter(ros_node, 'mission', 'state_rate', 20.0)
    assert not too_fast.successful and 'must not exceed control_rate' in too_fast.reason
    read_only = set_parameter(ros_node, 'mission', 'mission_dir', '/elsewhere')
    assert not read_only.successful and 'read-only' in read_only.reason
    applied = set_parameter(ros_node, 'mission', 'state_rate', 10.0)
    assert applied.successful, applied.reason
    values = call_service(ros_node, getter, GetParameters.Request(names=['state_rate']))
    assert values.values[0].double_value == 10.0
    seen = len(states)
    assert wait_until(lambda: len(states) >= seen + 12, timeout=20, spin=ros_node)

    def stamp(state):
        return state.header.stamp.sec + state.header.stamp.nanosec * 1e-9
    recent = states[seen + 1:]
    intervals = [stamp(b) - stamp(a) for a, b in zip(recent, recent[1:])]
    assert statistics.median(intervals) < 0.3, 'mission/state still at 2 Hz'
    assert mission.poll() is None, processes.output(mission)
