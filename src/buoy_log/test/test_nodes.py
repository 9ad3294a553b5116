"""Recorder and player as real processes over real DDS (loopback, own domain)."""
import os
from pathlib import Path
import signal
import time

from buoy_log.bag_cli import main as bag
from buoy_log.metadata import read_metadata_file
from buoy_log.reader import BagReader, scan_file
from buoy_msgs.msg import PlantState
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from mcap.reader import make_reader
import pytest
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from rosbags.highlevel import AnyReader
from sensor_msgs.msg import Imu
from std_msgs.msg import String
import yaml

pytestmark = pytest.mark.slow
RELIABLE = QoSProfile(depth=1000)
BEST_EFFORT = QoSProfile(depth=1000, reliability=ReliabilityPolicy.BEST_EFFORT)


def executable(name):
    """
    Return the installed console script lib/buoy_log/<name>.

    (what `ros2 run buoy_log <name>` runs).
    """
    for prefix in os.environ['AMENT_PREFIX_PATH'].split(os.pathsep):
        path = Path(prefix) / 'lib' / 'buoy_log' / name
        if path.is_file():
            return str(path)
    raise FileNotFoundError(f'buoy_log {name} is not installed')


def start_recorder(processes, python, output, *parameters):
    args = [python, executable('recorder'), '--ros-args', '-p', f'output:={output}',
            '-p', 'discovery_period:=0.1', '-p', 'counts_period:=0.2']
    for parameter in parameters:
        args += ['-p', parameter]
    return processes.start(args, name='recorder')


def written_counts(node, wait_until, expected, recorder, processes):
    """Wait until the recorder's ~/counts report `expected` {topic: written}; returns the last."""
    latest = {}

    def on_counts(message):
        latest.update({s.name: int(next(v.value for v in s.values if v.key == 'written'))
                       for s in message.status})
    subscription = node.create_subscription(DiagnosticArray, '/recorder/counts', on_counts, 10)
    done = wait_until(lambda: all(latest.get(t) == n for t, n in expected.items()),
                      timeout=20, spin=node)
    node.destroy_subscription(subscription)
    assert (
        done
    ), f'recorder counts {latest} never reached {expected}:\n{processes.output(recorder)}'
    return latest


def stored_rosbag2_counts(path):
    """{topic: message_count} of every `rosbag2` metadata record in one .mcap file."""
    with open(path, 'rb') as stream:
        records = [yaml.safe_load(record.metadata['serialized_metadata'])
                   for record in make_reader(stream).iter_metadata() if record.name == 'rosbag2']
    return [{entry['topic_metadata']['name']: entry['message_count']
             for entry in record['topics_with_message_count']} for record in records]


def same_payloads(wire, local):
    """
    Return whether the payloads are pairwise equal.

    DDS pads a serialized payload with zero bytes to a multiple of 4 (RTPS alignment),
    which rclpy.serialization does not add: the padding is allowed.
    """
    def equal(w, b):
        return w == b or (len(w) % 4 == 0 and len(w) - len(b) < 4 and w[:len(b)] == b
                          and not any(w[len(b):]))
    return len(wire) == len(local) and all(equal(w, b) for w, b in zip(wire, local))


def publish(node, publisher, messages, period=0.002):
    """Publish the messages one per `period`, spinning the node between them."""
    for message in messages:
        publisher.publish(message)
        node.executor.spin_once(timeout_sec=period)
    return len(messages)


def wire_copies(node, wait_until, *publishers):
    """
    Subscribe raw to each publisher's topic: {topic: [payload bytes as DDS delivered them]}.

    The recorder must store what arrived; serializing the message again here would not
    do, as CDR leaves its alignment padding uninitialised. Returns once the recorder and
    these subscriptions are both matched.
    """
    copies = {}
    for publisher in publishers:
        received = copies.setdefault(publisher.topic_name, [])
        node.create_subscription(publisher.msg_type, publisher.topic_name, received.append,
                                 RELIABLE, raw=True)
    assert wait_until(lambda: all(p.get_subscription_count() >= 2 for p in publishers),
                      timeout=15, spin=node)
    return copies


def delivered(node, wait_until, copies, counts):
    """Wait until the raw copies reach `counts` {topic: n}."""
    assert wait_until(lambda: all(len(copies[t]) == n for t, n in counts.items()),
                      timeout=20, spin=node), {t: len(c) for t, c in copies.items()}


def plant(i):
    state = PlantState(x=float(i), z=0.01 * i, wing_angle=-0.4)
    state.header.frame_id = 'tank'
    return state


def messages_on_disk(path):
    """Messages in the closed chunks of the bag's .mcap files (what a crash now would keep)."""
    return sum(sum(scan_file(f).counts.values()) for f in Path(path).glob('*.mcap'))


def recorded(path):
    """{topic: [bytes...]} and {topic: (type, offered reliability)} read by rosbags."""
    by_topic, types = {}, {}
    with AnyReader([path]) as reader:
        for connection in reader.connections:
            types[connection.topic] = (connection.msgtype,
                                       connection.ext.offered_qos_profiles[0].reliability.name)
        for connection, _, raw in reader.messages():
            by_topic.setdefault(connection.topic, []).append(bytes(raw))
        sample = next(reader.messages(connections=[c for c in reader.connections
                                                   if c.topic == '/plant/state']), None)
        decoded = reader.deserialize(sample[2], 'buoy_msgs/msg/PlantState') if sample else None
    return by_topic, types, decoded


def test_recorder_records_every_topic_byte_for_byte(tmp_path, processes, python, ros_node,
                                                    wait_until):
    chatter = ros_node.create_publisher(String, 'chatter', RELIABLE)
    imu = ros_node.create_publisher(Imu, 'imu/data', BEST_EFFORT)
    output = tmp_path / 'bag'
    recorder = start_recorder(processes, python, output)
    assert wait_until(lambda: chatter.get_subscription_count() and imu.get_subscription_count(),
                      timeout=15, spin=ros_node), processes.output(recorder)
    # A topic that appears after the recorder started, of a custom type.
    state = ros_node.create_publisher(PlantState, 'plant/state', RELIABLE)
    assert wait_until(lambda: state.get_subscription_count(), timeout=15, spin=ros_node)
    sent = wire_copies(ros_node, wait_until, chatter, state)
    counts = {'/chatter': publish(ros_node, chatter, [String(data=f'n{i}') for i in range(300)]),
              '/plant/state': publish(ros_node, state, [plant(i) for i in range(300)])}
    imu_sent = publish(ros_node, imu, [Imu(linear_acceleration=Imu().linear_acceleration)
                                       for _ in range(50)], period=0.01)
    delivered(ros_node, wait_until, sent, counts)
    written_counts(ros_node, wait_until, counts, recorder, processes)
    assert processes.stop(recorder) == 0
    log = processes.output(recorder)
    assert '/plant/state' in log and 'total' in log          # the counts table at the end
    by_topic, types, decoded = recorded(output)
    assert same_payloads(by_topic['/chatter'], sent['/chatter'])
    assert same_payloads(by_topic['/plant/state'], sent['/plant/state'])
    assert 0 < len(by_topic['/imu/data']) <= imu_sent      # best effort may drop
    assert types['/plant/state'] == ('buoy_msgs/msg/PlantState', 'RELIABLE')
    assert types['/imu/data'] == ('sensor_msgs/msg/Imu', 'BEST_EFFORT')
    assert (decoded.x, decoded.z, decoded.header.frame_id) == (0.0, 0.0, 'tank')


@pytest.mark.parametrize('stop_signal', [signal.SIGINT, signal.SIGTERM])
def test_a_stop_signal_during_a_flood_closes_a_whole_bag(tmp_path, processes, python, ros_node,
                                                         wait_until, stop_signal):
    """The signal lands while messages pour in: the bag must still be whole, every record of it."""
    chatter = ros_node.create_publisher(String, 'chatter', RELIABLE)
    output = tmp_path / 'bag'
    recorder = start_recorder(processes, python, output)
    assert wait_until(chatter.get_subscription_count, timeout=15, spin=ros_node), processes.output(
        recorder
    )
    payload = 'x' * 4000
    for i in range(3000):
        chatter.publish(String(data=f'{i} {payload}'))
        if i == 1500:
            recorder.send_signal(stop_signal)
    assert processes.exit_status(recorder, 20) == 0, processes.output(recorder)
    with AnyReader([output]) as reader:
        flood = [c for c in reader.connections if c.topic == '/chatter']
        numbers = [int(reader.deserialize(raw, connection.msgtype).data.split()[0])
                   for connection, _, raw in reader.messages(connections=flood)]
        listed = sum(connection.msgcount for connection in flood)
    assert numbers and len(numbers) == listed
    assert numbers == sorted(numbers)


def test_sigkill_loses_at_most_the_open_chunk_and_recover_restores(
        tmp_path, processes, python, ros_node, wait_until):
    state = ros_node.create_publisher(PlantState, 'plant/state', RELIABLE)
    output = tmp_path / 'killed'
    recorder = start_recorder(processes, python, output, 'chunk_interval:=0.5', 'regex:=^/plant')
    assert wait_until(lambda: state.get_subscription_count(), timeout=15, spin=ros_node)
    sent = wire_copies(ros_node, wait_until, state)['/plant/state']
    publish(ros_node, state, [plant(i) for i in range(200)])
    written_counts(ros_node, wait_until, {'/plant/state': 200}, recorder, processes)
    assert wait_until(lambda: messages_on_disk(output) == 200, timeout=10), (
        'the 200 messages never reached a closed chunk')
    publish(ros_node, state, [plant(1000 + i) for i in range(20)])
    delivered(ros_node, wait_until, {'/plant/state': sent}, {'/plant/state': 220})
    flushed, late = sent[:200], sent[200:]
    os.kill(recorder.pid, signal.SIGKILL)
    recorder.wait()
    assert not (output / 'metadata.yaml').exists()   # as rosbag2: written at close only
    assert bag(['info', str(output)]) == 1   # no footer, no metadata.yaml: reported
    assert bag(['recover', str(output)]) == 0
    by_topic, _, _ = recorded(output)
    messages = by_topic['/plant/state']
    assert same_payloads(messages[:200], flushed)
    assert same_payloads(messages[200:], late[:len(messages) - 200])
    assert bag(['info', str(output)]) == 0
    assert read_metadata_file(output).message_count == len(messages)
    assert stored_rosbag2_counts(output / 'killed_0.mcap') == [{'/plant/state': len(messages)}]


@pytest.mark.parametrize('ending', ['guard', 'disk_full'])
def test_a_disk_that_fills_up_mid_recording_keeps_every_message_before_it(
        small_filesystem, processes, python, ros_node, wait_until, ending):
    """
    A 4 MiB filesystem of its own fills up while the recorder writes to it.

    With the guard, the oldest run is deleted first, then the bag is closed under
    min_free_space; without it (0), the write that finds the disk full ends it the same way.
    """
    runs = small_filesystem('4m') / 'runs'
    old_run = runs / '20260101-000000'
    old_run.mkdir(parents=True)
    (old_run / 'data').write_bytes(bytes(512 * 1024))
    output = runs / '20261222-120000' / 'bag'
    output.parent.mkdir()
    guard = (['min_free_space:=1000000', 'delete_oldest_runs:=true'] if ending == 'guard'
             else ['min_free_space:=0'])
    events, errors, written = [], [], {}
    ros_node.create_subscription(
        DiagnosticStatus, '/recorder/events', events.append,
        QoSProfile(depth=10, durability=DurabilityPolicy.TRANSIENT_LOCAL))
    ros_node.create_subscription(DiagnosticArray, '/diagnostics', lambda array: errors.extend(
        s for s in array.status if s.name == 'recorder' and s.level == DiagnosticStatus.ERROR),
        10)
    ros_node.create_subscription(DiagnosticArray, '/recorder/counts', lambda array: [
        written.__setitem__(s.name, int(next(v.value for v in s.values if v.key == 'written')))
        for s in array.status], 10)
    chatter = ros_node.create_publisher(String, 'chatter', RELIABLE)
    recorder = start_recorder(processes, python, output, 'topics:=[/chatter]',
                              'chunk_interval:=0.1', 'chunk_size:=65536',
                              'max_bag_size:=524288', 'compression:=none',
                              'disk_check_period:=0.1', *guard)
    assert wait_until(chatter.get_subscription_count, timeout=15, spin=ros_node), \
        processes.output(recorder)

    def stopped():
        return any(e.level == DiagnosticStatus.ERROR for e in events)
    deadline, sent = time.monotonic() + 60, 0
    while not stopped() and time.monotonic() < deadline:
        chatter.publish(String(data=f'{sent} {os.urandom(1000).hex()}'))
        sent += 1
        ros_node.executor.spin_once(timeout_sec=0.002)
    assert stopped(), f'{sent} messages sent, no stop event:\n{processes.output(recorder)}'
    # The node goes on: it reports the error, lets go of its subscriptions, counts on.
    assert wait_until(lambda: errors and not chatter.get_subscription_count(), timeout=15,
                      spin=ros_node), processes.output(recorder)
    written.clear()
    assert wait_until(lambda: '/chatter' in written, timeout=15, spin=ros_node)
    assert recorder.poll() is None
    stop = next(e for e in events if e.level == DiagnosticStatus.ERROR)
    if ending == 'guard':
        assert 'under min_free_space' in stop.message, stop.message
        assert any('deleted the oldest run' in e.message for e in events), events
        assert not old_run.exists() and output.is_dir()
    else:
        assert 'No space left' in stop.message, stop.message
    assert 'recording stopped' in errors[0].message
    splits = [e for e in events if e.level == DiagnosticStatus.OK]
    assert splits and splits[0].message.startswith('closed bag_0.mcap'), events
    assert processes.stop(recorder) == 0, processes.output(recorder)
    assert '[ERROR]' in processes.output(recorder) and 'recording stopped' in processes.output(
        recorder)
    with AnyReader([output]) as reader:
        numbers = [int(reader.deserialize(raw, connection.msgtype).data.split()[0])
                   for connection, _, raw in reader.messages()]
    assert numbers == list(range(len(numbers))) and len(numbers) == written['/chatter'] > 300
    ours = BagReader(output)
    assert sum(1 for _ in ours.messages()) == len(numbers) and ours.problems == []
    assert len(read_metadata_file(output).files) > 2
    assert bag(['info', str(output)]) == 0


def test_recorder_refuses_to_overwrite(tmp_path, processes, python):
    existing = tmp_path / 'existing'
    existing.mkdir()
    recorder = start_recorder(processes, python, existing)
    assert processes.exit_status(recorder, 20) == 1
    assert 'refusing to overwrite' in processes.output(recorder)


def _receive(node, topics_types, count, wait_until, timeout=30):
    received = []
    for topic, message_type, qos in topics_types:
        node.create_subscription(
            message_type, topic,
            lambda data, topic=topic: received.append((topic, data, time.monotonic())),
            qos, raw=True)
    return received, lambda: wait_until(lambda: len(received) >= count, timeout=timeout, spin=node)


@pytest.mark.parametrize('rate', [1.0, 2.0])
def test_player_reproduces_messages_in_order_with_their_timing(
        tmp_path, processes, python, ros_node, wait_until, write_bag, rate):
    # Irregular intervals, 5-45 ms, over about 2.5 s; two topics, one of a custom type.
    times, t = [], 1_700_000_000_000_000_000
    for i in range(100):
        t += (5 + (i * 37) % 41) * 1_000_000
        times.append(t)
    messages = [(t, '/plant/state', 'buoy_msgs/msg/PlantState', plant(i)) if i % 2 else
                (t, '/chatter', 'std_msgs/msg/String', String(data=f'm{i}'))
                for i, t in enumerate(times)]
    written = write_bag(tmp_path / 'timed', messages)
    received, wait_all = _receive(ros_node, [('/plant/state', PlantState, RELIABLE),
                                             ('/chatter', String, RELIABLE)], len(written),
                                  wait_until)
    player = processes.start(
        [
            python,
            executable('player'),
            str(tmp_path / 'timed'),
            '--rate',
            str(rate),
            '--wait-for-subscribers',
            '15',
            '--delay',
            '0.3',
        ],
        name='player',
    )
    assert wait_all(), processes.output(player)
    assert processes.exit_status(player, 20) == 0, processes.output(player)
    for topic in ('/plant/state', '/chatter'):
        assert same_payloads([d for tp, d, _ in received if tp == topic],
                             [d for tp, d, _ in written if tp == topic])
    # Timing, as far as a loaded machine allows (lateness is a benchmark's business): load
    # only delays messages, so the playback can never take much less than the recording's
    # span over the rate; a player that ignored the timing would take milliseconds.
    played = received[-1][2] - received[0][2]
    recorded = (written[-1][2] - written[0][2]) * 1e-9 / rate
    assert played >= 0.8 * recorded, f'played in {played:.3f} s, recorded {recorded:.3f} s / rate'


def test_player_window_topics_and_clock(tmp_path, processes, python, ros_node, wait_until,
                                        write_bag, mission_messages):
    from rosgraph_msgs.msg import Clock
    written = write_bag(tmp_path / 'mission', mission_messages(100))   # 5 s of data
    start = written[0][2]
    clocks = []
    ros_node.create_subscription(Clock, '/clock', lambda m: clocks.append(
        m.clock.sec * 1_000_000_000 + m.clock.nanosec), 10)
    expected = [w for w in written if w[0] == '/plant/state'
                and start + 1_000_000_000 <= w[2] < start + 3_000_000_000]
    received, wait_all = _receive(ros_node, [('/plant/state', PlantState, RELIABLE),
                                             ('/chatter', String, RELIABLE)], len(expected),
                                  wait_until)
    player = processes.start([python, executable('player'), str(tmp_path / 'mission'),
                              '--topics', 'plant/state', '--start', '1', '--duration', '2',
                              '--rate', '4', '--clock', '100', '--wait-for-subscribers', '15',
                              '--delay', '0.3'],
                             name='player')
    assert wait_all(), processes.output(player)
    assert processes.exit_status(player, 20) == 0, processes.output(player)
    wait_until(lambda: False, timeout=0.2, spin=ros_node)
    assert same_payloads([d for _, d, _ in received], [d for _, d, _ in expected])
    assert clocks and start + 1_000_000_000 <= min(clocks) and max(clocks) <= start + 3_100_000_000
    assert clocks == sorted(clocks)
