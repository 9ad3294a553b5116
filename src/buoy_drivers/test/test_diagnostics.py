"""DeviceStatus on its own: levels, counts, frame rate (no ROS)."""
import threading

from buoy_drivers import diagnostics as d
import pytest


def connected_status(now=0.0, **kwargs):
    status = d.DeviceStatus('depth', 'keller-123', stale_after=1.0, warn_hold=2.0, **kwargs)
    status.connected(now)
    return status


def test_a_new_status_is_an_error_until_connected():
    status = d.DeviceStatus('depth', 'keller-123', stale_after=1.0)
    report = status.report(0.0)
    assert report.level == d.ERROR
    assert 'disconnected' in report.message
    assert report.hardware_id == 'keller-123'
    assert report.value('connection') == d.DISCONNECTED


def test_frames_keep_it_ok_and_give_the_rate():
    status = connected_status()
    for i in range(50):
        status.frame(i * 0.1)
    report = status.report(5.0)
    assert report.level == d.OK, report
    assert report.value('frames') == '50'
    assert float(report.value('frame_rate_hz')) == pytest.approx(10.0, rel=0.05)


def test_silence_is_stale_and_the_next_frame_recovers():
    status = connected_status()
    status.frame(0.5)
    assert status.report(1.4).level == d.OK
    report = status.report(1.6)
    assert report.level == d.STALE
    assert 'no valid data' in report.message
    status.frame(1.7)
    assert status.report(1.8).level == d.OK


def test_no_frame_at_all_after_connecting_goes_stale():
    status = connected_status(now=10.0)
    assert status.report(10.5).level == d.OK
    assert status.report(11.5).level == d.STALE


def test_errors_warn_for_the_hold_time_with_counts_by_kind():
    status = connected_status()
    status.frame(0.0)
    status.error(d.ERROR_CHECKSUM, 0.1, 3)
    status.error(d.ERROR_GARBAGE, 0.2, 17)
    status.frame(0.3)
    report = status.report(0.4)
    assert report.level == d.WARN
    assert report.value('errors_checksum') == '3'
    assert report.value('errors_garbage_bytes') == '17'
    assert report.value('errors_total') == '20'
    assert report.message == 'garbage_bytes errors: 17 (20 errors of all kinds)', \
        'the message counts the latest kind, and says what the total counts'
    for t in (0.9, 1.5, 2.1):
        status.frame(t)
    assert status.report(2.3).level == d.OK, 'warning must end warn_hold after the last error'
    assert status.report(2.3).value('errors_checksum') == '3', 'counts are totals, they stay'


def test_the_warning_names_the_latest_kind_with_its_own_count():
    status = connected_status()
    status.frame(0.0)
    status.error(d.ERROR_GARBAGE, 0.1, 17)
    status.error(d.ERROR_CHECKSUM, 0.2, 3)
    assert status.report(0.3).message == 'checksum errors: 3 (20 errors of all kinds)'


def test_zero_count_is_not_an_error():
    status = connected_status()
    status.frame(0.0)
    status.error(d.ERROR_FRAMING, 0.1, 0)
    assert status.report(0.2).level == d.OK


def test_warning_message_is_held_then_dropped():
    status = connected_status()
    status.frame(0.0)
    status.warn('command refused: angle 120 deg outside the limits', 0.1)
    report = status.report(0.2)
    assert report.level == d.WARN and 'angle 120 deg' in report.message
    status.frame(0.9)
    status.frame(1.8)
    assert status.report(2.2).level == d.OK


def test_device_fault_is_an_error_until_cleared():
    status = connected_status()
    status.frame(0.0)
    status.set_fault('hardware', 'servo hardware error: overload')
    report = status.report(0.1)
    assert report.level == d.ERROR
    assert 'overload' in report.message
    assert report.value('fault_hardware') == 'servo hardware error: overload'
    status.clear_fault('hardware')
    assert status.report(0.2).level == d.OK


def test_silence_wins_over_a_fault_and_disconnection_over_both():
    status = connected_status()
    status.frame(0.0)
    status.set_fault('pump', 'pump stall')
    assert status.report(2.0).level == d.STALE
    status.disconnected(2.0, "serial port 'x': read failed")
    report = status.report(2.1)
    assert report.level == d.ERROR and "serial port 'x'" in report.message
    assert report.value('disconnections') == '1'
    assert report.value('frame_rate_hz') == '0.00'


def test_reconnection_counts_and_restarts_the_stale_timer():
    status = connected_status()
    status.frame(0.0)
    status.disconnected(0.5, 'gone')
    status.connected(5.0)
    assert status.report(5.5).level == d.OK, \
        'a fresh connection gets stale_after to deliver a frame'
    assert status.report(5.5).value('connections') == '2'
    assert status.report(6.5).level == d.STALE


def test_extra_values_are_appended_as_text():
    report = connected_status().report(0.0, [('port', '/dev/ttyUSB0'), ('bytes_read', 12)])
    assert report.value('port') == '/dev/ttyUSB0'
    assert report.value('bytes_read') == '12'
    with pytest.raises(KeyError, match='nothing'):
        report.value('nothing')


def test_bad_construction_names_the_problem():
    with pytest.raises(ValueError, match='stale_after of depth'):
        d.DeviceStatus('depth', 'x', stale_after=0.0)


def test_concurrent_updates_are_all_counted():
    status = connected_status()

    def hammer():
        for i in range(2000):
            status.frame(0.001 * i)
            status.error(d.ERROR_CHECKSUM, 0.001 * i)
    threads = [threading.Thread(target=hammer) for _ in range(4)]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join()
    report = status.report(2.0)
    assert report.value('frames') == '8000'
    assert report.value('errors_checksum') == '8000'


def test_a_short_warning_is_reported_once_even_after_the_hold_time():
    status = connected_status()
    status.frame(0.0)
    status.warn('command refused', 0.1)
    status.frame(2.5)
    first = status.report(2.6)
    assert first.level == d.WARN, 'not reported yet: the next report must show it'
    assert status.report(2.7).level == d.OK


def test_a_short_error_burst_is_reported_once_even_after_the_hold_time():
    status = connected_status()
    status.frame(0.0)
    status.error(d.ERROR_CHECKSUM, 0.1)
    status.frame(2.5)
    assert status.report(2.6).level == d.WARN
    assert status.report(2.7).level == d.OK
