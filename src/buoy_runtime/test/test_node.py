"""buoy_runtime.node: a real node process stops cleanly on a signal, exits 2 on a bad parameter."""
import signal
import textwrap

import pytest
from std_msgs.msg import String

pytestmark = pytest.mark.slow

NODE = textwrap.dedent("""
    import sys
    from rclpy.node import Node
    from std_msgs.msg import String
    from buoy_runtime import node, parameters


    class Talker(Node):
        def __init__(self):
            super().__init__('talker')
            value = parameters.declare(
                self, [parameters.floating('period', 0.05, 'Period, s', 0.01, 1.0)])
            publisher = self.create_publisher(String, 'chatter', 10)
            self.create_timer(value['period'], lambda: publisher.publish(String(data='hello')))

        def on_stop_requested(self):
            print('stop requested', flush=True)

        def destroy_node(self):
            print('destroyed', flush=True)
            return super().destroy_node()


    node.main(Talker, 'talker')
""")


def start(processes, python, *ros_args, executor=None):
    args = [python, '-c', NODE] + (['--ros-args', *ros_args] if ros_args else [])
    env = {'BUOY_EXECUTOR': executor} if executor else {}
    return processes.start(args, name='talker', env=env)


@pytest.mark.parametrize('executor', ['events', 'single'])
@pytest.mark.parametrize('stop_signal', [signal.SIGINT, signal.SIGTERM])
def test_a_stop_signal_ends_the_node_cleanly(processes, python, ros_node, wait_until, stop_signal,
                                             executor):
    received = []
    ros_node.create_subscription(String, 'chatter', received.append, 10)
    process = start(processes, python, executor=executor)
    assert wait_until(lambda: len(received) >= 3, timeout=30, spin=ros_node), \
        processes.output(process)
    process.send_signal(stop_signal)
    assert processes.exit_status(process, 20) == 0
    output = processes.output(process)
    assert 'stop requested' in output and 'destroyed' in output, output
    assert 'Traceback' not in output, output


def test_a_bad_parameter_exits_2_naming_it(processes, python):
    process = start(processes, python, '-p', 'period:=5.0')
    assert processes.exit_status(process, 30) == 2
    output = processes.output(process)
    assert 'talker: bad parameter' in output and 'period' in output, output
    assert 'Traceback' not in output, output


def test_an_unknown_executor_exits_2_naming_the_variable(processes, python):
    process = start(processes, python, executor='multi')
    assert processes.exit_status(process, 30) == 2
    output = processes.output(process)
    assert "BUOY_EXECUTOR='multi' is not one of events, single" in output, output
