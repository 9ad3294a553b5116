"""
Fixtures of the buoy_log tests: real messages serialized by rclpy, real bags on disk.

The repository conftest isolates DDS (domain, loopback, log directory) and starts processes.
"""
import math
import subprocess

from buoy_log.interfaces import DefinitionStore
from buoy_log.metadata import TopicInfo
from buoy_log.qos import QosProfile
from buoy_log.writer import BagWriter, WriterOptions
import pytest
from rclpy.serialization import serialize_message

START_NS = 1_700_000_000_000_000_000


def mission_messages(count=400, period_ns=50_000_000):
    """(topic, type, message) of a short synthetic glider dive, in publication order."""
    from buoy_msgs.msg import MissionState, PlantState
    from sensor_msgs.msg import Imu
    from std_msgs.msg import String
    out = []
    for i in range(count):
        t = START_NS + i * period_ns
        phase = MissionState.PHASE_DESCENT if i < count // 2 else MissionState.PHASE_ASCENT
        plant = PlantState()
        plant.header.stamp.sec, plant.header.stamp.nanosec = divmod(t, 1_000_000_000)
        plant.header.frame_id = 'tank'
        plant.x = 0.01 * i
        plant.z = 5.0 * math.sin(math.pi * i / count)
        plant.theta = 0.3 * math.cos(math.pi * i / count)
        plant.u, plant.w = 0.1, 0.05 * math.cos(math.pi * i / count)
        plant.wing_angle = 0.5 if phase == MissionState.PHASE_DESCENT else -0.5
        plant.net_buoyancy_mass = 0.02 if phase == MissionState.PHASE_DESCENT else -0.02
        out.append((t, '/plant/state', 'buoy_msgs/msg/PlantState', plant))
        if i % 5 == 0:
            mission = MissionState(phase=phase, mission_name='dive', target_depth=5.0)
            out.append((t, '/mission/state', 'buoy_msgs/msg/MissionState', mission))
            imu = Imu()
            imu.orientation.w = 1.0
            imu.linear_acceleration.z = 9.81 + i * 1e-3
            out.append((t, '/imu/data', 'sensor_msgs/msg/Imu', imu))
            out.append((t, '/chatter', 'std_msgs/msg/String', String(data=f'message {i}')))
    return out


def write_bag(path, messages, options=None):
    """Write (time, topic, type, message) tuples with BagWriter; returns [(topic, bytes, time)]."""
    store = DefinitionStore()
    writer = BagWriter(path, options or WriterOptions(fsync=False))
    written = []
    for t, topic, type_name, message in messages:
        if topic not in writer.topics:
            writer.add_topic(
                TopicInfo(topic, type_name, [QosProfile()]), store.definition(type_name)
            )
        data = serialize_message(message)
        writer.write(topic, data, t)
        written.append((topic, data, t))
    writer.close()
    return written


@pytest.fixture(name='mission_messages')
def mission_messages_fixture():
    """mission_messages(count=400, period_ns=50 ms): synthetic mission messages."""
    return mission_messages


@pytest.fixture(name='write_bag')
def write_bag_fixture():
    """write_bag(path, messages, options=None): a bag written by BagWriter."""
    return write_bag


@pytest.fixture
def mission_bag(tmp_path):
    """Return a whole bag of a synthetic mission and what was written to it."""
    path = tmp_path / 'mission'
    return path, write_bag(path, mission_messages())


@pytest.fixture
def small_filesystem(tmp_path):
    """
    Return mount(size='4m'): a tmpfs of its own, mounted for the test and unmounted after.

    Mounting needs root (CAP_SYS_ADMIN): elsewhere the test is skipped and says why.
    """
    mounted = []

    def mount(size='4m'):
        point = tmp_path / f'fs{len(mounted)}'
        point.mkdir()
        try:
            result = subprocess.run(['mount', '-t', 'tmpfs', '-o', f'size={size}', 'tmpfs',
                                     str(point)], capture_output=True, text=True)
        except FileNotFoundError:
            pytest.skip('no mount command here')
        if result.returncode != 0:
            pytest.skip(f'cannot mount a tmpfs here: {result.stderr.strip() or result.returncode}')
        mounted.append(point)
        return point

    try:
        yield mount
    finally:
        for point in mounted:
            if subprocess.run(['umount', str(point)], capture_output=True).returncode != 0:
                subprocess.run(['umount', '-l', str(point)], capture_output=True)
