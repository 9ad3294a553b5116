"""
player: publishes a recorded bag with its original timing, message for message, in order.

Each recorded topic gets a publisher of its recorded type with the QoS its publishers offered
(see qos.playback_profile); the recorded CDR bytes are published unchanged.
"""
import argparse
import sys
import time

from builtin_interfaces.msg import Time
from buoy_runtime import node as runtime
from buoy_runtime.entities import LeanEntities
from rclpy.duration import Duration
from rclpy.node import Node
from rclpy.utilities import remove_ros_args
from rosgraph_msgs.msg import Clock

from .interfaces import UnknownTypeError
from .playback import PlaybackClock, PlaybackError, PlaybackOptions, Ticker, wait_until
from .qos import playback_profile
from .rclpy_qos import message_class, to_rclpy
from .reader import BagError, BagReader


class PlayerNode(LeanEntities, Node):
    """Publishes the messages of one bag."""

    def __init__(self, reader, options):
        super().__init__('player')
        self.reader = reader
        self.options = options
        scans = reader.scans()
        topics, self.counts, _ = reader.topics(scans)
        firsts = [s.first_time for s in scans if s.first_time is not None]
        self.bag_start = min(firsts) if firsts else 0
        wanted = set(options.topics) if options.topics else set(topics)
        for missing in sorted(wanted - set(topics)):
            self.get_logger().warning(f'{missing}: not in the bag')
        self.publishers_by_topic = {}
        for name in sorted(wanted & set(topics)):
            topic = topics[name]
            try:
                message_type = message_class(topic.type)
            except UnknownTypeError as error:
                reader.problems.append(f'{name}: not played, {error}')
                continue
            self.publishers_by_topic[name] = self.create_publisher(
                message_type, name, to_rclpy(playback_profile(topic.offered_qos_profiles)))
        self.clock_publisher = (self.create_publisher(Clock, '/clock', 10)
                                if options.clock_hz else None)
        self.published = 0

    def wait_for_subscribers(self, timeout):
        """Wait (up to timeout s) until every publisher has at least one subscriber."""
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if all(p.get_subscription_count() > 0 for p in self.publishers_by_topic.values()):
                return True
            time.sleep(0.02)
        return False

    def play(self, stop):
        """
        Play the bag once, or until ``stop`` when looping.

        Then wait (up to 2 s) until reliable subscribers have acknowledged everything, so
        that an exit loses nothing.
        """
        begin, end = self.options.window(self.bag_start)
        while True:
            self.play_once(begin, end, stop)
            if not self.options.loop or stop:
                break
        for publisher in self.publishers_by_topic.values():
            publisher.wait_for_all_acked(Duration(seconds=2.0))

    def play_once(self, begin, end, stop):
        """Publish the messages between bag times ``begin`` and ``end`` (ns) until ``stop``."""
        clock = PlaybackClock(begin, self.options.rate)
        ticker = None
        due = [begin]          # bag time (ns) of the next message to publish
        published = [begin]    # the last /clock (ns): it never runs backwards
        if self.clock_publisher is not None:
            def publish_clock():
                # Never ahead of the next message: a player that falls behind (a loaded
                # machine) holds the clock back too, so no subscriber sees time pass without
                # the messages recorded in it.
                published[0] = max(published[0], min(clock.bag_time(), due[0]))
                self.clock_publisher.publish(Clock(clock=_time_msg(published[0])))
            ticker = Ticker(1.0 / self.options.clock_hz, publish_clock)
        for message in self.reader.messages(set(self.publishers_by_topic), begin, end):
            due[0] = message.log_time
            wait_until(clock.due(message.log_time), ticker, sleep=_nap, stopped=stop.__bool__)
            if stop:
                return
            self.publishers_by_topic[message.topic].publish(message.data)
            self.published += 1


def _nap(seconds):
    """Sleep ``seconds``, at most one spin period, so that a stop is seen within 0.1 s."""
    time.sleep(min(seconds, runtime.SPIN_PERIOD))


def _time_msg(ns):
    return Time(sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000)


def parse_args(argv):
    """Parse the command line of ``player``."""
    parser = argparse.ArgumentParser(prog='player', description=__doc__.splitlines()[0])
    parser.add_argument('bag', help='bag directory or .mcap file')
    parser.add_argument('--rate', type=float, default=1.0, help='speed factor (default 1)')
    parser.add_argument('--clock', type=float, nargs='?', const=40.0, default=0.0, metavar='HZ',
                        help='publish /clock from the bag time (default 40 Hz)')
    parser.add_argument('--topics', nargs='+', metavar='TOPIC', help='play only these topics')
    parser.add_argument('--start', type=float, default=0.0, metavar='S',
                        help='begin this many seconds after the first message')
    parser.add_argument('--duration', type=float, metavar='S', help='play this many seconds')
    parser.add_argument('--loop', action='store_true', help='play again and again')
    parser.add_argument('--wait-for-subscribers', type=float, default=0.0, metavar='S',
                        help='first wait up to S seconds until every topic has a subscriber')
    parser.add_argument('--delay', type=float, default=0.0, metavar='S',
                        help='wait S seconds before playing (lets subscribers finish matching)')
    args = parser.parse_args(argv)
    try:
        options = PlaybackOptions(rate=args.rate, start=args.start, duration=args.duration,
                                  topics=tuple('/' + t.lstrip('/') for t in args.topics)
                                  if args.topics else None,
                                  loop=args.loop, clock_hz=args.clock)
    except PlaybackError as error:
        parser.error(str(error))
    return args, options


def main(args=None):
    """Play the bag given on the command line; exit 1 if it cannot be read or had problems."""
    argv = remove_ros_args(sys.argv if args is None else args)[1:]
    parsed, options = parse_args(argv)
    try:
        reader = BagReader(parsed.bag)
    except BagError as error:
        print(f'player: {error}', file=sys.stderr)
        return 1

    def play(node, stop):
        try:
            if parsed.wait_for_subscribers > 0 and not node.wait_for_subscribers(
                    parsed.wait_for_subscribers):
                node.get_logger().warning('not every topic has a subscriber; playing anyway')
            stop.wait(max(parsed.delay, 0.0))
            node.play(stop)
        finally:
            print(f'player: published {node.published} messages', flush=True)
        for problem in reader.problems:
            print(f'player: {problem}', file=sys.stderr)
        return 1 if reader.problems else 0

    return runtime.run_node(lambda: PlayerNode(reader, options), 'player', args, work=play)


if __name__ == '__main__':
    sys.exit(main())
