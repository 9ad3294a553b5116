"""A throw-away ROS package with a talker and a listener, installed in a prefix of its own."""
import os
import pathlib
import stat
import sys

import pytest

TALKER = """
import sys
import time
import rclpy
from rclpy.executors import ExternalShutdownException
from std_msgs.msg import String


def main():
    rclpy.init(args=sys.argv)
    node = rclpy.create_node('talker')
    exit_after = node.declare_parameter('exit_after', 0.0).value
    exit_code = node.declare_parameter('exit_code', 3).value
    publisher = node.create_publisher(String, 'chatter', 10)
    started = time.monotonic()
    count = [0]

    def tick():
        count[0] += 1
        publisher.publish(String(data=f'hello {count[0]}'))
        if exit_after and time.monotonic() - started > exit_after:
            raise SystemExit(exit_code)

    node.create_timer(0.05, tick)
    try:
        rclpy.spin(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        node.destroy_node()
        rclpy.try_shutdown()


main()
"""

LISTENER = """
import sys
import rclpy
from rclpy.executors import ExternalShutdownException
from std_msgs.msg import String


def main():
    rclpy.init(args=sys.argv)
    node = rclpy.create_node('listener')
    node.create_subscription(String, 'chatter', lambda m: print('heard', m.data, flush=True), 10)
    try:
        rclpy.spin(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        node.destroy_node()
        rclpy.try_shutdown()


main()
"""


@pytest.fixture
def chatter_prefix(tmp_path, monkeypatch):
    """
    Install package ``chatter`` (executables talker.

    Listener) and put it on AMENT_PREFIX_PATH.
    """
    prefix = tmp_path / 'prefix'
    (prefix / 'share/ament_index/resource_index/packages').mkdir(parents=True)
    (prefix / 'share/ament_index/resource_index/packages/chatter').write_text('')
    lib = prefix / 'lib/chatter'
    lib.mkdir(parents=True)
    for name, source in (('talker', TALKER), ('listener', LISTENER)):
        path = lib / name
        path.write_text(f'#!{sys.executable}\n{source}')
        path.chmod(path.stat().st_mode | stat.S_IXUSR)
    monkeypatch.setenv(
        'AMENT_PREFIX_PATH', f"{prefix}{os.pathsep}{os.environ.get('AMENT_PREFIX_PATH', '')}"
    )
    return pathlib.Path(prefix)
