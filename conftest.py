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

A service's request and reply travel on two DDS topics, discovered apart: a server that has
not yet discovered a new client's reply reader drops its reply (ros2/ros2#1253; rare, more
likely on a loaded machine). ``call_service`` sends a request again when its reply is late;
``change_state`` asks the node's state before it repeats a lifecycle transition.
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
RESEND_AFTER = 2.0      # wall s: a service reply not back by then is taken as lost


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


def _call_service(node, client, request, timeout=10.0):
    """
    Call ``client`` with ``request``, spinning ``node``; return the response (None: none came).

    A reply not back RESEND_AFTER s after its request is taken as lost and the request is sent
    again, until ``timeout`` s (x DEADLINE_SCALE) have passed: only for requests that may
    run twice (queries, settings). ``timeout`` also bounds the wait for the service.
    """
    deadline = time.monotonic() + timeout * DEADLINE_SCALE
    if not _wait_until(client.service_is_ready, timeout=timeout, spin=node):
        return None
    while time.monotonic() < deadline:
        future = client.call_async(request)
        resend_at = min(deadline, time.monotonic() + RESEND_AFTER)
        while not future.done() and time.monotonic() < resend_at:
            node.executor.spin_once(timeout_sec=0.02)
        if future.done():
            return future.result()
        client.remove_pending_request(future)
    return None


@pytest.fixture(scope='session')
def call_service():
    """
    Give ``call_service``: a service call that survives a lost reply (see the module's doc).

    Call it as ``call_service(node, client, request, timeout=10)``.
    """
    return _call_service


@pytest.fixture(scope='session')
def set_parameter():
    """
    Give a one-parameter ``set_parameters`` call on another node.

    Call it as ``set_parameter(node, target, name, value)``; it returns the
    ``SetParametersResult`` (``successful``, ``reason``) and fails the test when node
    ``target`` does not answer within 20 s.
    """
    def set_one(node, target, name, value):
        from rcl_interfaces.srv import SetParameters
        from rclpy.parameter import Parameter
        client = node.create_client(SetParameters, f'{target}/set_parameters')
        request = SetParameters.Request(parameters=[Parameter(name, value=value)
                                                    .to_parameter_msg()])
        reply = _call_service(node, client, request, timeout=20)
        node.destroy_client(client)
        assert reply is not None, f'{target}/set_parameters: no answer'
        return reply.results[0]
    return set_one


def _change_state(node, name, transition_id, timeout=10.0):
    """
    Ask lifecycle node ``name`` for transition ``transition_id``; return whether it succeeded.

    A transition must not run twice, so before a request is sent again the node's state says
    whether the first one took place (reached the transition's goal) or is still under way.
    """
    from lifecycle_msgs.msg import State, Transition
    from lifecycle_msgs.srv import ChangeState, GetState
    goal = {Transition.TRANSITION_CONFIGURE: State.PRIMARY_STATE_INACTIVE,
            Transition.TRANSITION_ACTIVATE: State.PRIMARY_STATE_ACTIVE,
            Transition.TRANSITION_DEACTIVATE: State.PRIMARY_STATE_INACTIVE,
            Transition.TRANSITION_CLEANUP: State.PRIMARY_STATE_UNCONFIGURED}[transition_id]
    change = node.create_client(ChangeState, f'{name}/change_state')
    get_state = node.create_client(GetState, f'{name}/get_state')
    deadline = time.monotonic() + timeout * DEADLINE_SCALE
    try:
        assert _wait_until(change.service_is_ready, timeout=timeout, spin=node), \
            f'{name}/change_state not available'
        request = ChangeState.Request(transition=Transition(id=transition_id))
        future = change.call_async(request)
        while time.monotonic() < deadline:
            resend_at = min(deadline, time.monotonic() + RESEND_AFTER)
            while not future.done() and time.monotonic() < resend_at:
                node.executor.spin_once(timeout_sec=0.02)
            if future.done():
                return future.result().success
            reply = _call_service(node, get_state, GetState.Request(), timeout=timeout)
            assert reply is not None, f'{name}/get_state did not answer'
            if reply.current_state.id == goal:
                return True
            if reply.current_state.id < State.TRANSITION_STATE_CONFIGURING:   # not under way
                change.remove_pending_request(future)
                future = change.call_async(request)
        raise AssertionError(f'{name}/change_state did not answer')
    finally:
        node.destroy_client(change)
        node.destroy_client(get_state)


@pytest.fixture(scope='session')
def change_state():
    """
    Give ``change_state``: a lifecycle transition that survives a lost reply.

    Call it as ``change_state(node, node_name, transition_id, timeout=10)``.
    """
    return _change_state


@pytest.fixture(scope='session')
def python():
    """Return the interpreter of this test run (the one with ROS 2 on its path)."""
    return sys.executable
