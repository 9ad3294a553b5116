"""
depth_driver against the Keller emulator on a real pty.

Also the fault behaviour every driver shares (driver_base, link): garbage, corrupt checksums,
truncated frames, silence -> STALE, unplug/replug -> reconnect within about a second. One
smoke test runs the executable over DDS; the others run the driver node in the test process.
"""
import threading
import time

from builtin_interfaces.msg import Time
from buoy_drivers.depth_driver import DepthDriver
from buoy_drivers.diagnostics import ERROR, OK, STALE, WARN
from buoy_msgs.msg import Depth
import pytest
from sensor_msgs.msg import FluidPressure

G = 9.80665
RHO = 1025.0
P_ATM = 101325.0
TRUE_DEPTH = 3.0
PARAMETERS = {'timeout': 0.5, 'water_density': RHO, 'gravity': G,
              'atmospheric_pressure': P_ATM, 'pressure_stddev': 10.0}


@pytest.fixture
def keller(bridge):
    from buoy_sim.emulators.keller_emulator import KellerEmulator
    from buoy_sim.emulators.values import PressureTruth
    truth = PressureTruth(pressure=P_ATM + RHO * G * TRUE_DEPTH)
    return bridge(KellerEmulator(values=lambda now: truth, noise=5.0), 'depth')


@pytest.fixture
def depth_setup(keller, local_driver, listen, spin):
    depth = listen(Depth, 'depth')
    pressure = listen(FluidPressure, 'pressure')
    node, status = local_driver(DepthDriver, depth, pressure, port=keller.link_path,
                                rate_hz=20.0, warn_hold=0.3, **PARAMETERS)
    assert spin(lambda: len(depth) > 0)
    return keller, depth, pressure, status


def check_readings(depth, pressure):
    """Pa absolute, m positive down, variances from pressure_stddev, the sensor's frame."""
    message = depth.last
    assert message.depth == pytest.approx(TRUE_DEPTH, abs=0.01)
    assert message.pressure == pytest.approx(P_ATM + RHO * G * TRUE_DEPTH, abs=60.0)
    assert message.depth_variance == pytest.approx(100.0 / (RHO * G) ** 2)
    assert message.header.frame_id == 'pressure_link'
    assert pressure.last.fluid_pressure == pytest.approx(P_ATM + RHO * G * TRUE_DEPTH, abs=60.0)
    assert pressure.last.variance == pytest.approx(100.0)


def unplug_is_an_error_and_replug_reconnects(keller, status, depth, spin, wait_level):
    """Unplugged: ERROR naming the disconnection; replugged: data again, then OK."""
    keller.unplug()
    assert 'disconnected' in wait_level(status, ERROR).message
    count = len(depth)
    keller.replug()
    assert spin(lambda: len(depth) > count, timeout=5.0), 'data flows again after the replug'
    wait_level(status, OK, timeout=6.0)
    assert status.value('connections') == '2'


@pytest.mark.slow
def test_smoke_over_dds_readings_diagnostics_and_reconnect(
        keller, driver, listen, diagnostics, started, spin, wait_level, processes):
    process = driver('depth_driver', port=keller.link_path, rate_hz=20.0, warn_hold=0.6,
                     **PARAMETERS)
    depth = listen(Depth, 'depth')
    pressure = listen(FluidPressure, 'pressure')
    watch = diagnostics('depth_driver')
    started(process, depth)
    assert spin(lambda: len(depth) >= 3 and len(pressure) >= 3)
    check_readings(depth, pressure)
    status = wait_level(watch, OK)
    assert status.hardware_id == 'depth'
    assert float(watch.value('frame_rate_hz')) > 0.0, 'diagnostics report the frame rate'
    unplug_is_an_error_and_replug_reconnects(keller, watch, depth, spin, wait_level)
    assert processes.stop(process) == 0, 'SIGINT ends the driver cleanly'


def test_publishes_pressure_and_depth(depth_setup, spin, wait_level):
    _, depth, pressure, status = depth_setup
    assert spin(lambda: len(depth) >= 3 and len(pressure) >= 3)
    check_readings(depth, pressure)
    assert wait_level(status, OK).hardware_id == 'depth'
    assert float(status.value('frame_rate_hz')) > 0.0, 'diagnostics report the frame rate'


@pytest.mark.parametrize('fault, counter', [
    ('garbage', 'errors_garbage_bytes'),
    ('corrupt_checksum', 'errors_checksum'),
    ('truncate', 'errors_no_reply'),
])
def test_line_faults_warn_with_counts_and_recover(depth_setup, spin, wait_level, fault, counter):
    keller, depth, _, status = depth_setup
    wait_level(status, OK)
    keller.inject(fault, duration=0.5)
    wait_level(status, WARN)
    assert int(status.value(counter)) > 0, status.describe()
    count = len(depth)
    wait_level(status, OK, timeout=6.0)
    assert spin(lambda: len(depth) > count + 5), 'publishing resumes after the fault'
    assert depth.last.depth == pytest.approx(TRUE_DEPTH, abs=0.01), 'no bad value got through'


def test_garbage_between_valid_frames_still_delivers_data(depth_setup, spin, wait_level):
    keller, depth, _, status = depth_setup
    keller.inject('garbage', duration=0.0, value=5)
    count = len(depth)
    assert spin(lambda: len(depth) > count + 10), 'frames behind garbage are still decoded'
    assert all(abs(m.depth - TRUE_DEPTH) < 0.01 for m in depth.messages[count:])
    wait_level(status, WARN)
    assert int(status.value('errors_garbage_bytes')) > 0


def test_silence_is_stale_then_recovers(depth_setup, wait_level):
    keller, _, _, status = depth_setup
    keller.inject('silence', duration=1.0)
    assert 'no valid data' in wait_level(status, STALE).message
    assert int(status.value('errors_no_reply')) > 0
    wait_level(status, OK, timeout=6.0)


def test_unplug_is_an_error_and_replug_reconnects(depth_setup, spin, wait_level):
    keller, depth, _, status = depth_setup
    unplug_is_an_error_and_replug_reconnects(keller, status, depth, spin, wait_level)


def test_unplug_fault_of_the_emulator_reconnects_after_it_ends(depth_setup, spin, wait_level):
    keller, depth, _, status = depth_setup
    keller.inject('unplug', duration=0.5)
    wait_level(status, ERROR)
    count = len(depth)
    assert spin(lambda: len(depth) > count, timeout=4.0), \
        'the transmitter is re-initialised and read again'
    wait_level(status, OK, timeout=6.0)


def run_simulation_clock(node, until, speed, step):
    """Publish /clock from 0 to ``until`` s in ``step``s, ``speed`` times the wall clock."""
    from rosgraph_msgs.msg import Clock
    clock = node.create_publisher(Clock, '/clock', 10)
    start, ticks = time.monotonic(), 0
    while ticks * step <= until:
        due = start + ticks * step / speed
        while time.monotonic() < due:
            node.executor.spin_once(timeout_sec=max(0.0, due - time.monotonic()))
        stamp = round(ticks * step * 1e9)
        clock.publish(Clock(clock=Time(sec=stamp // 10**9, nanosec=stamp % 10**9)))
        ticks += 1
    node.destroy_publisher(clock)


def test_on_simulation_time_the_driver_polls_as_the_clock_advances(keller, local_driver, listen,
                                                                   ros_node):
    from rclpy.executors import SingleThreadedExecutor
    depth = listen(Depth, 'depth')
    node, _ = local_driver(DepthDriver, depth, port=keller.link_path, rate_hz=10.0,
                           use_sim_time=True, **PARAMETERS)
    executor = SingleThreadedExecutor(context=ros_node.context)    # as its own process would
    executor.add_node(node)
    spinning = threading.Thread(target=executor.spin, daemon=True)
    spinning.start()
    try:
        run_simulation_clock(ros_node, until=12.0, speed=2.0, step=0.02)
    finally:
        executor.shutdown()
        spinning.join()
    seconds = [m.header.stamp.sec + m.header.stamp.nanosec * 1e-9 for m in depth.messages]
    polls = sum(1 for t in seconds if 1.0 <= t < 11.0)
    assert 60 <= polls <= 101, f'{polls} readings in 10 s of simulation time at 10 Hz'
