"""
Test-run isolation shared by every test in the repository.

Each pytest run gets its own ROS domain (held with a lock file so two runs on one
machine never share one), its own ROS log directory, and DDS discovery restricted to
this machine, and DDS on loopback and shared memory only (``BUOY_DDS=loopback``, see
buoy_runtime.dds). Child processes started by tests inherit all of it through os.environ.

A deadline in a test is how long a condition may take on a quiet machine. Tests share
machines (CI runners, a desk running a build), so every deadline of ``wait_until``,
``Processes.stop`` and ``Processes.exit_status`` stretches by DEADLINE_SCALE
(``BUOY_TEST_DEADLINE_SCALE``, default 4): a condition that holds early ends the wait
early, so only a failing test pays for it.
"""
import contextlib
import fcntl
import os
import random
import signal
import subprocess
import sys
import tempfile
import time

import pytest

_domain_lock = None
DEADLINE_SCALE = float(os.environ.get('BUOY_TEST_DEADLINE_SCALE', '4'))


def _claim_domain_id() -> int:
    """Lock and return a ROS domain id (1..100) that no other test run on this machine holds."""
    global _domain_lock
    candidates = list(range(1, 101))
    random.shuffle(candidates)
    for domain in candidates:
        lock = open(
            os.path.join(tempfile.gettempdir(), f'buoy-test-ros-domain-{domain}.lock'), 'w'
        )
        try:
            fcntl.flock(lock, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            lock.close()
            continue
        _domain_lock = lock
        return domain
    raise RuntimeError('every ROS domain 1..100 is held by another test run')


def pytest_configure(config):
    from buoy_runtime.dds import apply_network_mode
    os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    os.environ['BUOY_DDS'] = 'loopback'
    apply_network_mode()
    os.environ['ROS_DOMAIN_ID'] = str(_claim_domain_id())
    os.environ['ROS_LOG_DIR'] = tempfile.mkdtemp(prefix='buoy-test-ros-log-')
    os.environ.setdefault('MPLBACKEND', 'Agg')


def pytest_report_header(config):
    return f"ROS_DOMAIN_ID={os.environ['ROS_DOMAIN_ID']} ROS_LOG_DIR={os.environ['ROS_LOG_DIR']}"


class Processes:
    """Child processes of one test: started with the test run's environment, stopped by PID."""

    def __init__(self, log_dir):
        self._log_dir = log_dir
        self._children = []

    def start(self, args, name=None, env=None, **kwargs):
        """Start ``args``; its stdout and stderr go to ``<tmp>/<name>.log`` (see ``output``)."""
        name = name or os.path.basename(str(args[0]))
        log_path = os.path.join(self._log_dir, f'{name}-{len(self._children)}.log')
        child_env = os.environ.copy()
        child_env.update(env or {})
        log = open(log_path, 'wb')
        process = subprocess.Popen(
            args, env=child_env, stdout=log, stderr=subprocess.STDOUT, **kwargs
        )
        process.log_path = log_path
        self._children.append((process, log))
        return process

    @staticmethod
    def output(process) -> str:
        with open(process.log_path, 'rb') as log:
            return log.read().decode(errors='replace')

    @staticmethod
    def exit_status(process, timeout) -> int:
        """Wait up to ``timeout`` seconds (x DEADLINE_SCALE) for ``process`` to end; its status."""
        return process.wait(timeout=timeout * DEADLINE_SCALE)

    @staticmethod
    def stop(process, grace=5.0) -> int:
        """
        SIGINT, then SIGTERM, then SIGKILL, each after ``grace`` seconds (x DEADLINE_SCALE).

        Return the exit code.
        """
        for sig in (signal.SIGINT, signal.SIGTERM, signal.SIGKILL):
            if process.poll() is not None:
                break
            process.send_signal(sig)
            try:
                process.wait(timeout=grace * DEADLINE_SCALE)
            except subprocess.TimeoutExpired:
                continue
        return process.wait()

    def stop_all(self):
        for process, log in reversed(self._children):
            self.stop(process, grace=3.0)
            log.close()


@contextlib.contextmanager
def _process_group(log_dir):
    group = Processes(str(log_dir))
    try:
        yield group
    finally:
        group.stop_all()


@pytest.fixture
def processes(tmp_path):
    """Start child processes in a test; every one is stopped by PID when the test ends."""
    with _process_group(tmp_path) as group:
        yield group


@pytest.fixture(scope='module')
def module_processes(tmp_path_factory):
    """
    Return ``processes`` shared by the tests of one module.

    Stopped when the module's tests end.
    """
    with _process_group(tmp_path_factory.mktemp('processes')) as group:
        yield group


@contextlib.contextmanager
def _test_node():
    import rclpy
    import rclpy.executors
    context = rclpy.Context()
    rclpy.init(context=context)
    node = rclpy.create_node(f'test_{os.getpid()}_{int(time.monotonic() * 1e6)}', context=context)
    executor = rclpy.executors.SingleThreadedExecutor(context=context)
    executor.add_node(node)
    try:
        yield node
    finally:
        executor.shutdown()
        node.destroy_node()
        rclpy.try_shutdown(context=context)


@pytest.fixture
def ros_node():
    """
    Return an rclpy node in this test process, in a context and executor of its own.

    (``node.executor``).
    """
    with _test_node() as node:
        yield node


@pytest.fixture(scope='module')
def module_ros_node():
    """``ros_node`` shared by the tests of one module."""
    with _test_node() as node:
        yield node


def _wait_until(condition, timeout=10.0, spin=None, period=0.02):
    """
    Poll ``condition`` (spinning node ``spin`` meanwhile) until true or ``timeout`` s.

    The timeout stretches by DEADLINE_SCALE. Return the condition's last value.
    """
    deadline = time.monotonic() + timeout * DEADLINE_SCALE
    while True:
        value = condition()
        if value or time.monotonic() > deadline:
            return value
        if spin is not None:
            spin.executor.spin_once(timeout_sec=period)
        else:
            time.sleep(period)


@pytest.fixture(scope='session')
def wait_until():
    """
    Give ``wait_until``: poll instead of sleeping a fixed time.

    Call it as ``wait_until(condition, timeout=10, spin=node)``.
    """
    return _wait_until


@pytest.fixture(scope='session')
def python():
    """Return the interpreter of this test run (the one with ROS 2 on its path)."""
    return sys.executable
