"""
Fixtures of the driver tests: emulators on real ptys, drivers and what they publish.

Two ways to run a driver: ``driver`` starts its executable as a process and the test reads
its topics and /diagnostics over DDS (the smoke tests); ``local_driver`` builds the driver
node in the test process, drives its lifecycle by calls and reads its diagnostics from the
node itself, so a test waits only on the device (the in-process tests).
"""
import gc

import pytest

DRIVER_START_TIMEOUT = 60.0   # s, a deadline: process start, rclpy import, discovery under load


def ros_value(value) -> str:
    """
    Return a value as ``-p name:=value`` wants it (floats keep their point.

    Bools are lower case).
    """
    if isinstance(value, bool):
        return 'true' if value else 'false'
    if isinstance(value, float):
        return repr(value)
    return str(value)


@pytest.fixture(autouse=True)
def collect_nodes_of_earlier_tests():
    """
    Collect the garbage of earlier tests before each test starts.

    A driver node that was configured in the test process stays on the DDS graph after
    ``destroy_node()`` until the garbage collector frees it; until then its lifecycle
    services would seem to answer for a driver process of the same name.
    """
    gc.collect()


@pytest.fixture
def bridge(tmp_path):
    """
    Give ``bridge``: the emulator on a pty behind ``<tmp>/<name>``, stopped after the test.

    Call it as ``bridge(emulator, name)``.
    """
    from buoy_sim.emulators.pty_bridge import PtyBridge
    started = []

    def start(emulator, name):
        bridge = PtyBridge(emulator, str(tmp_path / name)).start()
        started.append(bridge)
        return bridge

    try:
        yield start
    finally:
        for bridge in started:
            bridge.stop()


@pytest.fixture
def driver(processes, python):
    """
    Give ``driver``: start an installed buoy_drivers executable as a child process.

    Call it as ``driver(exe, **parameters)``.
    """
    def start(executable, **parameters):
        args = [python, '-m', 'buoy_bringup.executables', 'buoy_drivers', executable, '--ros-args']
        for name, value in parameters.items():
            args += ['-p', f'{name}:={ros_value(value)}']
        return processes.start(args, name=executable)
    return start


class Inbox:
    """Messages received on one topic, in order."""

    def __init__(self, node, message_type, topic):
        self.messages = []
        self.subscription = node.create_subscription(message_type, topic, self.messages.append, 50)

    @property
    def last(self):
        return self.messages[-1] if self.messages else None

    def __len__(self):
        return len(self.messages)


class StatusView:
    """Level, values and a description of a driver's latest DiagnosticStatus (``latest``)."""

    name_prefix = ''
    latest = None

    @property
    def level(self):
        return None if self.latest is None else self.latest.level[0]

    def value(self, key):
        values = {kv.key: kv.value for kv in self.latest.values}
        return values[key]

    def describe(self) -> str:
        if self.latest is None:
            return 'no /diagnostics status received'
        values = ', '.join(f'{kv.key}={kv.value}' for kv in self.latest.values)
        return f'level {self.level} "{self.latest.message}" [{values}]'


class DiagnosticsWatch(StatusView):
    """The latest /diagnostics status of one driver (matched by name prefix), over DDS."""

    def __init__(self, node, name_prefix):
        from diagnostic_msgs.msg import DiagnosticArray
        self.name_prefix = name_prefix
        self.history = []
        self.subscription = node.create_subscription(
            DiagnosticArray, '/diagnostics', self._on_array, 50
        )

    def _on_array(self, array):
        for status in array.status:
            if status.name.startswith(self.name_prefix):
                self.latest = status
                self.history.append(status)


class LocalDiagnostics(StatusView):
    """The status of a driver node in this process, read from the node at each ``level``."""

    def __init__(self, node):
        self.node = node
        self.name_prefix = node.get_name()

    @property
    def level(self):
        self.latest = self.node.diagnostics_report()[0]
        return super().level


@pytest.fixture
def listen(ros_node):
    """
    Give ``listen``: an Inbox filled while the test spins ``ros_node``.

    Call it as ``listen(type, topic)``.
    """
    return lambda message_type, topic: Inbox(ros_node, message_type, topic)


@pytest.fixture
def diagnostics(ros_node):
    """
    Give ``diagnostics``: a DiagnosticsWatch of one driver's /diagnostics status.

    Call it as ``diagnostics(name_prefix)``.
    """
    return lambda name_prefix: DiagnosticsWatch(ros_node, name_prefix)


@pytest.fixture
def spin(ros_node, wait_until):
    """
    Give ``spin``: spin the test node until the condition is true; return its value.

    Call it as ``spin(condition, timeout)``.
    """
    return lambda condition, timeout=10.0: wait_until(condition, timeout=timeout, spin=ros_node)


@pytest.fixture
def wait_level(spin):
    """
    Give ``wait_level``: wait until the driver reports a level; assert with context.

    Call it as ``wait_level(watch, level, timeout)``.
    """
    def wait(watch, level, timeout=5.0):
        reached = spin(lambda: watch.level == level, timeout=timeout)
        assert reached, f'{watch.name_prefix}: expected level {level}, got {watch.describe()}'
        return watch.latest
    return wait


@pytest.fixture
def started(spin, processes):
    """
    Give ``started``: wait for the driver's first message; fail with its log if none.

    Call it as ``started(process, inbox)``.
    """
    def wait(process, inbox, timeout=DRIVER_START_TIMEOUT):
        if not spin(
            lambda: len(inbox) > 0 or process.poll() is not None, timeout=timeout
        ) or not len(inbox):
            pytest.fail(f'driver published nothing (exit code {process.poll()}); log:\n'
                        + processes.output(process))
    return wait


@pytest.fixture
def local_driver(ros_node, spin, bridge):
    """
    Give ``local_driver``: a driver node in this process, configured and activated.

    Call it as ``local_driver(DriverClass, inbox..., **parameters)``; it returns the node
    and its LocalDiagnostics once every given Inbox is matched to the node's publisher
    (the same DDS participant: no discovery wait), and destroys the node after the test,
    before the emulators stop. ``configure=False`` leaves the node unconfigured.
    """
    from rclpy.lifecycle import TransitionCallbackReturn
    from rclpy.parameter import Parameter
    nodes = []

    def start(driver_class, *inboxes, configure=True, **parameters):
        overrides = [Parameter(name, value=value) for name, value in parameters.items()]
        overrides.append(Parameter('autostart', value=False))
        node = driver_class(context=ros_node.context, parameter_overrides=overrides)
        nodes.append(node)
        if not configure:
            return node, None
        assert node.trigger_configure() == TransitionCallbackReturn.SUCCESS
        assert spin(lambda: all(inbox.subscription.get_publisher_count() for inbox in inboxes),
                    timeout=5.0), 'the inboxes are not matched to the driver'
        assert node.trigger_activate() == TransitionCallbackReturn.SUCCESS
        return node, LocalDiagnostics(node)

    try:
        yield start
    finally:
        for node in nodes:
            node.destroy_node()
