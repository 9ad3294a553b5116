"""
The actuator drivers under the supervisor, as processes over DDS: dead-man, clipping, intruders.

Each driver runs as its own process against its emulator on a real pty, under rclpy's
SingleThreadedExecutor (the executable) or the EventsExecutor. The test process holds a
node named ``safety`` (the supervisor: ``safety/status`` at 2 Hz, its command re-sent every
0.5 s) and, for one test, a foreign node publishing on the command topic.
"""
import math

from buoy_drivers.diagnostics import ERROR, WARN
from buoy_msgs.msg import BallastCommand, BallastState, SafetyStatus, WingCommand, WingState
import pytest

pytestmark = pytest.mark.slow

ML = 1e-6
DEADMAN = 1.0          # s, the drivers' deadman_timeout in these tests
EXECUTORS = ('single_threaded', 'events')
EVENTS_DRIVER = """
import rclpy
from rclpy.experimental import EventsExecutor
from buoy_runtime.node import run_node
from buoy_drivers.{module} import {cls}


def spin(node, stop):
    executor = EventsExecutor()
    executor.add_node(node)
    while not stop and rclpy.ok():
        executor.spin_once(timeout_sec=0.1)
    executor.shutdown()
    return 0


raise SystemExit(run_node({cls}, '{cls}', work=spin))
"""


class Supervisor:
    """A node named ``safety`` that reports armed or not and re-sends one command."""

    def __init__(self, ros_node, message_type, topic, name='safety'):
        import rclpy
        self.node = rclpy.create_node(name, context=ros_node.context)
        ros_node.executor.add_node(self.node)
        self.armed = True
        self.command = None
        self.statuses = self.node.create_publisher(SafetyStatus, 'safety/status', 10)
        self.commands = self.node.create_publisher(message_type, topic, 10)
        self.timer = self.node.create_timer(0.5, self.tick)

    def tick(self):
        self.statuses.publish(SafetyStatus(armed=self.armed))
        if self.command is not None:
            self.commands.publish(self.command)

    def silence(self):
        """Stop publishing anything, as a supervisor that died."""
        self.node.destroy_timer(self.timer)

    def destroy(self):
        if self.node.executor is not None:
            self.node.executor.remove_node(self.node)
            self.node.destroy_node()


@pytest.fixture
def supervisor(ros_node):
    made = []

    def make(message_type, topic, **options):
        made.append(Supervisor(ros_node, message_type, topic, **options))
        return made[-1]
    yield make
    for node in made:
        node.destroy()


@pytest.fixture
def actuator(driver, processes, python):
    """
    Give ``actuator``: start a driver process under one executor.

    Call it as ``actuator(executor, module, cls, executable, **parameters)``.
    """
    def start(executor, module, cls, executable, **parameters):
        if executor == 'single_threaded':
            return driver(executable, **parameters)
        args = [python, '-c', EVENTS_DRIVER.format(module=module, cls=cls), '--ros-args']
        for name, value in parameters.items():      # floats, ints and paths here
            args += ['-p', f'{name}:={value!r}' if isinstance(value, float) else
                     f'{name}:={value}']
        return processes.start(args, name=f'{executable}-events')
    return start


@pytest.fixture
def pump(bridge):
    from buoy_sim.emulators.actuators import PumpModel
    from buoy_sim.emulators.ballast_emulator import BallastEmulator
    emulator = BallastEmulator(
        pump=PumpModel(min_volume=-300 * ML, max_volume=300 * ML, max_flow_rate=400 * ML))
    return bridge(emulator, 'ballast'), emulator


@pytest.fixture
def servo(bridge):
    from buoy_sim.emulators.dynamixel_emulator import DynamixelEmulator
    emulator = DynamixelEmulator()
    return bridge(emulator, 'wing'), emulator


def start_ballast(executor, pump, actuator, listen, diagnostics, started):
    device, emulator = pump
    process = actuator(executor, 'ballast_driver', 'BallastDriver', 'ballast_driver',
                       port=device.link_path, rate_hz=10.0, timeout=1.0, warn_hold=1.0,
                       min_volume=-500 * ML, max_volume=500 * ML, deadman_timeout=DEADMAN)
    state = listen(BallastState, 'ballast/state')
    watch = diagnostics('ballast_driver')
    started(process, state)
    return process, emulator, state, watch


def value_of(watch, key):
    return watch.value(key) if watch.latest is not None else None


# device: (bench fixture, driver module, class, state type, command type, driver parameters,
#          command, commanded(state), safe target(state), safe reached(state), why)
DEAD_MAN_CASES = {
    'ballast': ('pump', 'ballast_driver', 'BallastDriver', BallastState, BallastCommand,
                {'rate_hz': 10.0, 'min_volume': -500 * ML, 'max_volume': 500 * ML},
                BallastCommand(target_volume=200 * ML),
                lambda s: abs(s.volume - 200 * ML) < 1 * ML,
                lambda s: abs(s.target_volume + 300 * ML) < 0.5 * ML,
                lambda s: s.volume < -299 * ML,
                'the tank lightest (-300 mL), not -500 mL'),
    'wing': ('servo', 'wing_driver', 'WingDriver', WingState, WingCommand,
             {'rate_hz': 20.0, 'min_angle': math.radians(-90.0), 'max_angle': math.radians(85.0)},
             WingCommand(angle=math.radians(20.0), max_rate=3.0),
             lambda s: abs(s.angle - math.radians(20.0)) < 0.01,
             lambda s: abs(s.target - math.radians(85.0)) < 0.01,
             lambda s: abs(s.angle - math.radians(85.0)) < 0.01,
             'Argo (pi/2) clipped to the servo range (85 deg)'),
}


@pytest.mark.parametrize('executor', EXECUTORS)
@pytest.mark.parametrize('device', DEAD_MAN_CASES)
def test_dead_man_brings_the_actuator_to_its_safe_state_when_the_supervisor_goes_silent(
        device, executor, request, actuator, supervisor, listen, diagnostics, started, spin,
        wait_level):
    (bench, module, cls, state_type, command_type, parameters, command, commanded, safe_target,
     safe_reached, why) = DEAD_MAN_CASES[device]
    port, _ = request.getfixturevalue(bench)
    process = actuator(executor, module, cls, module, port=port.link_path, timeout=1.0,
                       warn_hold=1.0, deadman_timeout=DEADMAN, **parameters)
    state = listen(state_type, f'{device}/state')
    watch = diagnostics(module)
    started(process, state)
    safety = supervisor(command_type, f'{device}/command')
    safety.command = command
    assert spin(lambda: commanded(state.last), timeout=10.0), 'the armed supervisor commands'
    assert spin(lambda: value_of(watch, 'supervisor_armed') == 'True')
    safety.silence()
    assert spin(lambda: safe_target(state.last), timeout=10.0), f'the dead-man sends {why}'
    assert 'dead-man' in wait_level(watch, ERROR).message
    assert watch.value('deadman') == 'tripped' and watch.value('deadman_trips') == '1'
    assert spin(lambda: safe_reached(state.last), timeout=10.0)
    assert process.poll() is None


def test_no_dead_man_while_the_supervisor_is_disarmed(
        pump, actuator, supervisor, listen, diagnostics, started, spin):
    process, emulator, state, watch = start_ballast('single_threaded', pump, actuator, listen,
                                                    diagnostics, started)
    safety = supervisor(BallastCommand, 'ballast/command')
    safety.command = BallastCommand(target_volume=150 * ML)
    assert spin(lambda: abs(state.last.volume - 150 * ML) < 1 * ML, timeout=10.0)
    assert spin(lambda: value_of(watch, 'supervisor_armed') == 'True')
    safety.armed = False                  # the mission ended: the supervisor disarms
    assert spin(lambda: value_of(watch, 'supervisor_armed') == 'False')
    safety.silence()
    silent_from = len(watch.history)
    # /diagnostics comes at 1 Hz: four statuses span more than three dead-man timeouts
    assert spin(lambda: len(watch.history) >= silent_from + 4, timeout=15.0)
    assert all({kv.key: kv.value for kv in status.values}['deadman_trips'] == '0'
               for status in watch.history)
    assert value_of(watch, 'deadman') == 'off (supervisor disarmed)'
    assert emulator.pump.target == pytest.approx(150 * ML)
    assert process.poll() is None


def test_an_out_of_range_target_is_clipped_to_the_tank_and_counted(
        pump, actuator, supervisor, listen, diagnostics, started, spin, wait_level):
    process, emulator, state, watch = start_ballast('single_threaded', pump, actuator, listen,
                                                    diagnostics, started)
    safety = supervisor(BallastCommand, 'ballast/command')
    safety.command = BallastCommand(target_volume=-450 * ML)
    warning = wait_level(watch, WARN, timeout=10.0)
    assert 'asked -450.0 mL, sent -300.0 mL' in warning.message
    assert spin(lambda: state.last.target_volume == pytest.approx(-300 * ML, abs=0.5 * ML))
    assert int(watch.value('commands_clipped')) >= 1
    assert process.poll() is None


@pytest.mark.parametrize('executor', EXECUTORS)
def test_a_foreign_node_is_ignored_and_counted_while_the_supervisor_is_armed(
        executor, servo, actuator, supervisor, listen, diagnostics, started, spin, wait_level):
    device, emulator = servo
    process = actuator(executor, 'wing_driver', 'WingDriver', 'wing_driver',
                       port=device.link_path, rate_hz=20.0, timeout=1.0, warn_hold=1.0,
                       deadman_timeout=30.0)
    state = listen(WingState, 'wing/state')
    watch = diagnostics('wing_driver')
    started(process, state)
    safety = supervisor(WingCommand, 'wing/command')
    safety.command = WingCommand(angle=math.radians(10.0), max_rate=3.0)
    assert spin(lambda: abs(state.last.angle - math.radians(10.0)) < 0.01, timeout=10.0)
    intruder = supervisor(WingCommand, 'wing/command', name='intruder')
    intruder.silence()                    # no status from it: it only commands
    intruder.command = WingCommand(angle=math.radians(-40.0), max_rate=3.0)
    assert spin(lambda: intruder.commands.get_subscription_count() > 0, timeout=10.0)

    def sent():
        intruder.commands.publish(intruder.command)
        return watch.latest is not None and int(watch.value('commands_foreign')) >= 1
    assert spin(sent, timeout=10.0), watch.describe()
    warning = wait_level(watch, WARN)
    assert 'intruder' in warning.message and 'ignored' in warning.message
    assert watch.value('last_foreign_publisher') == 'intruder'
    assert emulator.servo.goal == pytest.approx(math.radians(10.0), abs=0.002), \
        'the servo never got the intruder angle'
    intruder.destroy()
    safety.command = WingCommand(angle=math.radians(30.0), max_rate=3.0)
    assert spin(lambda: abs(state.last.angle - math.radians(30.0)) < 0.01, timeout=15.0), \
        'the intruder gone, the supervisor commands again'
    assert process.poll() is None
