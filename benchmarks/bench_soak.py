"""
Soak: the whole ``sim`` graph at a high speed factor for hours of simulation time.

The installed ``sim`` graph runs at SPEED (``BUOY_SOAK_SPEED``, default 10x) and flies
buoy_control's ``tank_demo.yaml`` again and again (a new start as soon as the last one ended)
until DURATION seconds of simulation time have passed (``BUOY_SOAK_SECONDS``, default 7200,
two hours). Every SAMPLE_PERIOD wall seconds it reads each node's resident memory. At the end
it checks:

- no node died or was respawned (the launcher's log), and every mission ended (complete or
  aborted, with the cause);
- no message was lost between the drivers and the bag: the recorder wrote every message it
  received, and each driver topic's count per simulation minute never falls below RATE_SHARE
  of its median (a dropped stretch shows as a short minute);
- memory: each node's resident size over the last half of the run against the first half.

Figures: the simulation seconds flown beside the duration asked for; the messages lost
beside those recorded; the largest memory growth of a node beside that node's size.
"""
import collections
import os
import pathlib
import statistics
import sys
import tempfile
import time

from ament_index_python.packages import get_package_share_directory
from buoy_bringup.graph import resolve_graph_path
from buoy_log.reader import BagReader
from buoy_msgs.msg import MissionState
from buoy_msgs.srv import StartMission
from diagnostic_msgs.msg import DiagnosticArray
from graph_run import run_graph, spin_until, Watcher
import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.parameter import Parameter
from report import HIGHER, LOWER, report
import yaml

SPEED = float(os.environ.get('BUOY_SOAK_SPEED', '10'))
DURATION = float(os.environ.get('BUOY_SOAK_SECONDS', '7200'))
SAMPLE_PERIOD = 30.0      # wall s between memory samples
READY_TIMEOUT = 120.0     # wall s for the graph to come up
RATE_SHARE = 0.97         # of a topic's median per-minute count that counts as no loss
DRIVER_TOPICS = ('/depth', '/pressure', '/imu/data', '/hull/status', '/wing/state',
                 '/ballast/state')
FINAL = (MissionState.PHASE_COMPLETE, MissionState.PHASE_ABORT)


def resident_mb(pid: int) -> float:
    """Return a process's resident memory, MB (0 if it is gone)."""
    try:
        for line in pathlib.Path(f'/proc/{pid}/status').read_text().splitlines():
            if line.startswith('VmRSS:'):
                return int(line.split()[1]) / 1024
    except OSError:
        pass
    return 0.0


def nodes_of(launcher_pid: int) -> dict:
    """Return {executable name: pid} of the launcher's children."""
    found = {}
    for entry in pathlib.Path('/proc').iterdir():
        try:
            parent = int((entry / 'stat').read_text().rsplit(')', 1)[1].split()[1])
            command = (entry / 'cmdline').read_bytes().split(b'\0')
        except (OSError, IndexError, ValueError):
            continue
        if parent == launcher_pid and len(command) > 1:
            found[os.path.basename(command[1].decode())] = int(entry.name)
    return found


class Soak:
    """The bench's ROS side: mission starts, the mission state, the recorder's counts."""

    def __init__(self, node, mission_file):
        self.node = node
        self.mission_file = mission_file
        self.client = node.create_client(StartMission, 'mission/start')
        self.state = None
        self.recorded = {}
        self.outcomes = collections.Counter()
        self.pending = None
        node.create_subscription(MissionState, 'mission/state', self.on_state, 10)
        node.create_subscription(DiagnosticArray, 'recorder/counts', self.on_counts, 10)

    def on_state(self, message):
        if self.state is not None and self.state.phase not in FINAL and message.phase in FINAL:
            self.outcomes['complete' if message.phase == MissionState.PHASE_COMPLETE
                          else f'aborted: {message.abort_reason}'] += 1
        self.state = message

    def on_counts(self, message):
        self.recorded = {status.name: {v.key: int(v.value) for v in status.values}
                         for status in message.status}

    def keep_flying(self):
        """Start the mission again whenever none runs (one request at a time)."""
        if self.pending is not None and not self.pending.done():
            return
        if self.pending is not None:
            reply = self.pending.result()
            self.pending = None
            if not reply.success:
                self.outcomes[f'refused: {reply.message}'] += 1
        idle = self.state is not None and self.state.phase in FINAL + (MissionState.PHASE_IDLE,)
        if idle and self.client.service_is_ready():
            self.pending = self.client.call_async(
                StartMission.Request(mission_file=str(self.mission_file)))
            self.state = None


def graph_at(speed: float, directory: pathlib.Path) -> pathlib.Path:
    """Write the installed sim graph with the plant at ``speed`` into ``directory``."""
    document = yaml.safe_load(resolve_graph_path('sim').read_text())
    plant = next(node for node in document['nodes'] if node['name'] == 'plant')
    plant['parameters'].append({'speed': speed})
    path = directory / 'graph.yaml'
    path.write_text(yaml.safe_dump(document, sort_keys=False))
    return path


def short_minutes(bag: pathlib.Path, start_ns: int, end_ns: int) -> list:
    """Return each (driver topic, simulation minute) short of RATE_SHARE of its median count."""
    per_minute = collections.defaultdict(collections.Counter)
    for message in BagReader(bag).messages(start=start_ns, end=end_ns):
        if message.topic in DRIVER_TOPICS:
            per_minute[message.topic][(message.log_time - start_ns) // 60_000_000_000] += 1
    minutes = (end_ns - start_ns) // 60_000_000_000
    short = []
    for topic, counts in sorted(per_minute.items()):
        full = [counts.get(minute, 0) for minute in range(minutes)]
        median = statistics.median(full)
        short += [f'{topic} minute {minute}: {count} of {median:g}'
                  for minute, count in enumerate(full) if count < RATE_SHARE * median]
    return short


def main() -> int:
    """Fly missions on the graph for DURATION simulation seconds; check and report."""
    mission_file = pathlib.Path(get_package_share_directory('buoy_control')) / 'missions' / \
        'tank_demo.yaml'
    rclpy.init()
    node = rclpy.create_node('bench_soak', parameter_overrides=[
        Parameter('use_sim_time', value=True)])
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    watcher, soak = Watcher(node), Soak(node, mission_file)
    memory = collections.defaultdict(list)
    try:
        with tempfile.TemporaryDirectory(prefix='bench-soak-') as temporary:
            directory = pathlib.Path(temporary)
            env = dict(os.environ, BUOY_DEVICE_DIR=str(directory / 'devices'),
                       BUOY_BAG=str(directory / 'bag'))
            log = directory / 'graph.log'
            with run_graph(graph_at(SPEED, directory), env, log) as launcher:
                if not spin_until(executor, lambda: watcher.plant and watcher.drivers_ok(),
                                  READY_TIMEOUT):
                    print(f'soak: the graph did not come up (levels {watcher.levels})',
                          file=sys.stderr)
                    return 1
                start = watcher.plant_counters()[0]
                now, next_sample = start, 0.0
                wall_start = time.monotonic()
                while now - start < DURATION and launcher.poll() is None:
                    executor.spin_once(timeout_sec=0.05)
                    soak.keep_flying()
                    now = watcher.plant_counters()[0]
                    if time.monotonic() >= next_sample:
                        next_sample = time.monotonic() + SAMPLE_PERIOD
                        for name, pid in nodes_of(launcher.pid).items():
                            memory[name].append(resident_mb(pid))
                        print(f'  {now - start:7.0f} s of simulation time, '
                              f'{time.monotonic() - wall_start:5.0f} s of wall time, '
                              f'missions {dict(soak.outcomes)}', flush=True)
                flown = now - start
                counts = dict(soak.recorded)
                deaths = [line for line in log.read_text().splitlines()    # before the stop
                          if 'exited' in line or 'respawning' in line]
            short = short_minutes(directory / 'bag', int((start + 60) * 1e9),
                                  int((start + flown) * 1e9))
    finally:
        executor.shutdown()
        node.destroy_node()
        rclpy.try_shutdown()
    received = sum(c.get('received', 0) for c in counts.values())
    written = sum(c.get('written', 0) for c in counts.values())
    growth = {name: statistics.mean(samples[len(samples) // 2:])
              - statistics.mean(samples[:len(samples) // 2])
              for name, samples in memory.items() if len(samples) >= 4}
    worst = max(growth, key=growth.get) if growth else None
    problems = deaths[:3] + short[:3]
    print(f'  missions: {dict(soak.outcomes)}; recorder received {received}, wrote {written}; '
          f'{"; ".join(problems) if problems else "no node died, no topic short"}', flush=True)
    report('soak', f'simulation seconds flown at {SPEED:g}x with no node lost', 0.0 if deaths
           else flown, 's', 'the duration asked for', DURATION, HIGHER,
           note=f'missions {dict(soak.outcomes)}; {"; ".join(deaths[:3]) or "no node died"}')
    report('soak', 'messages the recorder received and did not write', received - written,
           'msg', 'messages recorded', written, LOWER)
    minutes = len(DRIVER_TOPICS) * int((flown - 60) // 60)
    report('soak', 'driver-topic minutes short of their rate (a lost stretch)', len(short),
           'minutes', 'topic-minutes checked', minutes, LOWER,
           note='; '.join(short) or 'every driver topic full in every simulation minute')
    if worst is not None:
        report('soak', f'largest memory growth of a node, second half vs first ({worst})',
               growth[worst], 'MB', "that node's resident size", memory[worst][0], LOWER,
               note=', '.join(f'{name} {value:+.1f}' for name, value in sorted(growth.items())))
    return 0


if __name__ == '__main__':
    sys.exit(main())
