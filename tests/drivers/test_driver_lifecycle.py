"""
The lifecycle of a driver (driver_base), driven over its real lifecycle services.

Bad parameters: at start-up (the process exits) and at configure (in the test process).
"""

from buoy_drivers.wing_driver import WingDriver
from buoy_msgs.msg import Depth
from lifecycle_msgs.msg import State, Transition
from lifecycle_msgs.srv import GetState
import pytest
from rclpy.lifecycle import TransitionCallbackReturn
from rclpy.parameter import Parameter
import serial


@pytest.fixture
def keller_emulator():
    from buoy_sim.emulators.keller_emulator import KellerEmulator
    return KellerEmulator()


def port_is_free(path) -> bool:
    """Return True if nobody holds the port (the drivers open it exclusively)."""
    try:
        serial.Serial(path, exclusive=True).close()
        return True
    except serial.SerialException:
        return False


@pytest.mark.slow
def test_manual_lifecycle_configure_activate_deactivate_cleanup(
        tmp_path, keller_emulator, bridge, driver, listen, diagnostics, ros_node, spin, processes,
        call_service, change_state):
    link = str(tmp_path / 'depth')
    process = driver('depth_driver', port=link, autostart=False, rate_hz=20.0)
    get_state = ros_node.create_client(GetState, 'depth_driver/get_state')
    depth = listen(Depth, 'depth')
    watch = diagnostics('depth_driver')

    def transition(transition_id):
        return change_state(ros_node, 'depth_driver', transition_id)

    def state():
        reply = call_service(ros_node, get_state, GetState.Request())
        assert reply is not None, 'depth_driver/get_state did not answer'
        return reply.current_state.id

    def reports_later(count):
        """Wait for ``count`` more /diagnostics reports of the driver (1 Hz, its own clock)."""
        target = len(watch.history) + count
        assert spin(
            lambda: len(watch.history) >= target, timeout=5.0 + 2.0 * count
        ), watch.describe()

    assert state() == State.PRIMARY_STATE_UNCONFIGURED, 'autostart false waits for a manager'
    assert not transition(Transition.TRANSITION_CONFIGURE), 'no device: configure fails'
    assert state() == State.PRIMARY_STATE_UNCONFIGURED
    assert spin(
        lambda: 'configure failed' in processes.output(process)
        and 'no such device' in processes.output(process)
    )

    device = bridge(keller_emulator, 'depth')
    assert device.link_path == link
    assert transition(Transition.TRANSITION_CONFIGURE)
    assert state() == State.PRIMARY_STATE_INACTIVE
    assert not port_is_free(link), 'configure opened the port'
    reports_later(2)
    assert len(depth) == 0, 'inactive: nothing published while the driver reported twice'

    assert transition(Transition.TRANSITION_ACTIVATE)
    assert spin(lambda: len(depth) >= 3)

    assert transition(Transition.TRANSITION_DEACTIVATE)
    reports_later(1)                 # any message sent before the transition has arrived by now
    count = len(depth)
    reports_later(2)
    assert len(depth) == count, 'deactivated: publishing stopped'

    assert transition(Transition.TRANSITION_CLEANUP)
    assert state() == State.PRIMARY_STATE_UNCONFIGURED
    assert port_is_free(link), 'cleanup closed the port'
    assert process.poll() is None


@pytest.mark.slow
def test_autostart_waits_for_a_missing_device(
    tmp_path, keller_emulator, bridge, driver, listen, spin, started, ros_node, processes,
    call_service
):
    process = driver('depth_driver', port=str(tmp_path / 'depth'), reconnect_period=0.1)
    depth = listen(Depth, 'depth')
    assert spin(
        lambda: 'no such device' in processes.output(process) or process.poll() is not None,
        timeout=20.0,
    ), processes.output(process)
    get_state = ros_node.create_client(GetState, 'depth_driver/get_state')
    reply = call_service(ros_node, get_state, GetState.Request())
    assert reply is not None, 'depth_driver/get_state did not answer'
    assert reply.current_state.id == State.PRIMARY_STATE_UNCONFIGURED, \
        'no device: the driver waits unconfigured'
    assert process.poll() is None and len(depth) == 0
    bridge(keller_emulator, 'depth')
    started(process, depth, timeout=5.0)


@pytest.mark.slow
def test_out_of_range_parameter_exits_naming_it(driver, processes):
    process = driver('depth_driver', port='loop://', water_density=2000.0)
    assert processes.exit_status(process, 20.0) == 2
    output = processes.output(process)
    assert 'bad parameter' in output and 'water_density' in output


def test_inconsistent_parameters_fail_configure_with_the_reason(local_driver, capfd):
    node, _ = local_driver(WingDriver, configure=False, port='loop://', min_angle=1.0,
                           max_angle=-1.0)
    assert node.trigger_configure() == TransitionCallbackReturn.FAILURE
    assert "parameter 'min_angle' (1.0) must be below 'max_angle' (-1.0)" in \
        capfd.readouterr().err
    node.set_parameters([Parameter('min_angle', value=-1.0), Parameter('max_angle', value=1.0)])
    assert node.trigger_configure() == TransitionCallbackReturn.SUCCESS, \
        'the node stays unconfigured for a manager to fix'
