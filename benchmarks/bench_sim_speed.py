"""
Highest speed factor at which the whole ``sim`` graph keeps up on this machine.

The installed ``sim`` graph (plant, the five drivers on the emulated ports, the mission and
safety nodes once the graph has them, the recorder) is started at each speed factor of
FACTORS in turn, with the plant's ``speed`` parameter. After every driver reports OK, a
window of WINDOW wall seconds is measured; a factor keeps up if, over that window,

- the plant gave up no step (``missed_steps`` of its /diagnostics status did not grow), and
- every topic of the bag holds, per second of simulation time, at least RATE_SHARE of the
  messages it holds at speed 1 in the same run, less one for the window's edges: a message
  lost anywhere between a device and the bag (a driver or the recorder falling behind) shows
  as a deficit. /diagnostics is not compared: the plant reports its health every wall second
  by design, so that topic's rate per simulation second falls as the speed rises.

The search stops at the first factor that does not keep up. Reported beside the goal (10x).
"""
import os
import pathlib
import signal
import subprocess
import sys
import tempfile
import time

from buoy_bringup.graph import resolve_graph_path
from buoy_log.reader import BagReader
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
import rclpy
from rclpy.executors import SingleThreadedExecutor
from report import HIGHER, report
import yaml

FACTORS = (1.0, 2.0, 5.0, 10.0, 15.0, 20.0, 30.0, 50.0, 100.0)
GOAL = 10.0
WINDOW = 8.0            # wall s measured per factor
READY_TIMEOUT = 90.0    # wall s for the graph to come up
RATE_SHARE = 0.97       # of a topic's speed-1 rate that counts as keeping up
MIN_RATE = 1.0          # Hz of simulation time: slower topics are not compared
WALL_RATE_TOPICS = ('/diagnostics',)
DRIVERS = ('depth_driver', 'imu_driver', 'hull_driver', 'wing_driver', 'ballast_driver')


def graph_at(speed: float, directory: pathlib.Path) -> pathlib.Path:
    """Write the installed sim graph with the plant at ``speed`` into ``directory``."""
    document = yaml.safe_load(resolve_graph_path('sim').read_text())
    plant = next(node for node in document['nodes'] if node['name'] == 'plant')
    plant['parameters'].append({'speed': float(speed)})
    path = directory / 'graph.yaml'
    path.write_text(yaml.safe_dump(document, sort_keys=False))
    return path


class Watcher:
    """The latest /diagnostics status of every node, and the plant's values."""

    def __init__(self, node):
        self.levels = {}
        self.plant = {}
        node.create_subscription(DiagnosticArray, '/diagnostics', self.on_diagnostics, 50)

    def reset(self):
        """Forget what the previous graph reported."""
        self.levels, self.plant = {}, {}

    def on_diagnostics(self, message):
        for status in message.status:
            self.levels[status.name.split(':')[0]] = status.level
            if status.name == 'plant':
                self.plant = {item.key: item.value for item in status.values}

    def ready(self) -> bool:
        return bool(self.plant) and all(self.levels.get(name) == DiagnosticStatus.OK
                                        for name in DRIVERS)

    def plant_counters(self) -> tuple:
        """Return (simulation time in s, steps given up so far) of the latest plant status."""
        return float(self.plant['sim_time']), int(self.plant['missed_steps'])


def graph_cpu_seconds(launcher_pid: int) -> float:
    """CPU seconds (user + system) used so far by the launcher's child processes, the nodes."""
    total = 0
    for entry in pathlib.Path('/proc').iterdir():
        try:
            fields = (entry / 'stat').read_text().rsplit(')', 1)[1].split()
        except (OSError, IndexError):
            continue                      # not a process, or one that just ended
        if int(fields[1]) == launcher_pid:
            total += int(fields[11]) + int(fields[12])
    return total / os.sysconf('SC_CLK_TCK')


def spin_until(executor, condition, seconds) -> bool:
    """Spin until ``condition()`` or ``seconds`` of wall time; returns the condition."""
    deadline = time.monotonic() + seconds
    while not condition() and time.monotonic() < deadline:
        executor.spin_once(timeout_sec=0.05)
    return condition()


def trial(speed: float, executor, watcher, root: pathlib.Path) -> dict:
    """Run the graph at ``speed``: {'missed': steps given up, 'rates': {topic: Hz}} or error."""
    directory = root / f'speed_{speed:g}'
    directory.mkdir()
    env = dict(os.environ, BUOY_DEVICE_DIR=str(directory / 'devices'),
               BUOY_BAG=str(directory / 'bag'))
    (directory / 'devices').mkdir()
    watcher.reset()
    with open(directory / 'graph.log', 'w') as log:
        graph = subprocess.Popen([sys.executable, '-m', 'buoy_bringup.launcher',
                                  str(graph_at(speed, directory))],
                                 env=env, stdout=log, stderr=subprocess.STDOUT)
        try:
            if not spin_until(executor, watcher.ready, READY_TIMEOUT):
                return {'error': f'the graph did not come up within {READY_TIMEOUT:g} s '
                                 f'(levels {watcher.levels})'}
            spin_until(executor, lambda: False, 2.0)         # settle after start-up
            start_time, start_missed = watcher.plant_counters()
            start_cpu, start_wall = graph_cpu_seconds(graph.pid), time.monotonic()
            spin_until(executor, lambda: False, WINDOW)
            end_time, end_missed = watcher.plant_counters()
            cores = (graph_cpu_seconds(graph.pid) - start_cpu) / (time.monotonic() - start_wall)
        finally:
            graph.send_signal(signal.SIGINT)
            graph.wait(timeout=60)
    counts = {}
    for message in BagReader(directory / 'bag').messages(
            start=int(start_time * 1e9), end=int(end_time * 1e9)):
        counts[message.topic] = counts.get(message.topic, 0) + 1
    span = end_time - start_time
    return {'missed': end_missed - start_missed, 'span': span, 'cores': cores,
            'rates': {topic: count / span for topic, count in counts.items()}}


def shortfalls(result: dict, reference: dict) -> list:
    """
    Topics whose simulation-time rate fell below RATE_SHARE of the speed-1 rate.

    One message is allowed for the window's edges; WALL_RATE_TOPICS are not compared.
    """
    edge = 1.0 / result['span']             # one message over the window, in Hz
    return [f'{topic} {result["rates"].get(topic, 0.0):.1f} Hz of {rate:.1f}'
            for topic, rate in sorted(reference['rates'].items())
            if rate >= MIN_RATE and topic not in WALL_RATE_TOPICS
            and result['rates'].get(topic, 0.0) < RATE_SHARE * rate - edge]


def main() -> int:
    """Step the speed factor up until the graph stops keeping up; report the last that did."""
    rclpy.init()
    node = rclpy.create_node('bench_sim_speed')
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    watcher = Watcher(node)
    best, reference, reason, load = 0.0, None, '', {}
    try:
        with tempfile.TemporaryDirectory(prefix='bench-sim-speed-') as temporary:
            for speed in FACTORS:
                result = trial(speed, executor, watcher, pathlib.Path(temporary))
                if 'error' in result:
                    reason = f'{speed:g}x: {result["error"]}'
                    break
                reference = reference or result
                load[speed] = result['cores']
                short = shortfalls(result, reference)
                print(f'  {speed:g}x: {result["span"]:.1f} s of simulation time, '
                      f'the nodes used {result["cores"]:.2f} of {os.cpu_count()} cores, '
                      f'{result["missed"]} steps given up, '
                      f'{"topics short: " + ", ".join(short) if short else "every topic at rate"}',
                      flush=True)
                if result['missed'] or short:
                    reason = f'{speed:g}x fails: {result["missed"]} steps given up' + \
                             (f'; short: {", ".join(short)}' if short else '')
                    break
                best = speed
    finally:
        executor.shutdown()
        node.destroy_node()
        rclpy.try_shutdown()
    if reference is None:
        print(f'sim_speed: {reason}', file=sys.stderr)
        return 1
    report('sim_speed', 'whole sim graph keeps up (no step given up, every topic at rate)',
           best, 'x', 'goal', GOAL, HIGHER, goal=f'>= {GOAL:g}x',
           note=f'factors tried {", ".join(f"{f:g}" for f in FACTORS)}; {WINDOW:g} wall s each; '
                f'{reason or "every factor kept up"}; cores used by the nodes: '
                + ', '.join(f'{cores:.2f} at {speed:g}x' for speed, cores in load.items()))
    return 0


if __name__ == '__main__':
    sys.exit(main())
