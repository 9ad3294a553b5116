"""
ballast_driver against the pump-controller emulator on a real pty: moves, clipping, stall.

One smoke test runs the executable over DDS; the others run the driver node in the test
process and hand it commands by calling its subscription callback.
"""
from buoy_drivers.ballast_driver import BallastDriver
from buoy_drivers.diagnostics import ERROR, OK, WARN
from buoy_msgs.msg import BallastCommand, BallastState, SafetyStatus
import pytest
from rclpy.parameter import Parameter

ML = 1e-6
LIMITS = {'min_volume': -500 * ML, 'max_volume': 500 * ML}


@pytest.fixture
def pump(bridge):
    from buoy_sim.emulators.actuators import PumpModel
    from buoy_sim.emulators.ballast_emulator import BallastEmulator
    emulator = BallastEmulator(
        pump=PumpModel(min_volume=-300 * ML, max_volume=300 * ML, max_flow_rate=200 * ML))
    return bridge(emulator, 'ballast'), emulator


def stall_recovers(device, status, state, send, spin, wait_level):
    """Check a stall: ERROR, the fault in the state; the next command clears it and moves."""
    send(BallastCommand(target_volume=300 * ML))
    assert spin(lambda: state.last.at_limit, timeout=4.0), 'driven to the tank limit'
    device.inject('stall', duration=0.0)
    send(BallastCommand(target_volume=-100 * ML))
    assert spin(lambda: state.last.fault == BallastState.FAULT_STALL, timeout=4.0)
    assert 'stall' in wait_level(status, ERROR).message
    device.inject('clear')
    send(BallastCommand(target_volume=-100 * ML))
    assert spin(lambda: state.last.fault == BallastState.FAULT_NONE and state.last.flow_rate < 0,
                timeout=3.0)
    assert spin(lambda: abs(state.last.volume + 100 * ML) < 0.5 * ML, timeout=5.0)
    wait_level(status, OK, timeout=4.0)


@pytest.mark.slow
def test_smoke_over_dds_command_state_diagnostics_and_clipping(
        pump, driver, listen, diagnostics, started, spin, wait_level, ros_node):
    device, emulator = pump
    process = driver('ballast_driver', port=device.link_path, rate_hz=10.0, timeout=0.5,
                     warn_hold=0.5, **LIMITS)
    state = listen(BallastState, 'ballast/state')
    watch = diagnostics('ballast_driver')
    started(process, state)
    commands = ros_node.create_publisher(BallastCommand, 'ballast/command', 10)
    assert spin(lambda: commands.get_subscription_count() > 0)
    commands.publish(BallastCommand(target_volume=100 * ML))
    assert spin(lambda: abs(state.last.volume - 100 * ML) < 0.5 * ML and state.last.flow_rate == 0,
                timeout=5.0), 'the command went over DDS; volume in m^3, positive is intake'
    assert state.last.header.frame_id == 'ballast_link'
    wait_level(watch, OK)
    commands.publish(BallastCommand(target_volume=400 * ML))
    assert 'asked 400.0 mL, sent 300.0 mL' in wait_level(watch, WARN).message
    wait_level(watch, OK, timeout=6.0)
    assert emulator.pump.target == pytest.approx(300 * ML), 'clipped to the tank limit'
    assert process.poll() is None


@pytest.fixture
def ballast_setup(pump, local_driver, listen):
    device, emulator = pump
    state = listen(BallastState, 'ballast/state')
    node, status = local_driver(BallastDriver, state, port=device.link_path, rate_hz=20.0,
                                timeout=0.5, warn_hold=0.3, **LIMITS)
    return node, device, emulator, state, status


def test_command_drives_the_volume_to_the_target(ballast_setup, spin, wait_level):
    node, _, emulator, state, status = ballast_setup
    assert spin(lambda: emulator.rate_hz == 20.0), 'the driver sets the streaming rate'
    assert spin(lambda: len(state) > 0)
    node.on_command(BallastCommand(target_volume=100 * ML))
    assert spin(lambda: state.last.flow_rate > 0, timeout=3.0), 'taking water in: positive flow'
    assert state.last.target_volume == pytest.approx(100 * ML, abs=0.1 * ML)
    assert spin(lambda: abs(state.last.volume - 100 * ML) < 0.5 * ML and state.last.flow_rate == 0,
                timeout=4.0)
    assert state.last.fault == BallastState.FAULT_NONE and not state.last.at_limit
    assert state.last.header.frame_id == 'ballast_link'
    wait_level(status, OK)


def test_beyond_the_tank_is_clipped_to_the_controller_limits(ballast_setup, spin, wait_level):
    node, _, emulator, state, status = ballast_setup
    assert spin(lambda: status.level is not None
                and status.value('accepted_volume_ml') == '-300.0..300.0'), \
        'the accepted range is the parameters narrowed by the controller limits'
    assert spin(lambda: len(state) > 0 and (state.last.min_volume, state.last.max_volume)
                == pytest.approx((-300 * ML, 300 * ML))), 'the state reports the accepted range'
    node.on_command(BallastCommand(target_volume=400 * ML))
    warning = wait_level(status, WARN)
    assert 'ballast command clipped: asked 400.0 mL, sent 300.0 mL' in warning.message
    assert status.value('commands_clipped') == '1'
    assert spin(lambda: state.last.target_volume == pytest.approx(300 * ML, abs=0.1 * ML))
    assert emulator.pump.target == pytest.approx(300 * ML), 'the tank limit, not nothing'


def test_stall_is_an_error_with_the_fault_and_the_next_command_recovers(
        ballast_setup, spin, wait_level):
    node, device, _, state, status = ballast_setup
    assert spin(lambda: len(state) > 0)
    stall_recovers(device, status, state, node.on_command, spin, wait_level)


def test_dead_man_sends_the_tank_lightest_after_the_armed_silence(ballast_setup, spin,
                                                                  wait_level):
    node, _, emulator, state, status = ballast_setup
    applied, = node.set_parameters([Parameter('deadman_timeout', value=0.5)])
    assert applied.successful, 'deadman_timeout is applied live'
    node.on_command(BallastCommand(target_volume=100 * ML))
    assert spin(lambda: state.last and state.last.target_volume > 99 * ML, timeout=3.0)
    node.on_safety_status(SafetyStatus(armed=True))

    def tripped():                       # this node is not spun: run its timer's check here
        node.check_dead_man()
        return state.last.target_volume == pytest.approx(-300 * ML, abs=0.1 * ML)
    assert spin(tripped, timeout=5.0), 'ballast to the tank lightest, not min_volume -500 mL'
    assert 'for 0.5 s while armed' in wait_level(status, ERROR).message
    node.on_command(BallastCommand(target_volume=50 * ML))
    assert status.level == ERROR and status.value('commands_foreign') == '1', \
        'armed, and no publisher known: not executed'
    node.on_safety_status(SafetyStatus(armed=False))          # a respawned supervisor
    node.on_command(BallastCommand(target_volume=50 * ML))
    assert spin(lambda: state.last.target_volume == pytest.approx(50 * ML, abs=0.1 * ML),
                timeout=3.0)
    assert status.level != ERROR and status.value('deadman_trips') == '1'
