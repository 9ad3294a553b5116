"""
recorder: record topics (all, or a list / regular expression) as raw CDR in a rosbag2 MCAP bag.

Thin node over buoy_log.writer: periodic discovery subscribes (raw=True) to every matching
topic once it has a publisher, with the QoS the publishers offered; received messages go to
the bag with the node clock's receive time (simulation time under use_sim_time, as rosbag2
records) and the publisher's source time. On simulation time, what arrives before the first
/clock is held and logged at the clock time of the first message after it (rosbag2 drops it;
a log here loses nothing), so no bag starts at the 1970 epoch; with no /clock at all, past
HOLD_LIMIT messages they are logged at time 0 (and a warning says why). A callback also takes
the messages already queued behind its own (up to ``queue_depth``), so a burst costs one
executor wake-up, not one per message. Counts are published on ~/counts
(diagnostic_msgs/DiagnosticArray) and printed at the end.

The disk guard: every ``disk_check_period`` the free space of the bag's filesystem is
compared with ``min_free_space`` (after deleting the oldest runs, if asked); under it, or when
a write fails (disk full before the check saw it), the bag is closed where it stands and
nothing more is written. The node keeps running: /diagnostics says ERROR and why, ~/events
(diagnostic_msgs/DiagnosticStatus, transient local) carries the event, ~/counts goes on.
"""
import time

from buoy_runtime import diagnostics, node
from buoy_runtime.entities import LeanEntities, with_message_info
from buoy_runtime.parameters import declare, flag, floating, integer, text, text_list
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile

from .disk import delete_oldest_runs, free_bytes, run_directory
from .interfaces import DefinitionStore
from .metadata import TopicInfo
from .qos import QosProfile
from .rclpy_qos import discovered_topic, to_rclpy
from .recording import format_counts, subscription_qos, TopicCounts, TopicSelector
from .writer import BagExistsError, BagWriteError, BagWriter, WriterOptions


HOLD_LIMIT = 10_000   # messages held for the first /clock before they are logged at time 0
MIB = 1 << 20
EVENTS_QOS = QoSProfile(depth=10, durability=DurabilityPolicy.TRANSIENT_LOCAL)
PARAMETERS = (   # all read-only: they are read once, at start-up
    text('output', '', 'bag directory to create; empty: rosbag2_YYYY_MM_DD-HH_MM_SS in the '
         'working directory. An existing directory is never overwritten.', read_only=True),
    text_list('topics', [], 'topic names to record; empty together with regex: record every '
              'topic', read_only=True),
    text('regex', '', 'record the topics this regular expression matches (re.search)',
         read_only=True),
    text('exclude', '', 'never record topics this regular expression matches', read_only=True),
    floating('discovery_period', 1.0, 's, how often to look for new topics', 0.05, 60.0,
             read_only=True),
    floating('chunk_interval', 1.0, 's, longest time a chunk stays open (what a crash can '
             'lose)', 0.05, 60.0, read_only=True),
    integer('chunk_size', 1048576, 'bytes, uncompressed size at which a chunk is closed',
            4096, 1 << 30, read_only=True),
    integer('max_bag_size', 0, 'bytes, split to a new .mcap file beyond this size; 0: never',
            0, 1 << 50, read_only=True),
    floating('max_bag_duration', 0.0, 's, split to a new .mcap file after this long; 0: never',
             0.0, 1e7, read_only=True),
    text('compression', 'zstd', 'chunk compression: zstd, lz4 or none', read_only=True),
    integer('queue_depth', 1000, 'history depth of each recording subscription', 1, 100000,
            read_only=True),
    floating('counts_period', 1.0, 's, period of the ~/counts diagnostics', 0.1, 3600.0,
             read_only=True),
    integer('min_free_space', 64 * MIB, "bytes that must stay free on the bag's filesystem: "
            'under it the bag is closed and recording stops; 0: no guard', 0, 1 << 50,
            read_only=True),
    floating('disk_check_period', 1.0, 's, how often the free space is checked', 0.1, 60.0,
             read_only=True),
    flag('delete_oldest_runs', False, 'under min_free_space, first delete the oldest run '
         "directories (<date>-<time>) beside this bag's run directory, never the current one",
         read_only=True),
)


class RecorderNode(LeanEntities, Node):
    """Records matching topics into one bag until shut down."""

    def __init__(self):
        super().__init__('recorder')
        value = declare(self, PARAMETERS)
        output = value['output'] or time.strftime('rosbag2_%Y_%m_%d-%H_%M_%S')
        self.selector = TopicSelector(value['topics'], value['regex'], value['exclude'])
        self.queue_depth = value['queue_depth']
        options = WriterOptions(
            max_file_size=value['max_bag_size'],
            max_file_duration=int(value['max_bag_duration'] * 1e9),
            chunk_size=value['chunk_size'],
            chunk_interval=int(value['chunk_interval'] * 1e9),
            compression=value['compression'])
        self.store = DefinitionStore()
        self.writer = BagWriter(output, options)
        self.writer.on_split = self.on_split
        self.counts = {}
        self.before_clock = []        # (topic, data, publish time, counts) held until a /clock
        self.recorded = {}
        self.skipped = set()
        self.min_free = value['min_free_space']
        self.delete_runs = value['delete_oldest_runs']
        self.free = None              # bytes free at the last check
        self.stopped = ''             # why recording stopped, once it did
        self.counts_publisher = self.create_publisher(DiagnosticArray, '~/counts', 10)
        self.events = self.create_publisher(DiagnosticStatus, '~/events', EVENTS_QOS)
        # Housekeeping is about the machine (discovery, what a crash can lose, the disk): wall
        # time, even when the messages are stamped on simulation time (use_sim_time).
        steady = Clock(clock_type=ClockType.STEADY_TIME)
        self.diagnostics = diagnostics.DiagnosticsPublisher(self, self.report, clock=steady)
        self.create_timer(value['discovery_period'], self.discover, clock=steady)
        self.create_timer(value['chunk_interval'], self.flush, clock=steady)
        self.create_timer(value['counts_period'], self.publish_counts, clock=steady)
        self.create_timer(value['disk_check_period'], self.check_disk, clock=steady)
        self.get_logger().info(f'recording to {self.writer.directory}')
        if self.delete_runs and run_directory(self.writer.directory) is None:
            self.get_logger().warning(
                f'delete_oldest_runs: {self.writer.directory} is not in a <date>-<time> run '
                'directory, so no run is ever deleted')
        self.check_disk()
        self.discover()

    def discover(self):
        """Subscribe to every wanted topic that appeared since the last look."""
        if self.writer.closed:
            return
        own = {self.counts_publisher.topic_name, self.events.topic_name}
        for name, types in self.get_topic_names_and_types():
            if name in self.recorded or name in self.skipped or name in own:
                continue
            if not self.selector.wants(name):
                continue
            publishers = self.get_publishers_info_by_topic(name)
            if not publishers:
                continue
            self.record(name, types, publishers)

    def record(self, name, types, publishers):
        """Subscribe to topic ``name`` (raw CDR) with the QoS its publishers offer."""
        topic = discovered_topic(self, self.store, name, types, publishers, 'recording')
        if topic is None:
            self.skipped.add(name)
            return
        type_name, message_type = topic.type_name, topic.message_type
        reliability, durability = subscription_qos(topic.offered)
        self.writer.add_topic(TopicInfo(name, type_name, topic.offered), topic.definition)
        counts = self.counts[name] = TopicCounts(type_name)
        writer = self.writer
        clock = self.get_clock()

        def write(data, info):
            counts.received += 1
            now = clock.now().nanoseconds
            if now == 0:              # simulation time, and no /clock yet
                self.before_clock.append((name, data, info['source_timestamp'], counts))
                if len(self.before_clock) >= HOLD_LIMIT:
                    self.get_logger().warning(
                        f'use_sim_time, and no /clock after {HOLD_LIMIT} messages: logging '
                        'them at time 0', once=True)
                    self.write_held(0)
                return
            if self.before_clock:
                self.write_held(now)
            writer.write(name, data, now, info['source_timestamp'])
            counts.written += 1

        def on_message(data, info):
            # One executor wake-up per message costs more than the message: take the ones
            # already queued behind it here, at most a queue's worth so that timers still run.
            if writer.closed:
                return
            try:
                write(data, info)
                handle = subscription.handle
                with handle:
                    for _ in range(self.queue_depth):
                        taken = handle.take_message(message_type, True)
                        if taken is None:
                            break
                        write(*taken)
            except BagWriteError as error:
                self.stop_recording(str(error))

        subscription = self.recorded[name] = self.create_subscription(
            message_type, name, with_message_info(on_message),
            to_rclpy(QosProfile(depth=self.queue_depth, reliability=reliability,
                                durability=durability)), raw=True)
        self.get_logger().info(f'recording {name} [{type_name}] ({reliability}, {durability})')

    def write_held(self, log_time):
        """Write the messages held for the first /clock, in arrival order, at ``log_time``."""
        for name, data, publish_time, counts in self.before_clock:
            self.writer.write(name, data, log_time, publish_time)
            counts.written += 1
        self.before_clock.clear()

    def flush(self):
        """Push the open chunk to disk (what a crash can lose is at most one interval)."""
        try:
            self.writer.flush()
        except BagWriteError as error:
            self.stop_recording(str(error))

    def on_split(self, closed, opened):
        """Say on ~/events that a file was closed and the next one opened (rosbag2's split)."""
        self.publish_event(diagnostics.OK, f'closed {closed.path} ({closed.message_count} '
                           f'messages), continuing in {opened.name}',
                           (('closed_file', closed.path), ('opened_file', opened.name)))

    def check_disk(self):
        """Stop recording when free space is under min_free_space (after retention, if asked)."""
        if self.writer.closed:
            for subscription in self.recorded.values():
                self.destroy_subscription(subscription)
            self.recorded.clear()
            return
        self.free = free_bytes(self.writer.directory)
        if self.free >= self.min_free:
            return
        if self.delete_runs:
            for run in delete_oldest_runs(self.writer.directory, self.min_free):
                message = f'deleted the oldest run {run} to keep {self.min_free} bytes free'
                self.get_logger().warning(message)
                self.publish_event(diagnostics.WARN, message, (('deleted', run),))
            self.free = free_bytes(self.writer.directory)
            if self.free >= self.min_free:
                return
        self.stop_recording(f'{self.free} bytes free on the filesystem of '
                            f'{self.writer.directory}, under min_free_space ({self.min_free})')

    def stop_recording(self, reason):
        """Close the bag where it stands, say why (log, /diagnostics, ~/events), write no more."""
        if self.stopped:
            return
        if not self.writer.closed:
            try:
                self.writer.close()
            except BagWriteError as error:
                reason = f'{reason}; {error}'
        for topic, counts in self.counts.items():      # what the closed bag really holds
            counts.written = self.writer.counts.get(topic, 0)
        self.stopped = (f'recording stopped: {reason}; the bag is closed, nothing more is '
                        'written')
        self.get_logger().error(self.stopped)
        self.publish_event(diagnostics.ERROR, self.stopped)
        self.diagnostics.publish()

    def publish_event(self, level, message, values=()):
        """Publish one event on ~/events."""
        self.events.publish(diagnostics.status(
            self.get_name(), level, message, str(self.writer.directory),
            (('files', len(self.writer.files) + (0 if self.writer.closed else 1)),
             ('free_bytes', self.free), ('min_free_space', self.min_free), *values)))

    def report(self):
        """Return the recorder's /diagnostics status: OK while recording, ERROR once stopped."""
        written = sum(c.written for c in self.counts.values())
        values = (('bag', self.writer.directory),
                  ('files', len(self.writer.files) + (0 if self.writer.closed else 1)),
                  ('written', written), ('free_bytes', self.free),
                  ('min_free_space', self.min_free))
        if self.stopped:
            return [diagnostics.status(self.get_name(), diagnostics.ERROR, self.stopped,
                                       str(self.writer.directory), values)]
        return [diagnostics.status(self.get_name(), diagnostics.OK, 'recording',
                                   str(self.writer.directory), values)]

    def publish_counts(self):
        """Publish the received and written counts of every topic on ~/counts."""
        report = DiagnosticArray(status=[
            diagnostics.status(topic, diagnostics.OK, counts.type, str(self.writer.directory),
                               (('received', counts.received), ('written', counts.written)))
            for topic, counts in sorted(self.counts.items())])
        report.header.stamp = self.get_clock().now().to_msg()
        self.counts_publisher.publish(report)

    def destroy_node(self):
        """Write everything, print the counts, then destroy the node."""
        try:
            if not self.writer.closed:
                self.write_held(self.get_clock().now().nanoseconds)  # 0 if no /clock ever came
            self.writer.close()
        except BagWriteError as error:
            self.get_logger().error(str(error))
        print(f'bag {self.writer.directory}:\n{format_counts(self.counts)}', flush=True)
        if self.stopped:
            print(self.stopped, flush=True)
        return super().destroy_node()


def main(args=None):
    """
    Record until SIGINT or SIGTERM (the runtime stops between two messages), then close the bag.

    An existing output directory exits with status 1, a bad parameter (e.g. a regular
    expression that does not compile) with status 2.
    """
    node.main(RecorderNode, 'recorder', args, start_errors=(BagExistsError, BagWriteError))


if __name__ == '__main__':
    main()
