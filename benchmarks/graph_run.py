"""
What the benchmarks that start a whole node graph share: the launcher, its nodes' CPU, readiness.

``bench_session(name)`` gives the benchmark's own node (an executor, a ``Watcher`` and a
scratch directory). ``run_graph(path, env, log)`` starts ``buoy_bringup.launcher`` on a graph
file (a context manager that stops it with SIGINT, as a user's Ctrl-C). ``measure_cores``
reads, from /proc, the CPU each child of the launcher (each node) uses over a window, by
executable name; ``breakdown`` prints it. ``Watcher`` keeps the latest /diagnostics level of
every node and the plant's values.
"""
import contextlib
import os
import pathlib
import signal
import subprocess
import sys
import tempfile
import time

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
import rclpy
from rclpy.executors import SingleThreadedExecutor

DRIVERS = ('depth_driver', 'imu_driver', 'hull_driver', 'wing_driver', 'ballast_driver')
STOP_TIMEOUT = 60.0         # wall s for the graph to stop after SIGINT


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

    def drivers_ok(self) -> bool:
        """Whether every driver reports OK."""
        return all(self.levels.get(name) == DiagnosticStatus.OK for name in DRIVERS)

    def plant_counters(self) -> tuple:
        """Return (simulation time in s, steps given up so far) of the latest plant status."""
        return float(self.plant['sim_time']), int(self.plant['missed_steps'])


def node_cpu_seconds(launcher_pid: int) -> dict:
    """CPU seconds (user + system) used so far by each child of the launcher, by executable."""
    used = {}
    for entry in pathlib.Path('/proc').iterdir():
        try:
            fields = (entry / 'stat').read_text().rsplit(')', 1)[1].split()
            if int(fields[1]) != launcher_pid:
                continue
            command = (entry / 'cmdline').read_bytes().split(b'\0')
        except (OSError, IndexError, ValueError):
            continue                      # not a process, or one that just ended
        name = next((os.path.basename(part.decode()) for part in command[1:2] if part),
                    entry.name)
        used[name] = used.get(name, 0.0) + (int(fields[11]) + int(fields[12])) / os.sysconf(
            'SC_CLK_TCK')
    return used


def measure_cores(executor, launcher, seconds: float) -> dict:
    """Cores each node of ``launcher``'s graph uses over ``seconds`` of wall time, spinning."""
    before, start = node_cpu_seconds(launcher.pid), time.monotonic()
    spin_until(executor, lambda: False, seconds)
    elapsed = time.monotonic() - start
    return {name: (used - before.get(name, 0.0)) / elapsed
            for name, used in node_cpu_seconds(launcher.pid).items()}


def breakdown(cores: dict, digits: int = 2) -> str:
    """Return the nodes' cores, largest first."""
    return ', '.join(f'{name} {share:.{digits}f}' for name, share in
                     sorted(cores.items(), key=lambda item: -item[1]))


@contextlib.contextmanager
def bench_session(name: str):
    """Yield (executor, watcher, scratch directory) of a benchmark node; all gone on exit."""
    rclpy.init()
    node = rclpy.create_node(name)
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    try:
        with tempfile.TemporaryDirectory(prefix=name.replace('_', '-') + '-') as temporary:
            yield executor, Watcher(node), pathlib.Path(temporary)
    finally:
        executor.shutdown()
        node.destroy_node()
        rclpy.try_shutdown()


@contextlib.contextmanager
def run_graph(graph: pathlib.Path, env: dict, log_path: pathlib.Path):
    """Run the launcher on ``graph`` with ``env``; yields its Popen; SIGINT on the way out."""
    with open(log_path, 'w') as log:
        launcher = subprocess.Popen([sys.executable, '-m', 'buoy_bringup.launcher', str(graph)],
                                    env=env, stdout=log, stderr=subprocess.STDOUT)
        try:
            yield launcher
        finally:
            launcher.send_signal(signal.SIGINT)
            launcher.wait(timeout=STOP_TIMEOUT)


def spin_until(executor, condition, seconds) -> bool:
    """Spin until ``condition()`` or ``seconds`` of wall time; returns the condition."""
    deadline = time.monotonic() + seconds
    while not condition() and time.monotonic() < deadline:
        executor.spin_once(timeout_sec=0.05)
    return condition()
