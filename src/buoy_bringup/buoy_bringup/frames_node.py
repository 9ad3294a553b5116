"""
frames: the vehicle's static frames on /tf_static, once, as tf2's static broadcaster does.

A thin node around :mod:`buoy_bringup.frames`: it reads ``frames_file`` (default the
installed ``config/frames.yaml``) and publishes every frame in one tf2_msgs/TFMessage on
/tf_static (reliable, transient local, depth 1: late subscribers get it). Where tf2_msgs is
not installed (the PyPI wheels) it checks the file all the same, says once what is missing
and how to get it, and stays up publishing nothing, so a graph does not respawn it in a
loop. A bad file stops it at start with exit status 2 and every problem named.
"""
from buoy_runtime import node
from buoy_runtime.parameters import declare, text
from buoy_runtime.transforms import transform_message
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

from .frames import load_frames
from .graph import package_share

try:
    from tf2_msgs.msg import TFMessage
except ImportError:          # the PyPI wheels have no tf2_msgs (see the README)
    TFMessage = None

MISSING_TF2 = ('tf2_msgs is not installed (the PyPI wheels have none): /tf_static is not '
               'published. On a system ROS 2 Jazzy: apt install ros-jazzy-tf2-msgs, or '
               'rosdep install --from-paths src --ignore-src (rosdep key tf2_msgs, in '
               "buoy_bringup's package.xml)")
STATIC_QOS = QoSProfile(depth=1, history=HistoryPolicy.KEEP_LAST,
                        reliability=ReliabilityPolicy.RELIABLE,
                        durability=DurabilityPolicy.TRANSIENT_LOCAL)
NODE_PARAMETERS = (
    text('frames_file', '', "The vehicle's frames file; empty: buoy_bringup's "
         'config/frames.yaml', read_only=True),
)


class FramesNode(Node):
    """Publishes the frames file once on /tf_static (see the module docstring)."""

    def __init__(self, **kwargs):
        super().__init__('frames', **kwargs)
        path = (declare(self, NODE_PARAMETERS)['frames_file']
                or str(package_share('buoy_bringup') / 'config' / 'frames.yaml'))
        frames = load_frames(path)
        names = ', '.join(f'{frame.parent} -> {frame.child}' for frame in frames)
        if TFMessage is None:
            self.get_logger().warning(f'{MISSING_TF2}; {path} checked: {names}')
            return
        stamp = self.get_clock().now().to_msg()
        self.publisher = self.create_publisher(TFMessage, '/tf_static', STATIC_QOS)
        self.publisher.publish(TFMessage(
            transforms=[transform_message(frame, stamp) for frame in frames]))
        self.get_logger().info(f'/tf_static from {path}: {names}')


def main(args=None):
    """Run the frames executable."""
    node.main(FramesNode, 'frames', args)


if __name__ == '__main__':
    main()
