"""A driver sends its set-up request again when the device does not answer (real pty)."""
import os

from buoy_drivers import driver_base
from buoy_drivers.protocols import hull
import pytest

pytestmark = pytest.mark.slow

DRIVER = 'from buoy_drivers.hull_driver import main; main()'
TRIES = driver_base.SETUP_RESENDS + 1


def test_an_unanswered_rate_request_is_sent_three_times_and_named(
        tmp_path, processes, python, wait_until):
    master, slave = os.openpty()
    port = tmp_path / 'hull'
    os.symlink(os.ttyname(slave), port)
    os.close(slave)
    os.set_blocking(master, False)
    set_rate = hull.encode(hull.SetRate(5.0))
    written = bytearray()

    def read_master():
        try:
            written.extend(os.read(master, 1024))
        except (BlockingIOError, OSError):
            pass
        return written.count(set_rate) >= TRIES
    try:
        driver = processes.start([python, '-c', DRIVER, '--ros-args', '-p', f'port:={port}',
                                  '-p', 'rate_hz:=5.0'], name='hull_driver')
        assert wait_until(read_master, timeout=30), (bytes(written), processes.output(driver))
        warning = f'no reply to the rate request after {TRIES} tries'
        assert wait_until(lambda: warning in processes.output(driver), timeout=10), \
            processes.output(driver)
        assert driver.poll() is None, 'an unconfigured board is a warning, not a crash'
    finally:
        os.close(master)
