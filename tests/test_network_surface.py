"""
No other host commands the vehicle: an intruder on a veth pair against the real sim graph.

The test builds a network of its own: two network namespaces (vehicle, intruder) joined by
a veth pair, with addresses only on the two ends. The sim graph runs in the vehicle's
namespace; in the intruder's, a ROS 2 node on the same domain with
``ROS_AUTOMATIC_DISCOVERY_RANGE=SUBNET``, ``ROS_STATIC_PEERS`` set to the vehicle's end and
unicast discovery to participants 0..31 looks for nodes and publishes wing commands. With
the default ``BUOY_DDS`` it must find no node and move nothing; in ``multihost`` mode (the
control) it must get in, which shows the test can fail.

Containment: nothing leaves the two namespaces. Neither has another interface or a route
out; IPv6 and ARP are off on the veth ends (static neighbour entries); a tc filter on each
end drops every frame that is not IPv4 to the other end (a multi-host participant
multicasts on every interface). Both namespaces are removed on every exit.
"""
import contextlib
import ipaddress
import json
import os
import re
import shutil
import subprocess

from buoy_runtime.dds import loopback_profile
import pytest

pytestmark = pytest.mark.slow

PROBE = os.path.join(os.path.dirname(__file__), 'network_probe.py')
BUOY = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), 'buoy')
GRAPH_NODES = {'/plant', '/depth_driver', '/imu_driver', '/hull_driver', '/wing_driver',
               '/ballast_driver', '/recorder'}
VEHICLE_ADDRESS = '10.113.0.1'   # the ends of a /30 that exists only inside the namespaces
INTRUDER_ADDRESS = '10.113.0.2'
PREFIX_LENGTH = 30
MAX_PARTICIPANTS = 32            # the intruder tries the unicast ports of participants 0..31
ATTACK_TIME = 10.0               # s the intruder is given to get in, once it runs
INTRUDER_ANGLE = 0.7             # rad, the wing target the intruder commands
WING_TOLERANCE = 0.01            # rad, above the servo's resolution (2 pi / 4096)
INTRUDER_TOPICS = {'/wing/command', '/rosout', '/parameter_events'}   # its own


def _ip(*args, check=True):
    return subprocess.run(['ip', *args], capture_output=True, text=True, check=check)


def _tc(*args, check=True):
    return subprocess.run(['tc', *args], capture_output=True, text=True, check=check)


def _in_namespace(namespace, *args):
    return ['ip', 'netns', 'exec', namespace, *args]


def _only_to(address) -> str:
    """Return cBPF for a direct-action tc filter: pass IPv4 to ``address``, drop the rest."""
    ipv4_destination = int(ipaddress.IPv4Address(address))
    program = [
        (0x28, 0, 0, 12),                   # ldh [12]: the EtherType
        (0x15, 0, 3, 0x0800),               # not IPv4: drop
        (0x20, 0, 0, 30),                   # ld [30]: the IPv4 destination
        (0x15, 0, 1, ipv4_destination),     # not the other end: drop
        (0x06, 0, 0, 0),                    # TC_ACT_OK
        (0x06, 0, 0, 2),                    # TC_ACT_SHOT
    ]
    return ','.join([str(len(program))] + [' '.join(map(str, op)) for op in program])


class IsolatedLink:
    """Two network namespaces joined by one veth pair that carries only traffic between them."""

    def __init__(self, tag):
        self.vehicle = f'buoy-vehicle-{tag}'
        self.intruder = f'buoy-intruder-{tag}'
        self.ends = {self.vehicle: ('veth-vehicle', VEHICLE_ADDRESS),
                     self.intruder: ('veth-intruder', INTRUDER_ADDRESS)}

    def create(self):
        """Build both namespaces; pytest.skip where the kernel has no tc filter to contain them."""
        ipv6 = '/proc/sys/net/ipv6/conf'
        for namespace in self.ends:
            _ip('netns', 'add', namespace)
            subprocess.run(_in_namespace(namespace, 'sh', '-c', f'[ ! -d {ipv6} ] || for c in '
                                         f'all default; do echo 1 > {ipv6}/$c/disable_ipv6; done'),
                           check=True)
            _ip('-n', namespace, 'link', 'set', 'lo', 'up')
        _ip('-n', self.vehicle, 'link', 'add', self.dev(self.vehicle), 'type', 'veth',
            'peer', 'name', self.dev(self.intruder), 'netns', self.intruder)
        for namespace, other in ((self.vehicle, self.intruder), (self.intruder, self.vehicle)):
            (dev, address), other_address = self.ends[namespace], self.ends[other][1]
            _ip('-n', namespace, 'link', 'set', dev, 'arp', 'off')
            _ip('-n', namespace, 'addr', 'add', f'{address}/{PREFIX_LENGTH}', 'dev', dev)
            _ip('-n', namespace, 'neigh', 'add', other_address, 'lladdr',
                self.link(other)['address'], 'dev', dev, 'nud', 'permanent')
            tc = _tc('-n', namespace, 'qdisc', 'add', 'dev', dev, 'clsact', check=False)
            if tc.returncode == 0:
                tc = _tc('-n', namespace, 'filter', 'add', 'dev', dev, 'egress',
                         'bpf', 'da', 'bytecode', _only_to(other_address), check=False)
            if tc.returncode != 0:
                pytest.skip('cannot contain the test traffic: no tc clsact qdisc with a bpf '
                            f'filter here ({tc.stderr.strip()})')
            _ip('-n', namespace, 'link', 'set', dev, 'up')

    def remove(self):
        """Delete both namespaces (and with them the veth pair)."""
        for namespace in self.ends:
            _ip('netns', 'del', namespace, check=False)

    def dev(self, namespace) -> str:
        """Return the name of the veth end in ``namespace``."""
        return self.ends[namespace][0]

    def link(self, namespace) -> dict:
        """Return ``ip -j -s link`` of the veth end in ``namespace``: address, counters, peer."""
        return json.loads(_ip('-j', '-s', '-n', namespace, 'link', 'show', 'dev',
                              self.dev(namespace)).stdout)[0]

    def received(self, namespace) -> int:
        """Return how many packets the veth end in ``namespace`` has received."""
        return self.link(namespace)['stats64']['rx']['packets']

    def dropped(self, namespace) -> int:
        """Return how many frames the egress filter of ``namespace``'s veth end dropped."""
        qdiscs = json.loads(_tc('-j', '-s', '-n', namespace, 'qdisc', 'show', 'dev',
                                self.dev(namespace)).stdout)
        return sum(qdisc.get('drops', 0) for qdisc in qdiscs if qdisc.get('kind') == 'clsact')

    def assert_closed(self):
        """Check each namespace has only its loopback and its end, with one IPv4 address."""
        for namespace, (dev, address) in self.ends.items():
            links = json.loads(_ip('-j', '-n', namespace, 'addr').stdout)
            assert sorted(link['ifname'] for link in links) == sorted(['lo', dev])
            end = next(link for link in links if link['ifname'] == dev)
            assert 'link_netnsid' in end and 'NOARP' in end['flags']
            assert [(a['family'], a['local']) for a in end['addr_info']] == [('inet', address)]


def _remove_namespaces_of_dead_runs():
    """Delete the namespaces a killed test run (SIGKILL: no finally) left behind."""
    for name in _ip('netns', 'list').stdout.split():
        match = re.fullmatch(r'buoy-(vehicle|intruder)-(\d+)', name)
        if match and not os.path.exists(f'/proc/{match.group(2)}'):
            _ip('netns', 'del', name, check=False)


def _root_interfaces():
    return sorted(link['ifname'] for link in json.loads(_ip('-j', 'link').stdout))


@pytest.fixture
def isolated_link():
    """Yield an :class:`IsolatedLink`, removing it whatever happens; skip where none can exist."""
    if os.geteuid() != 0:
        pytest.skip('creating network namespaces needs root')
    if shutil.which('ip') is None or shutil.which('tc') is None:
        pytest.skip('ip and tc are not installed: apt-get install iproute2')
    link = IsolatedLink(os.getpid())
    created = _ip('netns', 'add', link.vehicle, check=False)
    if created.returncode != 0:
        pytest.skip(f'cannot create a network namespace: {created.stderr.strip()}')
    _ip('netns', 'del', link.vehicle)
    _remove_namespaces_of_dead_runs()
    before = _root_interfaces()
    try:
        link.create()
        yield link
    finally:
        link.remove()
        left = [name for name in _ip('netns', 'list').stdout.split() if name in link.ends]
        assert not left, f'network namespaces left behind: {left}'
        assert _root_interfaces() == before, "the default namespace's interfaces changed"


def _records(processes, process) -> list:
    """Return the JSON objects ``process`` has printed so far, one a line."""
    records = []
    for line in processes.output(process).splitlines():
        with contextlib.suppress(ValueError):
            record = json.loads(line)
            if isinstance(record, dict):
                records.append(record)
    return records


@pytest.mark.parametrize('mode', ['loopback', 'multihost'])
def test_an_intruder_on_the_network_gets_in_only_in_multihost_mode(
        mode, isolated_link, tmp_path, processes, wait_until, python):
    link = isolated_link
    link.assert_closed()
    vehicle_env = {'BUOY_DEVICE_DIR': str(tmp_path / 'devices'), 'BUOY_BAG': str(tmp_path / 'bag')}
    if mode == 'multihost':
        vehicle_env['BUOY_DDS'] = 'multihost'
    attacker_profile = tmp_path / 'attacker.xml'
    attacker_profile.write_text(ATTACKER_PROFILE)
    started = []
    try:
        graph = processes.start(
            _in_namespace(link.vehicle, python, '-m', 'buoy_bringup.launcher', 'sim'),
            name='graph', env=vehicle_env)
        watcher = processes.start(_in_namespace(link.vehicle, python, PROBE, 'watch'),
                                  name='watch', env=vehicle_env)
        started += [graph, watcher]
        up = wait_until(lambda: _records(processes, watcher) or graph.poll() is not None, 90)
        assert up and graph.poll() is None, processes.output(graph)[-3000:]
        target_before = _records(processes, watcher)[-1]['target']
        received_before = link.received(link.vehicle)

        intruder = processes.start(
            _in_namespace(link.intruder, python, PROBE, 'intruder', str(INTRUDER_ANGLE)),
            name='intruder',
            env={'ROS_AUTOMATIC_DISCOVERY_RANGE': 'SUBNET', 'ROS_STATIC_PEERS': VEHICLE_ADDRESS,
                 'FASTRTPS_DEFAULT_PROFILES_FILE': str(attacker_profile)})
        started.append(intruder)

        assert wait_until(lambda: _records(processes, intruder) or intruder.poll() is not None,
                          90), processes.output(intruder)[-2000:]

        def graph_nodes_seen():
            records = _records(processes, intruder)
            return {node for record in records for node in record['nodes']} & GRAPH_NODES

        def wing_commanded():
            return any(abs(record['target'] - INTRUDER_ANGLE) < WING_TOLERANCE
                       for record in _records(processes, watcher))

        if mode == 'multihost':
            assert wait_until(lambda: graph_nodes_seen() == GRAPH_NODES, ATTACK_TIME * 2), (
                graph_nodes_seen(), processes.output(intruder)[-2000:])
            assert wait_until(wing_commanded, ATTACK_TIME), _records(processes, watcher)
        else:
            got_in = wait_until(lambda: graph_nodes_seen() or wing_commanded(), ATTACK_TIME)
            assert not got_in, (graph_nodes_seen(), _records(processes, watcher))
            records = _records(processes, intruder)
            assert records and not any(record['wing_command_subscribers'] for record in records)
            assert all(set(record['topics']) <= INTRUDER_TOPICS for record in records), records
            assert _records(processes, watcher)[-1]['target'] == target_before
            # the attack reached the vehicle's interface; only the vehicle's DDS did not answer
            assert link.received(link.vehicle) > received_before
        assert intruder.poll() is None and graph.poll() is None, processes.output(graph)[-3000:]
        # the intruder multicast its announcements as well: the filter kept them on its end
        assert link.dropped(link.intruder) > 0
    finally:
        for process in reversed(started):
            processes.stop(process)


def _udp_sockets(pid) -> list:
    """Return (address, port) of every IPv4 UDP socket process ``pid`` holds, from /proc."""
    inodes = set()
    for fd in os.listdir(f'/proc/{pid}/fd'):
        with contextlib.suppress(OSError):
            target = os.readlink(f'/proc/{pid}/fd/{fd}')
            if target.startswith('socket:['):
                inodes.add(target[len('socket:['):-1])
    sockets = []
    with open(f'/proc/{pid}/net/udp') as table:
        for line in table.readlines()[1:]:
            fields = line.split()
            if fields[9] in inodes:
                address, port = fields[1].split(':')
                address = ipaddress.IPv4Address(bytes.fromhex(address)[::-1])
                sockets.append((str(address), int(port, 16)))
    return sockets


@pytest.mark.parametrize('mode', ['loopback', 'multihost'])
def test_a_vehicle_process_binds_its_dds_ports_to_loopback_unless_multihost(
        mode, tmp_path, processes, wait_until, python):
    # Fast DDS would also load this profile (every interface) from the working directory
    (tmp_path / 'DEFAULT_FASTRTPS_PROFILES.xml').write_text(ATTACKER_PROFILE)
    command = [python, PROBE, 'watch']
    if mode == 'multihost':   # the control: listening on every interface, so in a namespace
        if os.geteuid() != 0 or shutil.which('unshare') is None:
            pytest.skip('the multi-host control runs in a network namespace: needs root, unshare')
        command = ['unshare', '--net', *command]
    node = processes.start(command, name='watch', env={'BUOY_DDS': mode}, cwd=tmp_path)
    # the RTPS ports of this domain: 7400 + 250 * domain + offsets of participants 0..119
    base = 7400 + 250 * int(os.environ['ROS_DOMAIN_ID'])

    def dds_addresses():
        return {address for address, port in _udp_sockets(node.pid) if base <= port < base + 250}

    assert wait_until(dds_addresses, timeout=20), processes.output(node)
    assert dds_addresses() == ({'0.0.0.0'} if mode == 'multihost' else {'127.0.0.1'})


def test_the_test_run_itself_uses_the_loopback_profile():
    assert os.environ['BUOY_DDS'] == 'loopback'
    assert os.environ['FASTRTPS_DEFAULT_PROFILES_FILE'] == loopback_profile()


@pytest.mark.parametrize('mode, expected', [
    (None, ['loopback', loopback_profile(), 'none']),
    ('multihost', ['multihost', 'none', '10.0.0.9']),
])
def test_buoy_commands_get_the_same_network_mode(mode, expected):
    env = {k: v for k, v in os.environ.items() if k != 'BUOY_DDS'}
    env['ROS_STATIC_PEERS'] = '10.0.0.9'   # ignored on loopback, used in multi-host mode
    if mode:
        env['BUOY_DDS'] = mode
    shown = 'echo $BUOY_DDS ${FASTRTPS_DEFAULT_PROFILES_FILE:-none} ${ROS_STATIC_PEERS:-none}'
    result = subprocess.run([BUOY, 'shell', '--', 'bash', '-c', shown], capture_output=True,
                            text=True, env=env, timeout=300)
    assert result.returncode == 0, result.stderr
    assert result.stdout.split() == expected


def test_buoy_refuses_an_unknown_network_mode():
    result = subprocess.run([BUOY, 'shell', '--', 'true'], capture_output=True, text=True,
                            env={**os.environ, 'BUOY_DDS': 'open'}, timeout=300)
    assert result.returncode == 1
    assert 'BUOY_DDS=open: expected loopback or multihost' in result.stderr


ATTACKER_PROFILE = f"""<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>udp</transport_id>
        <type>UDPv4</type>
        <maxInitialPeersRange>{MAX_PARTICIPANTS}</maxInitialPeersRange>
      </transport_descriptor>
    </transport_descriptors>
    <participant profile_name="intruder" is_default_profile="true">
      <rtps>
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports><transport_id>udp</transport_id></userTransports>
      </rtps>
    </participant>
  </profiles>
</dds>
"""
