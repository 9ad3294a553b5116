"""The Foxglove bridge as a real process: DDS in, the Foxglove WebSocket protocol out."""
import json
import os
from pathlib import Path
import re
import socket
import struct
import time

from buoy_log.decode import Decoders
from buoy_log.interfaces import DefinitionStore
from buoy_msgs.msg import Depth, MissionState
from rclpy.qos import QoSProfile
from websockets.sync.client import connect

# foxglove-sdk speaks the Foxglove WebSocket protocol under the name foxglove.sdk.v1 (its
# messages are those of foxglove.websocket.v1); a client offers both, as Foxglove does.
SUBPROTOCOLS = ['foxglove.sdk.v1', 'foxglove.websocket.v1']
MESSAGE_DATA = 0x01     # binary opcode of a server's messageData
SERVING = re.compile(r'serving ws://[0-9.]+:(\d+)')


def bridge_executable():
    """Return the installed lib/buoy_log/foxglove_bridge (what `ros2 run` runs)."""
    for prefix in os.environ['AMENT_PREFIX_PATH'].split(os.pathsep):
        path = Path(prefix) / 'lib' / 'buoy_log' / 'foxglove_bridge'
        if path.is_file():
            return str(path)
    raise FileNotFoundError('buoy_log foxglove_bridge is not installed')


def listening_addresses(port):
    """Return the local IPv4 addresses with a TCP socket listening on ``port`` (/proc/net/tcp)."""
    found = set()
    for line in Path('/proc/net/tcp').read_text().splitlines()[1:]:
        local, state = line.split()[1], line.split()[3]
        address, local_port = local.split(':')
        if state == '0A' and int(local_port, 16) == port:
            found.add('.'.join(str(b) for b in reversed(bytes.fromhex(address))))
    return found


def start_bridge(processes, python, wait_until):
    """Start the bridge on a free port; return (process, port) once it serves."""
    bridge = processes.start([python, bridge_executable(), '--ros-args', '-p', 'port:=0',
                              '-p', 'discovery_period:=0.1'], name='foxglove_bridge')
    assert wait_until(
        lambda: SERVING.search(processes.output(bridge)) or bridge.poll() is not None, timeout=20)
    serving = SERVING.search(processes.output(bridge))
    assert serving, processes.output(bridge)
    return bridge, int(serving.group(1))


def exchange(client, until, work, timeout=20.0):
    """Read the server's messages (json dicts, or bytes) into ``until`` until it returns true."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        work()
        try:
            message = client.recv(timeout=0.05)
        except TimeoutError:
            continue
        if until(json.loads(message) if isinstance(message, str) else message):
            return True
    return False


def test_a_websocket_client_sees_depth_and_mission_state_live(
        processes, python, ros_node, wait_until):
    qos = QoSProfile(depth=10)
    depth = ros_node.create_publisher(Depth, 'depth', qos)
    bridge, port = start_bridge(processes, python, wait_until)
    assert listening_addresses(port) == {'127.0.0.1'}
    # A topic that appears once the bridge runs.
    mission = ros_node.create_publisher(MissionState, 'mission/state', qos)
    assert wait_until(lambda: depth.get_subscription_count() and mission.get_subscription_count(),
                      timeout=20, spin=ros_node), processes.output(bridge)

    channels = {}

    def advertised(message):
        if isinstance(message, dict) and message.get('op') == 'advertise':
            channels.update({channel['topic']: channel for channel in message['channels']})
        return {'/depth', '/mission/state'} <= set(channels)

    def publish():
        depth.publish(Depth(depth=3.25, pressure=133_900.0))
        mission.publish(MissionState(mode=MissionState.MODE_ARGO, phase=MissionState.PHASE_PARK,
                                     mission_name='live', target_depth=4.0))
        ros_node.executor.spin_once(timeout_sec=0.05)

    with connect(f'ws://127.0.0.1:{port}', subprotocols=SUBPROTOCOLS, open_timeout=10) as client:
        assert client.subprotocol == 'foxglove.sdk.v1'
        assert exchange(client, advertised, lambda: None), (channels, processes.output(bridge))
        store = DefinitionStore()
        for topic, type_name in (('/depth', 'buoy_msgs/msg/Depth'),
                                 ('/mission/state', 'buoy_msgs/msg/MissionState')):
            channel = channels[topic]
            assert (channel['encoding'], channel['schemaEncoding'], channel['schemaName']) == (
                'cdr', 'ros2msg', type_name)
            assert channel['schema'] == store.definition(type_name).text
        subscriptions = {1: '/depth', 2: '/mission/state'}
        client.send(json.dumps({'op': 'subscribe', 'subscriptions': [
            {'id': number, 'channelId': channels[topic]['id']}
            for number, topic in subscriptions.items()]}))
        received = {}

        def data(message):
            if isinstance(message, bytes) and message[0] == MESSAGE_DATA:
                subscription, _ = struct.unpack_from('<IQ', message, 1)
                received.setdefault(subscriptions[subscription], message[13:])
            return len(received) == len(subscriptions)

        assert exchange(client, data, publish), (received.keys(), processes.output(bridge))
    decoders = Decoders({channel['schemaName']: channel['schema']
                         for channel in channels.values()})
    got_depth = decoders.decode('buoy_msgs/msg/Depth', received['/depth'])
    got_mission = decoders.decode('buoy_msgs/msg/MissionState', received['/mission/state'])
    assert (got_depth.depth, got_depth.pressure) == (3.25, 133_900.0)
    assert (got_mission.mode, got_mission.phase, got_mission.mission_name,
            got_mission.target_depth) == (MissionState.MODE_ARGO, MissionState.PHASE_PARK,
                                          'live', 4.0)
    assert processes.stop(bridge) == 0, processes.output(bridge)


def test_an_address_that_is_not_an_ip_address_is_refused(processes, python):
    bridge = processes.start([python, bridge_executable(), '--ros-args', '-p',
                              'address:=shore.local'], name='foxglove_bridge')
    assert processes.exit_status(bridge, 20) == 2
    assert "parameter 'address' must be an IP address" in processes.output(bridge)


def test_a_port_in_use_is_reported_and_exits_1(processes, python):
    with socket.socket() as taken:
        taken.bind(('127.0.0.1', 0))
        taken.listen()
        port = taken.getsockname()[1]
        bridge = processes.start([python, bridge_executable(), '--ros-args', '-p',
                                  f'port:={port}'], name='foxglove_bridge')
        assert processes.exit_status(bridge, 20) == 1
    assert f'cannot listen on 127.0.0.1:{port}' in processes.output(bridge)
