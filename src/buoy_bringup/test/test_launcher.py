"""``./buoy up``: real processes, real DDS, real signals."""
import re
import signal
import sys

import yaml

LAUNCHER = [sys.executable, '-m', 'buoy_bringup.launcher']


def graph_file(tmp_path, nodes, grace_period=3.0):
    path = tmp_path / 'graph.yaml'
    path.write_text(yaml.safe_dump({'grace_period': grace_period, 'nodes': nodes}))
    return str(path)


def talker(**fields):
    return {'name': 'talker', 'package': 'chatter', 'executable': 'talker', **fields}


def listener(**fields):
    return {'name': 'listener', 'package': 'chatter', 'executable': 'listener', **fields}


def started_pids(output):
    return {name: int(pid) for name, pid in re.findall(r'started (\S+) \(pid (\d+)\)', output)}


def alive(pid):
    """Return True while ``pid`` runs (a zombie waiting to be reaped counts as gone)."""
    try:
        with open(f'/proc/{pid}/stat') as stat:
            return stat.read().rsplit(')', 1)[1].split()[0] != 'Z'
    except FileNotFoundError:
        return False


def test_two_nodes_talk_and_sigint_stops_both(tmp_path, chatter_prefix, processes, wait_until):
    up = processes.start(LAUNCHER + [graph_file(tmp_path, [talker(), listener()])], name='up')
    assert wait_until(
        lambda: '[listener] heard hello' in processes.output(up), timeout=20
    ), processes.output(up)
    pids = started_pids(processes.output(up))
    assert set(pids) == {'talker', 'listener'}
    up.send_signal(signal.SIGINT)
    assert processes.exit_status(up, 10) == 0, processes.output(up)
    assert not any(alive(pid) for pid in pids.values())


def test_a_required_node_that_dies_stops_the_graph(tmp_path, chatter_prefix, processes):
    nodes = [talker(required=True, parameters=[{'exit_after': 1.0, 'exit_code': 3}]), listener()]
    up = processes.start(LAUNCHER + [graph_file(tmp_path, nodes)], name='up')
    status = processes.exit_status(up, 20)
    output = processes.output(up)
    assert status != 0, output
    assert 'talker exited with code 3' in output and 'talker is required' in output
    assert not any(alive(pid) for pid in started_pids(output).values())


def test_a_respawned_node_comes_back(tmp_path, chatter_prefix, processes, wait_until):
    nodes = [talker(respawn=True, respawn_delay=0.2, parameters=[{'exit_after': 0.5}]), listener()]
    up = processes.start(LAUNCHER + [graph_file(tmp_path, nodes)], name='up')
    assert wait_until(
        lambda: processes.output(up).count('respawning talker') >= 2, timeout=30
    ), processes.output(up)
    up.send_signal(signal.SIGTERM)
    assert processes.exit_status(up, 10) == 0


def test_a_node_ignoring_sigint_is_killed_after_the_grace_period(
    tmp_path, chatter_prefix, processes, wait_until
):
    stubborn = chatter_prefix / 'lib/chatter/stubborn'
    stubborn.write_text(
        f'#!{sys.executable}\nimport signal, time\n'
        'signal.signal(signal.SIGINT, signal.SIG_IGN)\n'
        'signal.signal(signal.SIGTERM, signal.SIG_IGN)\n'
        'print("ready", flush=True)\ntime.sleep(600)\n'
    )
    stubborn.chmod(0o755)
    nodes = [{'name': 'stubborn', 'package': 'chatter', 'executable': 'stubborn'}]
    up = processes.start(LAUNCHER + [graph_file(tmp_path, nodes, grace_period=0.5)], name='up')
    assert wait_until(lambda: '[stubborn] ready' in processes.output(up), timeout=10)
    pid = started_pids(processes.output(up))['stubborn']
    up.send_signal(signal.SIGINT)
    assert processes.exit_status(up, 10) == 0
    assert 'SIGKILL to stubborn' in processes.output(up)
    assert not alive(pid)


def test_children_die_with_a_killed_launcher(tmp_path, chatter_prefix, processes, wait_until):
    up = processes.start(LAUNCHER + [graph_file(tmp_path, [talker(), listener()])], name='up')
    assert wait_until(lambda: len(started_pids(processes.output(up))) == 2, timeout=10)
    pids = started_pids(processes.output(up))
    up.kill()
    up.wait()
    assert wait_until(lambda: not any(alive(pid) for pid in pids.values()), timeout=10)


def test_a_malformed_graph_is_refused_with_the_field(tmp_path, chatter_prefix, processes):
    path = graph_file(tmp_path, [talker(respawn_delay='later')])
    up = processes.start(LAUNCHER + [path], name='up')
    assert processes.exit_status(up, 20) == 2
    output = processes.output(up)
    assert path in output and "node 'talker'" in output and "'respawn_delay'" in output


def test_an_unknown_executable_is_named(tmp_path, chatter_prefix, processes):
    up = processes.start(
        LAUNCHER + [graph_file(tmp_path, [talker(executable='shouter')])], name='up'
    )
    assert processes.exit_status(up, 20) == 2
    assert "no executable 'shouter' in package 'chatter'" in processes.output(up)
