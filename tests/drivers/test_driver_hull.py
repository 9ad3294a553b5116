"""
hull_driver against the hull-board emulator on a real pty: four topics, leak -> ERROR.

One smoke test runs the executable over DDS; the others run the driver node in the test
process.
"""
from buoy_drivers.diagnostics import ERROR, OK
from buoy_drivers.hull_driver import HullDriver
from buoy_msgs.msg import HullStatus
import pytest
from sensor_msgs.msg import FluidPressure, RelativeHumidity, Temperature

TOPICS = [('pressure', FluidPressure, 'hull/pressure'),
          ('temperature', Temperature, 'hull/temperature'),
          ('humidity', RelativeHumidity, 'hull/humidity'),
          ('status', HullStatus, 'hull/status')]


@pytest.fixture
def board(bridge):
    from buoy_sim.emulators.hull_emulator import HullEmulator
    from buoy_sim.emulators.values import HullTruth
    truth = HullTruth(internal_pressure=85000.0, temperature=22.5, relative_humidity=0.35)
    emulator = HullEmulator(values=lambda now: truth, rate_hz=1.0)
    return bridge(emulator, 'hull'), emulator


def listen_all(listen):
    return {name: listen(kind, topic) for name, kind, topic in TOPICS}


def leak_is_an_error_and_clears(device, status, inbox, spin, wait_level):
    device.inject('leak', duration=0.0)
    assert 'LEAK' in wait_level(status, ERROR).message
    assert spin(lambda: inbox.last.leak)
    device.inject('clear')
    wait_level(status, OK)
    assert spin(lambda: not inbox.last.leak)


@pytest.mark.slow
def test_smoke_over_dds_status_diagnostics_and_leak(
        board, driver, listen, diagnostics, started, spin, wait_level):
    device, _ = board
    process = driver('hull_driver', port=device.link_path, rate_hz=10.0, timeout=1.0,
                     warn_hold=0.6)
    status = listen(HullStatus, 'hull/status')
    watch = diagnostics('hull_driver')
    started(process, status)
    assert status.last.internal_pressure == pytest.approx(85000.0, abs=50.0)
    assert status.last.header.frame_id == 'hull_link'
    wait_level(watch, OK)
    leak_is_an_error_and_clears(device, watch, status, spin, wait_level)
    assert process.poll() is None


@pytest.fixture
def hull_setup(board, local_driver, listen):
    device, emulator = board
    inboxes = listen_all(listen)
    _, status = local_driver(HullDriver, *inboxes.values(), port=device.link_path, rate_hz=10.0,
                             timeout=1.0, warn_hold=0.3)
    return device, emulator, inboxes, status


def test_publishes_the_four_topics_at_the_configured_rate(hull_setup, spin, wait_level):
    _, emulator, inboxes, status = hull_setup
    assert spin(lambda: emulator.rate_hz == 10.0), 'the driver sets the streaming rate'
    assert spin(lambda: all(len(inbox) >= 5 for inbox in inboxes.values()))
    assert inboxes['pressure'].last.fluid_pressure == pytest.approx(85000.0, abs=50.0)
    assert inboxes['temperature'].last.temperature == pytest.approx(22.5, abs=0.1)
    assert inboxes['humidity'].last.relative_humidity == pytest.approx(0.35, abs=0.02)
    hull = inboxes['status'].last
    assert not hull.leak
    assert hull.relative_humidity == pytest.approx(0.35, abs=0.02)
    assert all(inbox.last.header.frame_id == 'hull_link' for inbox in inboxes.values())
    wait_level(status, OK)


def test_leak_is_an_error_and_clears(hull_setup, spin, wait_level):
    device, _, inboxes, status = hull_setup
    assert spin(lambda: len(inboxes['status']) > 0)
    leak_is_an_error_and_clears(device, status, inboxes['status'], spin, wait_level)
