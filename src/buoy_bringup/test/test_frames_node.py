"""
The frames node as a process over DDS: it stays up on any install; with tf2_msgs it latches.

On the PyPI wheels (no tf2_msgs) it says once what is missing and how to get it and stays
up; where tf2_msgs imports, a subscriber that joins late still gets every frame of the file.
"""
import importlib.util
import pathlib

from buoy_bringup.frames import load_frames
import pytest

SHIPPED = pathlib.Path(__file__).resolve().parents[1] / 'config' / 'frames.yaml'
HAS_TF2_MSGS = importlib.util.find_spec('tf2_msgs') is not None
START_TIMEOUT = 60.0         # s, a deadline: process start and discovery under load


def start_frames(processes, python, *parameters):
    args = [python, '-m', 'buoy_bringup.executables', 'buoy_bringup', 'frames', '--ros-args']
    for parameter in parameters:
        args += ['-p', parameter]
    return processes.start(args, name='frames')


def test_it_starts_on_this_install_stays_up_and_stops_cleanly(
        processes, python, ros_node, wait_until):
    frames = start_frames(processes, python)
    said = 'tf2_msgs is not installed' if not HAS_TF2_MSGS else '/tf_static from'
    assert wait_until(lambda: ('frames' in ros_node.get_node_names()
                               and said in processes.output(frames)) or frames.poll() is not None,
                      timeout=START_TIMEOUT, spin=ros_node), processes.output(frames)
    assert frames.poll() is None, processes.output(frames)
    output = processes.output(frames)
    if not HAS_TF2_MSGS:
        assert 'apt install ros-jazzy-tf2-msgs' in output and 'rosdep key tf2_msgs' in output
        assert output.count('tf2_msgs is not installed') == 1
        assert ros_node.count_publishers('/tf_static') == 0
    for frame in load_frames(SHIPPED):
        assert f'{frame.parent} -> {frame.child}' in output, 'the file was read and checked'
    assert processes.stop(frames) == 0, processes.output(frames)


def test_a_bad_frames_file_stops_it_naming_file_line_and_key(processes, python, tmp_path):
    bad = tmp_path / 'frames.yaml'
    bad.write_text('frames:\n  imu_link: {parent: base_link, xyz: [0, 0]}\n')
    frames = start_frames(processes, python, f'frames_file:={bad}')
    assert processes.exit_status(frames, START_TIMEOUT) == 2
    assert (f'{bad}:2: frames.imu_link.xyz: must be three finite numbers'
            in processes.output(frames))


def test_a_late_subscriber_gets_every_frame_on_tf_static(
        processes, python, ros_node, wait_until):
    tf2_msgs = pytest.importorskip('tf2_msgs.msg')
    from rclpy.qos import DurabilityPolicy, QoSProfile
    frames = start_frames(processes, python)
    assert wait_until(lambda: '/tf_static from' in processes.output(frames)
                      or frames.poll() is not None, timeout=START_TIMEOUT), \
        processes.output(frames)
    received = []
    latched = QoSProfile(depth=1, durability=DurabilityPolicy.TRANSIENT_LOCAL)
    ros_node.create_subscription(tf2_msgs.TFMessage, '/tf_static', received.append, latched)
    assert wait_until(lambda: received, timeout=START_TIMEOUT, spin=ros_node), \
        processes.output(frames)
    published = {(t.header.frame_id, t.child_frame_id): (
        (t.transform.translation.x, t.transform.translation.y, t.transform.translation.z),
        (t.transform.rotation.x, t.transform.rotation.y, t.transform.rotation.z,
         t.transform.rotation.w)) for t in received[0].transforms}
    assert published == {(frame.parent, frame.child): (frame.translation, frame.rotation)
                         for frame in load_frames(SHIPPED)}
