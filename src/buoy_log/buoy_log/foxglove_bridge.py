"""
foxglove_bridge: serve the graph's topics live over the Foxglove WebSocket protocol.

Thin node over the foxglove-sdk server: periodic discovery advertises each topic with a
publisher as one channel (message encoding ``cdr``, schema encoding ``ros2msg`` with the
full definition text the recorder stores in its bags, buoy_log.interfaces) and subscribes to
it raw (``raw=True``), so the CDR goes to the clients as DDS delivered it. The server is
read-only: it advertises no capability, so a client can neither publish nor call services.
It listens on 127.0.0.1 unless ``address`` says otherwise (docs/network.md).
"""
import ipaddress

from buoy_runtime import node
from buoy_runtime.parameters import declare, floating, integer, ParameterError, text, \
    text_list
import foxglove
from rclpy.clock import Clock, ClockType
from rclpy.node import Node

from .interfaces import DefinitionStore
from .qos import QosProfile
from .rclpy_qos import discovered_topic, to_rclpy
from .recording import subscription_qos, TopicSelector

QUEUE_DEPTH = 10   # a live view wants the latest messages, not a backlog
PARAMETERS = (   # all read-only: they are read once, at start-up
    text('address', '127.0.0.1', 'IP address the WebSocket server listens on; 127.0.0.1: this '
         'machine only; 0.0.0.0: every interface (anyone who reaches it sees every topic)',
         read_only=True),
    integer('port', 8765, 'TCP port of the WebSocket server; 0: any free port (logged)', 0,
            65535, read_only=True),
    text_list('topics', [], 'topic names to serve; empty together with regex: every topic',
              read_only=True),
    text('regex', '', 'serve the topics this regular expression matches (re.search)',
         read_only=True),
    text('exclude', '', 'never serve topics this regular expression matches', read_only=True),
    floating('discovery_period', 1.0, 's, how often to look for new topics', 0.05, 60.0,
             read_only=True),
)


class ServerStartError(RuntimeError):
    """The WebSocket server could not start (port taken, address not of this machine)."""


def listen_address(value):
    """Return ``value`` if it is an IP address; ParameterError naming ``address`` otherwise."""
    try:
        return str(ipaddress.ip_address(value))
    except ValueError:
        raise ParameterError('address', f"must be an IP address (e.g. 127.0.0.1), got '{value}'") \
            from None


class FoxgloveBridgeNode(Node):
    """Serves every matching topic to Foxglove clients until shut down."""

    def __init__(self):
        super().__init__('foxglove_bridge')
        value = declare(self, PARAMETERS)
        address = listen_address(value['address'])
        self.selector = TopicSelector(value['topics'], value['regex'], value['exclude'])
        self.store = DefinitionStore()
        self.live = foxglove.Context()
        self.channels = {}
        self.skipped = set()
        try:
            self.server = foxglove.start_server(
                name='buoy', host=address, port=value['port'], capabilities=[],
                context=self.live)
        except RuntimeError as error:   # the SDK's FoxgloveError: the port is taken, say
            raise ServerStartError(f'cannot listen on {address}:{value["port"]}: {error}') \
                from error
        if not ipaddress.ip_address(address).is_loopback:
            self.get_logger().warning(
                f'listening on {address}, not loopback: whoever reaches it sees every topic')
        host = f'[{address}]' if ':' in address else address    # an IPv6 address
        self.get_logger().info(f'serving ws://{host}:{self.server.port}')
        steady = Clock(clock_type=ClockType.STEADY_TIME)
        self.create_timer(value['discovery_period'], self.discover, clock=steady)
        self.discover()

    def discover(self):
        """Advertise and subscribe to every wanted topic that appeared since the last look."""
        for name, types in self.get_topic_names_and_types():
            if name in self.channels or name in self.skipped or not self.selector.wants(name):
                continue
            publishers = self.get_publishers_info_by_topic(name)
            if publishers:
                self.serve(name, types, publishers)

    def serve(self, name, types, publishers):
        """Advertise topic ``name`` as a channel and forward its raw CDR messages to it."""
        topic = discovered_topic(self, self.store, name, types, publishers, 'serving')
        if topic is None:
            self.skipped.add(name)
            return
        schema = foxglove.Schema(name=topic.type_name, encoding=topic.definition.encoding,
                                 data=topic.definition.text.encode())
        channel = foxglove.Channel(name, schema=schema, message_encoding='cdr',
                                   context=self.live)
        self.channels[name] = channel
        clock = self.get_clock()

        def forward(data):
            channel.log(data, log_time=clock.now().nanoseconds)

        reliability, durability = subscription_qos(topic.offered)
        qos = to_rclpy(QosProfile(depth=QUEUE_DEPTH, reliability=reliability,
                                  durability=durability))
        self.create_subscription(topic.message_type, name, forward, qos, raw=True)
        self.get_logger().info(f'serving {name} [{topic.type_name}]')

    def destroy_node(self):
        """Stop the server (clients are disconnected), then destroy the node."""
        self.server.stop()
        return super().destroy_node()


def main(args=None):
    """Serve until SIGINT or SIGTERM; exit 1 if the server cannot listen, 2 on a bad parameter."""
    node.main(FoxgloveBridgeNode, 'foxglove_bridge', args, start_errors=(ServerStartError,))


if __name__ == '__main__':
    main()
