"""
wing_driver against the Dynamixel emulator on a real pty: commands, clipping, overload.

And the angle on joint_states.

One smoke test runs the executable over DDS; the others run the driver node in the test
process and hand it commands by calling its subscription callback.
"""
import math

from buoy_drivers.diagnostics import ERROR, OK, WARN
from buoy_drivers.wing_driver import WingDriver
from buoy_msgs.msg import WingCommand, WingState
import pytest
from sensor_msgs.msg import JointState

LIMITS = {'min_angle': math.radians(-90.0), 'max_angle': math.radians(90.0)}


@pytest.fixture
def servo(bridge):
    from buoy_sim.emulators.dynamixel_emulator import DynamixelEmulator
    emulator = DynamixelEmulator()
    return bridge(emulator, 'wing'), emulator


def command(angle, max_rate=0.0):
    return WingCommand(angle=angle, max_rate=max_rate)


def overload_recovers(device, status, state, send, spin, wait_level):
    """Check an overload: ERROR, torque off; the next command reboots and moves."""
    device.inject('overload', duration=0.0)
    assert 'overload' in wait_level(status, ERROR).message
    assert spin(lambda: state.last.hardware_error & WingState.HW_ERROR_OVERLOAD
                and not state.last.torque_enabled)
    device.inject('clear')
    send(command(math.radians(-30.0), max_rate=3.0))
    assert spin(lambda: state.last.hardware_error == 0 and state.last.torque_enabled, timeout=3.0)
    assert spin(lambda: abs(state.last.angle - math.radians(-30.0)) < 0.01, timeout=3.0)
    wait_level(status, OK, timeout=4.0)


@pytest.mark.slow
def test_smoke_over_dds_command_state_diagnostics_and_overload(
        servo, driver, listen, diagnostics, started, spin, wait_level, ros_node):
    device, _ = servo
    process = driver('wing_driver', port=device.link_path, rate_hz=20.0, timeout=0.5,
                     warn_hold=0.8, **LIMITS)
    state = listen(WingState, 'wing/state')
    watch = diagnostics('wing_driver')
    started(process, state)
    commands = ros_node.create_publisher(WingCommand, 'wing/command', 10)
    assert spin(lambda: commands.get_subscription_count() > 0)
    target = math.radians(20.0)
    commands.publish(command(target, max_rate=3.0))
    assert spin(lambda: not state.last.moving and abs(state.last.angle - target) < 0.01,
                timeout=4.0), 'the command went over DDS and the wing moved (rad)'
    assert state.last.header.frame_id == 'wing_link'
    wait_level(watch, OK)
    overload_recovers(device, watch, state, commands.publish, spin, wait_level)
    assert process.poll() is None


@pytest.fixture
def wing_setup(servo, local_driver, listen):
    device, emulator = servo
    state = listen(WingState, 'wing/state')
    node, status = local_driver(WingDriver, state, port=device.link_path, rate_hz=50.0,
                                timeout=0.5, warn_hold=0.3, **LIMITS)
    return node, device, emulator, state, status


def test_command_moves_the_wing_at_the_requested_rate(wing_setup, spin, wait_level):
    node, _, emulator, state, status = wing_setup
    assert spin(lambda: state.last and state.last.torque_enabled), 'activation enables the torque'
    target = math.radians(45.0)
    node.on_command(command(target, max_rate=2.0))
    assert spin(lambda: state.last.moving, timeout=3.0)
    assert state.last.target == pytest.approx(target, abs=0.002)
    assert emulator.servo.rate == pytest.approx(2.0, rel=0.02), \
        'Profile Velocity comes from max_rate'
    assert spin(lambda: not state.last.moving and abs(state.last.angle - target) < 0.01,
                timeout=3.0)
    assert max(m.velocity for m in state.messages) == pytest.approx(2.0, rel=0.1)
    assert state.last.hardware_error == 0
    assert state.last.header.frame_id == 'wing_link'
    wait_level(status, OK)


def test_out_of_range_command_is_clipped_not_refused(wing_setup, spin, wait_level, capfd):
    node, _, emulator, state, status = wing_setup
    assert spin(lambda: len(state) > 0)
    node.on_command(command(math.radians(100.0)))
    warning = wait_level(status, WARN)
    assert 'wing command clipped: asked 100.0 deg, sent 90.0 deg' in warning.message
    assert status.value('commands_clipped') == '1'
    assert spin(lambda: state.last.target == pytest.approx(math.radians(90.0), abs=0.002))
    assert emulator.servo.goal == pytest.approx(math.radians(90.0), abs=0.002)
    assert 'wing command clipped: asked 100.0 deg, sent 90.0 deg' in capfd.readouterr().err
    assert (state.last.min_angle, state.last.max_angle) == pytest.approx(
        (math.radians(-90.0), math.radians(90.0))), 'the state reports the accepted range'


def test_a_command_that_is_not_finite_is_refused(wing_setup, spin, wait_level):
    node, _, emulator, state, status = wing_setup
    assert spin(lambda: len(state) > 0)
    goal_before = emulator.servo.goal
    node.on_command(command(math.nan))
    assert 'refused' in wait_level(status, WARN).message
    assert status.value('errors_refused_command') == '1'
    polled = len(state) + 3              # three servo reports after the refusal
    assert spin(lambda: len(state) >= polled)
    assert emulator.servo.goal == goal_before, 'the servo never saw the command'


def test_overload_is_an_error_and_the_next_command_recovers(wing_setup, spin, wait_level):
    node, device, _, state, status = wing_setup
    assert spin(lambda: len(state) > 0)
    overload_recovers(device, status, state, node.on_command, spin, wait_level)


def stamp_ns(message):
    return message.header.stamp.sec * 1_000_000_000 + message.header.stamp.nanosec


def test_joint_states_carry_each_states_angle_velocity_and_stamp(servo, local_driver, listen,
                                                                 spin):
    device, _ = servo
    state, joints = listen(WingState, 'wing/state'), listen(JointState, 'joint_states')
    node, _ = local_driver(WingDriver, state, joints, port=device.link_path, rate_hz=50.0,
                           timeout=0.5, **LIMITS)
    target = math.radians(-40.0)
    node.on_command(command(target, max_rate=2.0))
    assert spin(lambda: state.last and not state.last.moving
                and abs(state.last.angle - target) < 0.01, timeout=4.0)
    assert spin(lambda: len(joints) >= len(state))
    by_stamp = {stamp_ns(joint): joint for joint in joints.messages}
    assert len(by_stamp) == len(joints), 'one joint state per reading, each its own stamp'
    moving = [wing for wing in state.messages if abs(wing.velocity) > 0.5]
    assert moving, 'the wing moved at about 2 rad/s'
    for wing in state.messages:
        joint = by_stamp[stamp_ns(wing)]
        assert list(joint.name) == ['wing_joint']
        assert list(joint.position) == [wing.angle]
        assert list(joint.velocity) == [wing.velocity]
        assert list(joint.effort) == [] and joint.header.frame_id == ''
    assert joints.last.position[0] == pytest.approx(target, abs=0.01)


def test_no_joint_states_when_turned_off(servo, local_driver, listen, spin, ros_node):
    device, _ = servo
    state = listen(WingState, 'wing/state')
    node, _ = local_driver(WingDriver, state, port=device.link_path, rate_hz=50.0,
                           publish_joint_state=False, **LIMITS)
    assert spin(lambda: len(state) >= 3)
    assert ros_node.count_publishers('/joint_states') == 0
