"""
The sim graph end to end: the plant and its devices on ptys, the five drivers, the recorder.

One launcher.
"""

import math
import pathlib
import signal
import sys

from buoy_msgs.msg import BallastCommand, WingCommand, WingState
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
import pytest
from rosbags.highlevel import AnyReader

pytestmark = pytest.mark.slow
DRIVERS = ('depth_driver', 'imu_driver', 'hull_driver', 'wing_driver', 'ballast_driver')
DRIVER_TOPICS = (
    '/pressure',
    '/depth',
    '/imu/data',
    '/hull/pressure',
    '/hull/temperature',
    '/hull/humidity',
    '/hull/status',
    '/wing/state',
    '/joint_states',
    '/ballast/state',
    '/diagnostics',
    '/plant/state',
    '/plant/odometry',
)


def test_sim_graph_runs_commands_reach_the_devices_and_everything_is_recorded(
        tmp_path, processes, ros_node, wait_until):
    bag = tmp_path / 'bag'
    up = processes.start([sys.executable, '-m', 'buoy_bringup.launcher', 'sim'], name='up',
                         env={'BUOY_DEVICE_DIR': str(tmp_path / 'devices'), 'BUOY_BAG': str(bag)})
    levels = {}

    def on_diagnostics(message):
        for status in message.status:
            levels[status.name.split(':')[0]] = status.level

    ros_node.create_subscription(DiagnosticArray, '/diagnostics', on_diagnostics, 50)

    def everyone_ok():
        return all(levels.get(name) == DiagnosticStatus.OK for name in DRIVERS)
    assert wait_until(everyone_ok, timeout=60, spin=ros_node), (
        levels,
        processes.output(up)[-3000:],
    )
    assert wait_until(lambda: 'frames' in ros_node.get_node_names(), timeout=15,
                      spin=ros_node), processes.output(up)[-3000:]

    wing_states = []
    ros_node.create_subscription(WingState, 'wing/state', wing_states.append, 10)
    wing = ros_node.create_publisher(WingCommand, 'wing/command', 10)
    ballast = ros_node.create_publisher(BallastCommand, 'ballast/command', 10)
    # the driver and the recorder (which finds new topics within its discovery period)
    listening = (
        lambda: wing.get_subscription_count() == 2 and ballast.get_subscription_count() == 2
    )  # noqa: E731
    assert wait_until(listening, timeout=15, spin=ros_node)
    wing.publish(WingCommand(angle=math.radians(30.0), max_rate=math.radians(60.0)))
    ballast.publish(BallastCommand(target_volume=20e-6))

    def reached():
        return wing_states and abs(wing_states[-1].angle - math.radians(30.0)) < math.radians(1.0)
    assert wait_until(reached, timeout=15, spin=ros_node), wing_states[-1:] or 'no wing state'

    # Stop only once the recorder has written every topic: it finds topics periodically and
    # DDS matching can take seconds, so a fast run could otherwise stop before it caught up.
    written = {}

    def on_counts(message):
        written.update(
            {
                status.name: int(next(v.value for v in status.values if v.key == 'written'))
                for status in message.status
            }
        )

    ros_node.create_subscription(DiagnosticArray, 'recorder/counts', on_counts, 10)
    assert wait_until(
        lambda: all(written.get(topic, 0) > 0 for topic in DRIVER_TOPICS),
        timeout=20,
        spin=ros_node,
    ), [topic for topic in DRIVER_TOPICS if not written.get(topic)]

    up.send_signal(signal.SIGINT)
    assert processes.exit_status(up, 30) == 0, processes.output(up)[-3000:]
    assert not any(pathlib.Path(tmp_path / 'devices').glob('*')), 'device links left behind'

    with AnyReader([bag]) as reader:
        counts = {connection.topic: connection.msgcount for connection in reader.connections}
        commands = [
            reader.deserialize(raw, connection.msgtype).angle
            for connection, _, raw in reader.messages()
            if connection.topic == '/wing/command'
        ]
    assert all(counts.get(topic, 0) > 0 for topic in DRIVER_TOPICS), [
        t for t in DRIVER_TOPICS if not counts.get(t)
    ]
    assert commands == [math.radians(30.0)]
