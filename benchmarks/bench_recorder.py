"""
Recording throughput: the bag writer against its ceiling and a peer, and the recorder node.

1. Writer, in process, same serialized data: buoy_log's BagWriter (zstd chunks) against the
   raw `mcap` Writer with the same chunking and compression (the ceiling: no rosbag2
   bookkeeping) and rosbags' Writer in MCAP storage (a peer), as msg/s and ratios; small
   (std_msgs/String, 20 B) and large (sensor_msgs/Image, 64 KiB) messages. Timed in CPU
   seconds of this process (time.process_time): on a shared machine, wall time mostly
   measures the other processes.
2. Recorder node over DDS: a publisher process at increasing rates for 2 s each; the highest
   rate recorded with zero loss (written == published) and the recorder's CPU time per
   message at that rate, beside the same for a bare rclpy raw subscription writing straight
   into the raw mcap Writer (the same DDS and executor, no bag bookkeeping).
"""
import os
from pathlib import Path
import signal
import subprocess
import sys
import tempfile
import time

from buoy_log.interfaces import DefinitionStore
from buoy_log.metadata import TopicInfo
from buoy_log.qos import QosProfile
from buoy_log.reader import BagReader
from buoy_log.writer import BagWriter, WriterOptions
from rclpy.serialization import serialize_message
from report import HIGHER, LOWER, report
from sensor_msgs.msg import Image
from std_msgs.msg import String

# Counts give each timed run about a second: shorter runs let the machine's noise decide.
CASES = {'small': ('std_msgs/msg/String', serialize_message(String(data='x' * 20)), 50_000),
         'large': ('sensor_msgs/msg/Image',
                   serialize_message(Image(height=128, width=128, encoding='mono32',
                                           step=512, data=bytes(range(256)) * 256)), 12_000)}
WRITER_REPEATS = 3   # each writer is timed this often; the best run counts (shared machine)


def bench_ours(directory, type_name, data, count):
    definition = DefinitionStore().definition(type_name)
    writer = BagWriter(directory / 'ours', WriterOptions(fsync=False))
    writer.add_topic(TopicInfo('/t', type_name, [QosProfile()]), definition)
    start = time.process_time()
    for i in range(count):
        writer.write('/t', data, i)
    writer.close()
    return count / (time.process_time() - start)


def bench_mcap(directory, type_name, data, count):
    from mcap.writer import CompressionType, Writer
    definition = DefinitionStore().definition(type_name)
    with open(directory / 'raw.mcap', 'wb') as stream:
        writer = Writer(stream, compression=CompressionType.ZSTD)
        start = time.process_time()
        writer.start(profile='ros2')
        schema = writer.register_schema(type_name, 'ros2msg', definition.text.encode())
        channel = writer.register_channel('/t', 'cdr', schema)
        for i in range(count):
            writer.add_message(channel, i, data, i)
        writer.finish()
    return count / (time.process_time() - start)


def bench_rosbags(directory, type_name, data, count):
    from rosbags.rosbag2 import StoragePlugin, Writer
    from rosbags.typesys import get_typestore, Stores
    typestore = get_typestore(Stores.ROS2_JAZZY)
    start = time.process_time()
    with Writer(directory / 'peer', version=9, storage_plugin=StoragePlugin.MCAP) as writer:
        connection = writer.add_connection('/t', type_name, typestore=typestore)
        for i in range(count):
            writer.write(connection, i, data)
    return count / (time.process_time() - start)


PUBLISHER = r"""
import sys, time, rclpy
from rclpy.qos import QoSProfile
from std_msgs.msg import String
rate, seconds = float(sys.argv[1]), float(sys.argv[2])
rclpy.init()
node = rclpy.create_node('bench_publisher')
publisher = node.create_publisher(String, 'bench', QoSProfile(depth=5000))
deadline = time.monotonic() + 20
while publisher.get_subscription_count() == 0 and time.monotonic() < deadline:
    time.sleep(0.01)
time.sleep(0.3)
print('start', flush=True)
count, start, tick = int(rate * seconds), time.monotonic(), 0.005
message = String(data='x' * 20)
sent = 0
while sent < count:                      # bursts every 5 ms: no busy wait on a shared machine
    due = min(count, int((time.monotonic() - start) * rate) + 1)
    while sent < due:
        publisher.publish(message)
        sent += 1
    time.sleep(tick)
publisher.wait_for_all_acked()
print(count, flush=True)
node.destroy_node(); rclpy.shutdown()
"""

RAW_RECORDER = r"""
import sys, time, rclpy
from mcap.writer import CompressionType, Writer
from rclpy.executors import ExternalShutdownException
from rclpy.qos import QoSProfile
from std_msgs.msg import String
output, definition = sys.argv[1], sys.argv[2]
rclpy.init()
node = rclpy.create_node('raw_recorder')
stream = open(output, 'wb')
writer = Writer(stream, compression=CompressionType.ZSTD)
writer.start(profile='ros2')
schema = writer.register_schema('std_msgs/msg/String', 'ros2msg', definition.encode())
channel = writer.register_channel('/bench', 'cdr', schema)
node.create_subscription(String, 'bench', lambda data: writer.add_message(
    channel, time.time_ns(), data, time.time_ns()), QoSProfile(depth=1000), raw=True)
try:
    rclpy.spin(node)
except (KeyboardInterrupt, ExternalShutdownException):
    pass
writer.finish()
stream.close()
"""
RATES = (1000, 2000, 3000, 4000, 6000, 8000, 12000, 16000)
SECONDS = 2.0   # published per rate


def _cpu_seconds(pid):
    with open(f'/proc/{pid}/stat') as stat:
        fields = stat.read().rsplit(')', 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf('SC_CLK_TCK')


def _recorder():
    for prefix in os.environ['AMENT_PREFIX_PATH'].split(os.pathsep):
        path = Path(prefix) / 'lib' / 'buoy_log' / 'recorder'
        if path.is_file():
            return str(path)
    raise FileNotFoundError('buoy_log recorder is not installed')


def buoy_log_recorder(bag):
    """Return the recorder node's command line for one bag, and how to count what it wrote."""
    command = [sys.executable, _recorder(), '--ros-args', '-p', f'output:={bag}',
               '-p', 'regex:=^/bench$', '-p', 'discovery_period:=0.1']
    return command, lambda: sum(1 for _ in BagReader(bag).messages())


def raw_mcap_recorder(bag):
    """Return the reference: a bare rclpy raw subscription writing into the mcap Writer."""
    from mcap.reader import make_reader
    path = bag.with_suffix('.mcap')
    definition = DefinitionStore().definition('std_msgs/msg/String').text
    command = [sys.executable, '-c', RAW_RECORDER, str(path), definition]

    def written():
        with open(path, 'rb') as stream:
            return sum(1 for _ in make_reader(stream).iter_messages())
    return command, written


def record_at(recorder, rate, directory):
    """Return (published, written, recorder CPU seconds while publishing) at one rate."""
    env = dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST')
    command, count_written = recorder(directory / f'{recorder.__name__}_{int(rate)}')
    process = subprocess.Popen(command, env=env, stdout=subprocess.DEVNULL,
                               stderr=subprocess.DEVNULL)
    try:
        publisher = subprocess.Popen([sys.executable, '-c', PUBLISHER, str(rate), str(SECONDS)],
                                     env=env, stdout=subprocess.PIPE, text=True)
        if publisher.stdout.readline().strip() != 'start':
            raise RuntimeError('the publisher did not start')
        cpu_before = _cpu_seconds(process.pid)
        published = int(publisher.stdout.readline())
        cpu = _cpu_seconds(process.pid) - cpu_before
        publisher.wait(timeout=30)
        time.sleep(0.5)
    finally:
        process.send_signal(signal.SIGINT)
        process.wait(timeout=30)
    return published, count_written(), cpu


def lossless_rate(recorder, directory):
    """Highest rate of RATES recorded with zero loss (0 if none), and the CPU per message."""
    best, cpu_per_message = 0, float('nan')
    for rate in RATES:
        published, written, cpu = record_at(recorder, rate, directory)
        print(f'    {recorder.__name__} at {rate} msg/s: published {published}, written '
              f'{written}, CPU {cpu / SECONDS * 100:.0f} % of a core', flush=True)
        if written != published:
            break
        best, cpu_per_message = rate, cpu / published
    return best, cpu_per_message


def main():
    """Report the writer's and the recorder node's throughput beside their references."""
    with tempfile.TemporaryDirectory() as temporary:
        root = Path(temporary)
        for name, (type_name, data, count) in CASES.items():
            rates = {'buoy_log': [], 'mcap': [], 'rosbags': []}
            for attempt in range(WRITER_REPEATS):     # interleaved: they share the load
                for label, bench in (('buoy_log', bench_ours), ('mcap', bench_mcap),
                                     ('rosbags', bench_rosbags)):
                    case_dir = root / f'{name}_{label}_{attempt}'
                    case_dir.mkdir()
                    rates[label].append(bench(case_dir, type_name, data, count))
            best = {label: max(values) for label, values in rates.items()}
            note = f'{count} messages of {len(data)} B, zstd chunks, best of {WRITER_REPEATS}'
            report('recorder', f'BagWriter, {name} messages', best['buoy_log'], 'msg/s',
                   'raw mcap Writer (ceiling)', best['mcap'], HIGHER, goal='ratio >= 0.9',
                   note=note)
            report('recorder', f'BagWriter, {name} messages (peer)', best['buoy_log'], 'msg/s',
                   'rosbags Writer, MCAP storage', best['rosbags'], HIGHER, note=note)
        print(f'recorder over DDS (std_msgs/String, {SECONDS:.0f} s per rate of {RATES})',
              flush=True)
        node_rate, node_cpu = lossless_rate(buoy_log_recorder, root)
        raw_rate, raw_cpu = lossless_rate(raw_mcap_recorder, root)
        report('recorder', 'recorder node, highest lossless rate', node_rate, 'msg/s',
               'bare rclpy raw subscription + mcap Writer', raw_rate, HIGHER,
               goal='ratio >= 0.9')
        report('recorder', 'recorder node, CPU per message at its highest lossless rate',
               node_cpu * 1e6, 'us', 'bare rclpy raw subscription + mcap Writer',
               raw_cpu * 1e6, LOWER)


if __name__ == '__main__':
    main()
