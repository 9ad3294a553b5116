"""
``./buoy up GRAPH``: start every node of a graph file as its own process and supervise them.

Each line a node prints is prefixed with its name. SIGINT or SIGTERM to the launcher stops
the graph: SIGINT to every node, SIGTERM after the grace period, SIGKILL after another. A
``required`` node that exits stops the graph with a non-zero status; a ``respawn`` node is
restarted after its delay. Children die with the launcher even if it is killed outright
(parent-death signal), so no process is left behind. This module imports no rclpy.
"""
import argparse
import ctypes
import os
import signal
import subprocess
import sys
import tempfile
import threading
import time

from buoy_bringup.executables import ExecutableNotFound, find_executable
from buoy_bringup.graph import GraphError, load_graph, NodeSpec
from buoy_runtime.dds import apply_network_mode
import yaml

PR_SET_PDEATHSIG = 1
EXIT_REQUIRED_NODE_DIED = 1
EXIT_BAD_GRAPH = 2


def node_command(spec: NodeSpec, executable: str, inline_parameters_file: str = None) -> list:
    """Return the command line that starts ``spec``, as ``ros2 launch`` would build it."""
    command = [executable, *spec.arguments, '--ros-args', '-r', f'__node:={spec.name}']
    if spec.namespace:
        command += ['-r', f'__ns:={spec.namespace}']
    for path in spec.parameter_files:
        command += ['--params-file', path]
    if inline_parameters_file:
        command += ['--params-file', inline_parameters_file]
    if spec.use_sim_time:
        command += ['-p', 'use_sim_time:=true']
    for source, target in spec.remappings:
        command += ['-r', f'{source}:={target}']
    return command


def die_with_parent():
    """Ask the kernel for SIGTERM when the parent dies (a Popen ``preexec_fn``)."""
    libc = ctypes.CDLL('libc.so.6', use_errno=True)
    libc.prctl(PR_SET_PDEATHSIG, signal.SIGTERM)


class RunningNode:
    """One node's process and the thread that copies its output, line by line, with a prefix."""

    def __init__(self, spec: NodeSpec, command: list, out):
        self.spec = spec
        self.process = subprocess.Popen(
            command, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL,
            env=os.environ.copy(), start_new_session=True, preexec_fn=die_with_parent)
        self._out = out
        self._reader = threading.Thread(target=self._copy_output, daemon=True)
        self._reader.start()

    def _copy_output(self):
        prefix = f'[{self.spec.full_name}] '.encode()
        for line in iter(self.process.stdout.readline, b''):
            self._out.write(prefix + line if line.endswith(b'\n') else prefix + line + b'\n')
            self._out.flush()

    def finish_output(self):
        """Wait (up to 2 s) until the node's output is all copied out."""
        self._reader.join(timeout=2.0)


class Launcher:
    """Starts the nodes of a graph and supervises them until the graph stops."""

    def __init__(self, graph, out=None, log=None):
        self.graph = graph
        self._out = out or sys.stdout.buffer
        self._log = log or (lambda text: print(f'[up] {text}', file=sys.stderr, flush=True))
        self._stop_requested = threading.Event()
        self._workdir = tempfile.TemporaryDirectory(prefix='buoy-up-')
        self._commands = {spec.full_name: self._command(spec) for spec in graph.nodes}
        self.running = {}

    def _command(self, spec):
        inline = None
        if spec.parameter_values:
            inline = os.path.join(
                self._workdir.name, spec.full_name.strip('/').replace('/', '__') + '.yaml'
            )
            with open(inline, 'w') as stream:
                yaml.safe_dump({'/**': {'ros__parameters': dict(spec.parameter_values)}}, stream)
        return node_command(spec, str(find_executable(spec.package, spec.executable)), inline)

    def request_stop(self, *_):
        """Ask the graph to stop (a signal handler may call it)."""
        self._stop_requested.set()

    def _start(self, spec):
        node = RunningNode(spec, self._commands[spec.full_name], self._out)
        self.running[spec.full_name] = node
        self._log(f'started {spec.full_name} (pid {node.process.pid})')

    def run(self) -> int:
        """Start the graph and supervise it; return the launcher's exit status."""
        status = 0
        respawn_at = {}
        try:
            for spec in self.graph.nodes:
                self._start(spec)
            while not self._stop_requested.wait(0.05):
                now = time.monotonic()
                for name, node in list(self.running.items()):
                    code = node.process.poll()
                    if code is None:
                        continue
                    node.finish_output()
                    del self.running[name]
                    self._log(f'{name} exited with code {code}')
                    if node.spec.required:
                        self._log(f'{name} is required: stopping the graph')
                        status = EXIT_REQUIRED_NODE_DIED
                        self._stop_requested.set()
                    elif node.spec.respawn:
                        respawn_at[name] = (now + node.spec.respawn_delay, node.spec)
                for name, (when, spec) in list(respawn_at.items()):
                    if now >= when:
                        del respawn_at[name]
                        self._log(f'respawning {name}')
                        self._start(spec)
                if not self.running and not respawn_at:
                    self._log('every node has exited')
                    break
        finally:
            self._stop_all()
            self._workdir.cleanup()
        return status

    def _stop_all(self):
        for sig in (signal.SIGINT, signal.SIGTERM, signal.SIGKILL):
            alive = [n for n in self.running.values() if n.process.poll() is None]
            if not alive:
                break
            if sig != signal.SIGINT:
                self._log(
                    f"{signal.Signals(sig).name} to {', '.join(n.spec.full_name for n in alive)}"
                )
            for node in alive:
                node.process.send_signal(sig)
            deadline = time.monotonic() + self.graph.grace_period
            while time.monotonic() < deadline and any(n.process.poll() is None for n in alive):
                time.sleep(0.02)
        for node in self.running.values():
            node.process.wait()
            node.finish_output()
        self.running.clear()


def main(argv=None) -> int:
    """Run ``./buoy up GRAPH``; return the exit status."""
    parser = argparse.ArgumentParser(prog='up', description='Start a node graph and supervise it.')
    parser.add_argument(
        'graph', help='a graph name installed by buoy_bringup (e.g. sim) or a YAML file path'
    )
    args = parser.parse_args(argv)
    try:
        apply_network_mode()   # the nodes inherit the DDS network mode (buoy_runtime.dds)
        launcher = Launcher(load_graph(args.graph))
    except (GraphError, ExecutableNotFound, LookupError, ValueError) as error:
        print(f'up: {error}', file=sys.stderr)
        return EXIT_BAD_GRAPH
    signal.signal(signal.SIGINT, launcher.request_stop)
    signal.signal(signal.SIGTERM, launcher.request_stop)
    return launcher.run()


if __name__ == '__main__':
    sys.exit(main())
