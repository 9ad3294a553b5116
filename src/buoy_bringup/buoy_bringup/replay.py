"""
``./buoy replay BAG``: do fresh mission and safety nodes make the transitions a bag recorded.

It reads the bag's ``mission/events``, ``safety/events`` and ``mission/plan``, starts a fresh
``mission`` and ``safety`` node (buoy_control's installed executables, on simulation time,
with the parameters the recorded graph gave them: the ``graph.yaml`` beside or inside the bag
directory, ``./buoy demo`` writes one, else the installed ``sim`` graph, or ``--graph``), and
plays to them, with buoy_log's player and the bag's ``/clock`` at ``--rate``, every recorded
topic that they subscribe to and do not publish themselves (the drivers' sensor and actuator
states). At the bag times of the recorded mission starts, aborts and resets it calls the
same services with the same mission text. Then it compares the fresh nodes' events with the
recorded ones (:mod:`buoy_control.replay`) and prints the first divergence, or a summary.

Exit status: 0 the same transitions, 1 a divergence, 2 a bag that cannot be replayed (the
message says what is wrong) or a replay that could not run.
"""
import argparse
from dataclasses import dataclass, replace
import os
import pathlib
import struct
import subprocess
import sys
import tempfile
import threading
import time

from buoy_bringup.executables import ExecutableNotFound, find_executable
from buoy_bringup.graph import Graph, GraphError, load_graph
from buoy_bringup.launcher import Launcher
from buoy_control import replay
from buoy_log.decode import DecodeError, Decoders
from buoy_log.interfaces import MessageDefinition
from buoy_log.reader import BagError, BagReader
from buoy_log.writer import BagWriter
from buoy_msgs.msg import MissionEvent, MissionState
from buoy_msgs.srv import AbortMission, StartMission
from buoy_runtime import node as runtime
from buoy_runtime.entities import LeanEntities
import rclpy
from rclpy.impl.implementation_singleton import rclpy_implementation
from rclpy.node import Node
from rclpy.parameter import Parameter, parameter_value_to_python
from rclpy.parameter_client import AsyncParameterClient
from rclpy.qos import QoSProfile, ReliabilityPolicy
from std_srvs.srv import Trigger

EXIT_SAME, EXIT_DIVERGED, EXIT_UNUSABLE = 0, 1, 2
DEFAULT_RATE = 4.0        # bag seconds per wall second: a 1 s stale limit is 0.25 s of wall time
DEFAULT_CLOCK_HZ = 100.0  # /clock messages per wall second
SETUP_TIMEOUT = 60.0      # wall s for the fresh nodes to come up and be seen
SETTLE = 0.5              # wall s the fresh nodes' topics must stay unchanged to be complete
DRAIN_TIMEOUT = 2.0       # wall s after the player ends for the fresh nodes' last events
MISSION_EVENT = 'buoy_msgs/msg/MissionEvent'
MISSION_STATE = 'buoy_msgs/msg/MissionState'
DEPTH = 'buoy_msgs/msg/Depth'
PLAN_TYPE = 'std_msgs/msg/String'
FRESH_NODES = ('mission', 'safety')      # buoy_control executables, also their node names
NOT_PLAYED = {'/clock', '/parameter_events', '/rosout'}
HEADER_FIRST = 'std_msgs/Header header'
CDR_LITTLE_ENDIAN = 1     # second byte of the CDR encapsulation header


@dataclass
class Recording:
    """What a bag says about a run: its transitions, mission texts, topics and time span (s)."""

    bag: pathlib.Path
    directory: pathlib.Path
    namespace: str                # the graph's namespace ('' or '/name')
    transitions: list             # replay.Transition of both streams, in order
    plans: list                   # the accepted mission texts, in order
    topics: dict                  # name -> (type, first time s, last time s)
    start: float                  # s, first message
    lateness: float               # s, how late the recorded mission node heard the depth
    stall: float                  # s, how long it went quiet beyond its report period

    def topic(self, relative):
        """Return the absolute name of a topic of the recorded graph."""
        return f'{self.namespace}/{relative}'


def read_recording(path) -> Recording:
    """Read the events and mission texts of a bag; ReplayError naming what is wrong."""
    try:
        reader = BagReader(path)
    except BagError as error:
        raise replay.ReplayError(str(error)) from None
    infos, _, definitions = reader.topics()
    if reader.problems and not infos:
        raise replay.ReplayError(f'{path}: not a bag: ' + '; '.join(reader.problems))
    if reader.problems:
        raise replay.ReplayError(
            f'{path}: not a whole bag:\n  ' + '\n  '.join(reader.problems)
            + f'\n(`./buoy recover {path}` makes it whole; then replay it)')
    events = [name for name, info in infos.items() if info.type == MISSION_EVENT]
    mission_topic = next((name for name in events if name.endswith('/mission/events')), None)
    if mission_topic is None:
        raise replay.ReplayError(
            f'{path}: no mission/events topic ({MISSION_EVENT}): not a recording of the '
            f"mission node (topics: {', '.join(sorted(infos)) or 'none'})")
    namespace = mission_topic[:-len('/mission/events')]
    streams = {mission_topic: replay.MISSION, f'{namespace}/safety/events': replay.SAFETY}
    for name in streams:
        if name not in infos:
            raise replay.ReplayError(f'{path}: no {name} topic ({MISSION_EVENT}): not a '
                                     'recording of the mission and safety nodes')
    plan_topic = f'{namespace}/mission/plan'
    depths = {f'{namespace}/depth': (DEPTH, []), f'{namespace}/mission/state': (MISSION_STATE, [])}
    decoders = Decoders(definitions)
    transitions, plans, spans = [], [], {}
    try:
        for message in reader.messages():
            seconds = message.log_time * 1e-9
            first, last = spans.get(message.topic, (seconds, seconds))
            spans[message.topic] = (min(first, seconds), max(last, seconds))
            if message.topic in streams:
                transitions.append(replay.transition_of(
                    streams[message.topic], decoders.decode(MISSION_EVENT, message.data)))
            elif message.topic == plan_topic and message.type == PLAN_TYPE:
                plans.append(decoders.decode(PLAN_TYPE, message.data).data)
            elif message.topic in depths and message.type == depths[message.topic][0]:
                decoded = decoders.decode(message.type, message.data)
                stamp = decoded.header.stamp
                depths[message.topic][1].append((stamp.sec + stamp.nanosec * 1e-9,
                                                 decoded.depth))
    except DecodeError as error:
        raise replay.ReplayError(f'{path}: {error}') from None
    samples, reports = (series for _, series in depths.values())
    if not any(t.stream == replay.MISSION and t.kind == replay.MISSION_STARTED
               for t in transitions):
        raise replay.ReplayError(f'{path}: {mission_topic} holds no mission start: nothing '
                                 'to replay')
    topics = {name: (infos[name].type, *spans[name]) for name in spans}
    report_times = [t for t, _ in reports if t > 0]     # 0: reported before the first /clock
    return Recording(pathlib.Path(path), reader.directory, namespace, transitions, plans,
                     topics, min(first for _, first, _ in topics.values()),
                     replay.lateness(samples, reports), replay.stall(report_times))


def header_stamp(data):
    """Return the stamp (ns) of the std_msgs/Header a CDR message starts with."""
    order = '<' if data[1] == CDR_LITTLE_ENDIAN else '>'
    sec, nanosec = struct.unpack_from(order + 'iI', data, 4)
    return sec * 1_000_000_000 + nanosec


def _starts_with_header(definition):
    fields = [line.split('#')[0].strip() for line in definition.splitlines()]
    return next((line for line in fields if line), '') == HEADER_FIRST


def sampled_copy(bag, topics, directory):
    """
    Copy ``topics`` of ``bag`` into a new bag ``directory``, each message at its header stamp.

    The recorder logs a message when it receives it, which under load is later (here up to
    0.7 s of simulation time at 3x) and in bursts; the mission node received it when the
    driver published it. Played at the drivers' stamps (the sample times), the fresh nodes
    see what the recorded nodes saw; a topic without a header keeps its log times. Returns
    the time (s) of the last message.
    """
    reader = BagReader(bag)
    infos, _, definitions = reader.topics()
    writer = BagWriter(directory)
    stamped = set()
    for name in topics:
        info = infos[name]
        text = definitions[info.type]
        writer.add_topic(info, MessageDefinition(info.type, 'ros2msg', text,
                                                 info.type_description_hash))
        if _starts_with_header(text):
            stamped.add(name)
    messages = sorted(
        ((header_stamp(m.data) if m.topic in stamped else m.log_time), m.topic, m.data)
        for m in reader.messages(set(topics)))
    for log_time, topic, data in messages:
        writer.write(topic, data, log_time)
    writer.close()
    return messages[-1][0] * 1e-9


def fresh_graph(recording, requested=None) -> Graph:
    """Return a Graph of the recorded mission and safety nodes, on simulation time."""
    candidates = [recording.directory / 'graph.yaml', recording.directory.parent / 'graph.yaml']
    path = requested or next((str(p) for p in candidates if p.is_file()), 'sim')
    graph = load_graph(path)
    specs = []
    for executable in FRESH_NODES:
        spec = next((s for s in graph.nodes if s.package == 'buoy_control'
                     and s.executable == executable), None)
        if spec is None:
            raise GraphError(f'{graph.path}: no buoy_control {executable} node to replay')
        specs.append(replace(spec, use_sim_time=True, required=True, respawn=False))
    return Graph(graph.path, graph.description, graph.grace_period, tuple(specs))


def node_inputs(node, full_names):
    """
    Return the topics that the nodes ``full_names`` subscribe to and none of them publishes.

    As ``node`` sees the graph now (sorted, without /clock, /parameter_events and /rosout):
    for the mission and safety nodes, the drivers' outputs they act on. None while one of
    them is not discovered yet.
    """
    subscribed, published = set(), set()
    for full_name in full_names:
        namespace, _, name = full_name.rpartition('/')
        namespace = namespace or '/'
        try:
            subscribed |= {topic for topic, _ in
                           node.get_subscriber_names_and_types_by_node(name, namespace)}
            published |= {topic for topic, _ in
                          node.get_publisher_names_and_types_by_node(name, namespace)}
        except rclpy_implementation.NodeNameNonExistentError:
            return None
    return sorted(subscribed - published - NOT_PLAYED)


class ReplayNode(LeanEntities, Node):
    """This process's node: the bag's clock, the operator's service calls, the fresh events."""

    def __init__(self, recording, commands, graph):
        super().__init__('replay', parameter_overrides=[Parameter('use_sim_time', value=True)])
        self.recording = recording
        self.commands = list(commands)
        self.fresh = [spec.full_name for spec in graph.nodes]
        self.replayed = []
        self.reports = []            # s, stamps of the fresh mission node's mission/state
        self.pending = None
        qos = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE)
        self.create_subscription(MissionState, recording.topic('mission/state'),
                                 self.on_state, qos)
        for relative, stream in (('mission/events', replay.MISSION),
                                 ('safety/events', replay.SAFETY)):
            self.create_subscription(
                MissionEvent, recording.topic(relative),
                lambda event, stream=stream: self.on_event(stream, event), qos)
        types = {'mission/start': StartMission, 'mission/abort': AbortMission,
                 'safety/abort': AbortMission, 'mission/reset': Trigger, 'safety/reset': Trigger}
        self.callers = {name: self.create_client(kind, recording.topic(name))
                        for name, kind in types.items()}
        self.requests = {'mission/start': lambda text: StartMission.Request(mission_yaml=text),
                         'mission/abort': lambda reason: AbortMission.Request(reason=reason),
                         'safety/abort': lambda reason: AbortMission.Request(reason=reason),
                         'mission/reset': lambda _: Trigger.Request(),
                         'safety/reset': lambda _: Trigger.Request()}

    def spin(self, seconds=0.02):
        """Handle what arrived, for at most ``seconds`` of wall time."""
        rclpy.spin_once(self, timeout_sec=seconds)

    def now(self):
        """Return the bag time (s) the player's /clock says."""
        return self.get_clock().now().nanoseconds * 1e-9

    def on_state(self, state):
        if state.header.stamp.sec or state.header.stamp.nanosec:
            self.reports.append(state.header.stamp.sec + state.header.stamp.nanosec * 1e-9)

    def on_event(self, stream, event):
        transition = replay.transition_of(stream, event)
        self.replayed.append(transition)
        print(f'replay:   {transition.describe(self.recording.start)}', flush=True)

    def ready(self):
        """Whether every service of the fresh nodes answers."""
        return all(client.service_is_ready() for client in self.callers.values())

    def fresh_inputs(self):
        """Topics a fresh node subscribes to and none of them publishes (sorted)."""
        return node_inputs(self, self.fresh)

    def parameter(self, full_name, name):
        """Return one parameter's value of a fresh node (or None if it does not answer)."""
        client = AsyncParameterClient(self, full_name)
        if not client.wait_for_services(timeout_sec=SETUP_TIMEOUT):
            return None
        future = client.get_parameters([name])
        rclpy.spin_until_future_complete(self, future, timeout_sec=SETUP_TIMEOUT)
        if not future.done() or not future.result().values:
            return None
        return parameter_value_to_python(future.result().values[0])

    def issue_due_commands(self):
        """Call the next operator command's service once the bag's clock reaches its time."""
        if self.pending is not None:
            command, future = self.pending
            if not future.done():
                return
            reply = future.result()
            if not reply.success:
                print(f'replay: {command.service} refused: {reply.message}', flush=True)
            self.pending = None
        if self.commands and self.now() >= self.commands[0].time:
            command = self.commands.pop(0)
            print(f'replay: {command.describe(self.recording.start)}', flush=True)
            self.pending = (command, self.callers[command.service].call_async(
                self.requests[command.service](command.argument)))


def parse_args(argv):
    parser = argparse.ArgumentParser(prog='replay', description=__doc__.split('\n\n')[0].strip())
    parser.add_argument('bag', help='bag directory or .mcap file (e.g. runs/latest/bag)')
    parser.add_argument('--rate', type=float, default=DEFAULT_RATE,
                        help='bag seconds per wall second (default %(default)g)')
    parser.add_argument('--clock', type=float, default=DEFAULT_CLOCK_HZ, metavar='HZ',
                        help='/clock messages per wall second (default %(default)g)')
    parser.add_argument('--tolerance', type=float, metavar='S',
                        help='largest time difference of a transition, s (default: two control '
                        'periods, one /clock step and how late the recorded mission node heard '
                        'the depth)')
    parser.add_argument('--graph', metavar='GRAPH', help='the graph whose mission and safety '
                        "nodes' parameters to use (default: graph.yaml beside the bag, else sim)")
    parser.add_argument('--log', metavar='FILE', help="write the fresh nodes' and the player's "
                        'output here (default: a temporary file, shown if they fail)')
    args = parser.parse_args(argv)
    if not 0.01 <= args.rate <= 100.0:
        parser.error(f'--rate must be 0.01..100, got {args.rate:g}')
    if not 1.0 <= args.clock <= 1000.0:
        parser.error(f'--clock must be 1..1000 Hz, got {args.clock:g}')
    if args.tolerance is not None and not args.tolerance > 0:
        parser.error(f'--tolerance must be positive, got {args.tolerance:g}')
    return args


def _fail(message):
    print(f'replay: {message}', file=sys.stderr, flush=True)
    return EXIT_UNUSABLE


def main(argv=None) -> int:
    """Replay the bag given on the command line; return the exit status."""
    args = parse_args(sys.argv[1:] if argv is None else argv)
    try:
        recording = read_recording(args.bag)
        mission_events = [t for t in recording.transitions if t.stream == replay.MISSION]
        safety_events = [t for t in recording.transitions if t.stream == replay.SAFETY]
        commands = replay.operator_commands(mission_events, safety_events, recording.plans)
        graph = fresh_graph(recording, args.graph)
        player = find_executable('buoy_log', 'player')
    except (replay.ReplayError, GraphError, ExecutableNotFound, LookupError) as error:
        return _fail(error)
    print(f'replay: {recording.bag}: {len(mission_events)} mission and {len(safety_events)} '
          f'safety events, {len(commands)} operator commands; fresh mission and safety nodes '
          f'with the parameters of {graph.path}', flush=True)
    with tempfile.TemporaryDirectory(prefix='buoy-replay-') as work:
        log_path = pathlib.Path(args.log or os.path.join(work, 'replay.log'))
        with open(log_path, 'ab') as log:
            def note(text):
                log.write(f'[replay] {text}\n'.encode())
                log.flush()
            try:
                launcher = Launcher(graph, out=log, log=note)
            except ExecutableNotFound as error:
                return _fail(error)
            played = pathlib.Path(work) / 'played'
            status = runtime.run_node(
                lambda: ReplayNode(recording, commands, graph), 'replay', args=[],
                work=lambda node, stop: Replay(args, node, launcher, player, log,
                                               played).run(stop))
        if status == EXIT_UNUSABLE and not args.log:
            print(log_path.read_text(errors='replace')[-3000:], file=sys.stderr)
    return status


class Replay:
    """One replay: the fresh nodes (a Launcher in a thread), the player, the comparison."""

    def __init__(self, args, node, launcher, player, log, played):
        self.args, self.node, self.player, self.log = args, node, player, log
        self.played = played      # the bag directory to write and play
        self.graph = launcher.graph
        self.recording = node.recording
        self.launcher = launcher
        self.nodes = threading.Thread(target=self.launcher.run, daemon=True)
        self.playing = None

    def run(self, stop):
        """Start the fresh nodes, play, compare; return the exit status."""
        self.nodes.start()
        try:
            return self._run(stop)
        finally:
            if self.playing is not None and self.playing.poll() is None:
                self.playing.terminate()
                self.playing.wait()
            self.launcher.request_stop()
            self.nodes.join()

    def _run(self, stop):
        args, node, recording = self.args, self.node, self.recording
        deadline = time.monotonic() + SETUP_TIMEOUT
        while not node.ready():
            if time.monotonic() > deadline or not self.nodes.is_alive() or stop:
                return _fail('the fresh mission and safety nodes did not come up')
            node.spin()
        inputs, since = node.fresh_inputs(), time.monotonic()
        while inputs is None or time.monotonic() - since < SETTLE:
            if time.monotonic() > deadline:
                return _fail('the fresh mission and safety nodes were not seen in the graph')
            node.spin()
            if node.fresh_inputs() != inputs:
                inputs, since = node.fresh_inputs(), time.monotonic()
        missing = [name for name in inputs if name not in recording.topics]
        if missing:
            return _fail(f"{recording.bag}: no {', '.join(missing)}: the fresh nodes need "
                         'them (a bag of the whole mission graph has them)')
        control_rate = node.parameter(self.graph.nodes[0].full_name, 'control_rate')
        check_rate = node.parameter(self.graph.nodes[1].full_name, 'check_rate')
        if control_rate is None or check_rate is None:
            return _fail('the fresh nodes do not answer parameter requests')
        period = 1.0 / min(control_rate, check_rate)
        tolerance = args.tolerance or replay.default_tolerance(
            period, args.rate / args.clock, recording.lateness + recording.stall)
        print(f'replay: time tolerance {tolerance:.3f} s' + ('' if args.tolerance else (
            f': 2 control periods of {period:g} s, a /clock step of {args.rate / args.clock:g} '
            f's, and the recorded mission node heard the depth up to '
            f'{recording.lateness:.3f} s late and went quiet up to {recording.stall:.3f} s; '
            'plus any time the fresh mission node goes quiet')), flush=True)
        end = sampled_copy(recording.bag, inputs, self.played)
        print(f"replay: playing {', '.join(inputs)} with /clock at {args.rate:g}x "
              f'({end - recording.start:.0f} s of bag time)', flush=True)
        wall_start = time.monotonic()
        self.playing = subprocess.Popen(
            [str(self.player), str(self.played), '--rate', str(args.rate), '--clock',
             str(args.clock), '--wait-for-subscribers', str(SETUP_TIMEOUT), '--topics', *inputs,
             '--ros-args', '-r', '__node:=replay_player'], stdout=self.log,
            stderr=subprocess.STDOUT)
        while self.playing.poll() is None or node.pending is not None:
            if not self.nodes.is_alive():
                return _fail('a fresh node stopped during the replay')
            if stop:
                return _fail('interrupted')
            node.spin()
            node.issue_due_commands()
        if self.playing.returncode != 0:
            return _fail(f'the player failed (exit {self.playing.returncode})')
        wall_time = time.monotonic() - wall_start
        count, quiet_since = len(node.replayed), time.monotonic()
        while time.monotonic() - quiet_since < DRAIN_TIMEOUT and not stop:
            node.spin()
            if len(node.replayed) != count:
                count, quiet_since = len(node.replayed), time.monotonic()
        fresh_stall = replay.stall(sorted(node.reports))
        if fresh_stall > 0 and not args.tolerance:
            tolerance += fresh_stall
            print(f'replay: the fresh mission node went quiet up to {fresh_stall:.3f} s: time '
                  f'tolerance {tolerance:.3f} s', flush=True)
        return _report(recording, node, tolerance, end, wall_time)


def _report(recording, node, tolerance, end, wall_time):
    """Print the comparison; return the exit status."""
    result = replay.compare(recording.transitions, node.replayed, tolerance, until=end)
    if node.commands:
        print(f'replay: {len(node.commands)} operator commands after the end of the bag '
              'were not issued', flush=True)
    if not result.same:
        print(f'replay: DIVERGED: {result.divergence.describe(recording.start)}', flush=True)
        if result.divergence.recorded and result.divergence.replayed and (
                result.divergence.recorded.key == result.divergence.replayed.key):
            print('replay: (only the time differs: a loaded machine delays the fresh nodes; '
                  'a lower --rate may help)', flush=True)
        return EXIT_DIVERGED
    ignored = f', {result.ignored} after the end of the bag ignored' if result.ignored else ''
    print(f'replay: OK: the same {result.matched[replay.MISSION]} mission and '
          f'{result.matched[replay.SAFETY]} safety transitions, in order, largest time '
          f'difference {result.largest_offset:.3f} s (tolerance {tolerance:.3f} s){ignored}; '
          f'{end - recording.start:.0f} s of bag replayed in {wall_time:.0f} s', flush=True)
    return EXIT_SAME


if __name__ == '__main__':
    sys.exit(main())
