"""
The two ends of the network-surface test, each run inside a network namespace of its own.

``intruder ANGLE``: a ROS 2 node on another host (as the test configures its environment) that
reports, one JSON line per change, the nodes and topics it discovers and how many
subscribers its ``wing/command`` publisher matched, while it publishes wing commands.
``watch``: on the vehicle, prints one JSON line per new wing target of ``wing/state``.
"""
import json
import sys

from buoy_msgs.msg import WingCommand, WingState
import rclpy
from rclpy.executors import ExternalShutdownException

COMMAND_PERIOD = 0.1   # s, between the intruder's commands


def _print(record):
    print(json.dumps(record, sort_keys=True), flush=True)


def intrude(node, angle):
    """Publish wing commands of ``angle`` (rad); report what the node discovers; until stopped."""
    publisher = node.create_publisher(WingCommand, 'wing/command', 10)
    last = None
    while rclpy.ok():
        publisher.publish(WingCommand(angle=angle))
        seen = {
            'nodes': sorted(f'{namespace.rstrip("/")}/{name}'
                            for name, namespace in node.get_node_names_and_namespaces()
                            if name != node.get_name()),
            'topics': sorted(name for name, _ in node.get_topic_names_and_types()),
            'wing_command_subscribers': publisher.get_subscription_count(),
        }
        if seen != last:
            _print(seen)
            last = seen
        rclpy.spin_once(node, timeout_sec=COMMAND_PERIOD)


def watch(node):
    """Print each new wing target (rad) the wing driver reports, until stopped."""
    last = []

    def on_state(message):
        if not last or message.target != last[0]:
            last[:] = [message.target]
            _print({'target': message.target, 'angle': message.angle})

    node.create_subscription(WingState, 'wing/state', on_state, 10)
    while rclpy.ok():
        rclpy.spin_once(node, timeout_sec=COMMAND_PERIOD)


def main(role, *args):
    """Run ``role`` (intruder ANGLE, or watch) until SIGINT."""
    if role == 'watch':
        # the watcher is part of the vehicle: it uses the vehicle's network mode
        from buoy_runtime.dds import apply_network_mode
        apply_network_mode()
    rclpy.init()
    node = rclpy.create_node(role)
    try:
        if role == 'intruder':
            intrude(node, float(args[0]))
        else:
            watch(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        node.destroy_node()
        rclpy.try_shutdown()


if __name__ == '__main__':
    main(*sys.argv[1:])
