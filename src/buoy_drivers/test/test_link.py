"""The device link in-process: loop:// and real ptys, no ROS (milliseconds, not DDS seconds)."""
import logging
import os
import threading
import time

from buoy_drivers import diagnostics
from buoy_drivers import link as link_module
from buoy_drivers.link import BITS_PER_BYTE, DeviceLink, reply_of
from buoy_drivers.protocols import ascii_line, ballast, hull, vn100
from buoy_drivers.transport import SerialTransport
import pytest

BAUD = 115200
READING = hull.HullReading(internal_pressure=101000.0, temperature=21.5, relative_humidity=0.4,
                           leak=False)


class Device:
    """What a link hands its owner: messages with their requests and stamps, set-ups, polls."""

    def __init__(self):
        self.messages = []
        self.connections = 0
        self.polls = 0
        self.lock = threading.Lock()

    def on_message(self, message, request, stamp):
        with self.lock:
            self.messages.append((message, request, stamp))

    def on_connected(self):
        self.connections += 1

    def poll(self):
        self.polls += 1

    def kinds(self):
        with self.lock:
            return [(type(m).__name__, r.kind if r else None) for m, r, _ in self.messages]


@pytest.fixture
def make_link():
    links = []

    def make(port='loop://', parser=None, start=True, **options):
        device = Device()
        transport = SerialTransport(port, BAUD, timeout=0.01)
        status = diagnostics.DeviceStatus('test', 'test', stale_after=5.0, warn_hold=60.0)
        link = DeviceLink(transport, parser or hull.HullParser(), status,
                          logging.getLogger('test_link'), on_message=device.on_message,
                          on_connected=device.on_connected, poll=device.poll, **options)
        links.append(link)
        if start:
            link.start()
        return link, device
    yield make
    for link in links:
        link.stop()
        link.transport.close()


def run_in_link(link, work, wait_until):
    """Run ``work()`` in the I/O thread and wait until it ran; return its result."""
    done = []
    link.submit(lambda: done.append(work()))
    assert wait_until(lambda: done, timeout=5)
    return done[0]


def test_a_request_is_answered_by_its_reply_and_a_reading_by_nobody(make_link, wait_until):
    link, device = make_link()
    answers = reply_of(hull.RateAck, ascii_line.DeviceError)
    run_in_link(link, lambda: link.request(hull.encode(hull.RateAck(2.0)), 'rate', answers),
                wait_until)
    run_in_link(link, lambda: link.request(hull.encode(READING)), wait_until)    # loop:// echoes
    assert wait_until(lambda: len(device.messages) == 2, timeout=5)
    assert device.kinds() == [('RateAck', 'rate'), ('HullReading', None)]
    assert (link.counters.requests, link.counters.replies, link.counters.unsolicited) == (1, 1, 1)
    assert link.pending == ()
    assert device.connections == 1, 'set-up ran once, at the start'


def test_replies_go_to_the_request_they_answer_not_the_oldest(make_link, wait_until):
    link, device = make_link(parser=ballast.BallastParser(), reply_timeout=0.2)

    def send():
        link.request(b'', 'limits', reply_of(ballast.Limits, ascii_line.DeviceError))
        link.request(ballast.encode(ballast.RateAck(5.0)), 'rate', reply_of(ballast.RateAck))
    run_in_link(link, send, wait_until)
    assert wait_until(lambda: device.messages, timeout=5)
    assert device.kinds() == [('RateAck', 'rate')], 'the ack of the rate answers the rate request'
    assert wait_until(lambda: link.counters.no_reply == 1, timeout=5), 'limits never came'
    assert link.pending == ()
    assert link.status.report(0.0).value('errors_no_reply') == '1'


def test_a_request_needs_both_kind_and_answer_or_neither(make_link):
    link, _ = make_link(start=False)
    with pytest.raises(ValueError, match='both kind and answered_by'):
        link.request(b'', 'rate')


def test_polls_follow_the_injected_clock_not_the_wall_clock(make_link, wait_until):
    clock = [100.0]
    link, device = make_link(poll_period=0.5, poll_clock=lambda: clock[0])
    assert wait_until(lambda: device.polls == 1, timeout=5), 'the first poll is at once'
    for _ in range(3):      # whole I/O cycles go by, the clock stands still: no poll
        run_in_link(link, lambda: None, wait_until)
    assert device.polls == 1
    clock[0] = 100.5
    link.poll_clock_moved()
    assert wait_until(lambda: device.polls == 2, timeout=5)
    clock[0] = 10.0         # the clock went back (a simulation restarted): poll again at once
    link.poll_clock_moved()
    assert wait_until(lambda: device.polls == 3, timeout=5)
    run_in_link(link, lambda: None, wait_until)
    assert device.polls == 3


def test_a_late_poll_keeps_the_schedule_and_a_stall_restarts_it(make_link, wait_until):
    clock = [100.0]
    link, device = make_link(poll_period=0.5, poll_clock=lambda: clock[0])
    assert wait_until(lambda: device.polls == 1, timeout=5)
    clock[0] = 100.9            # 0.4 s late: the next poll stays due at 101.0
    link.poll_clock_moved()
    assert wait_until(lambda: device.polls == 2, timeout=5)
    clock[0] = 101.0
    link.poll_clock_moved()
    assert wait_until(lambda: device.polls == 3, timeout=5)
    clock[0] = 103.2            # a stall of several periods: one poll, the next at 103.7
    link.poll_clock_moved()
    assert wait_until(lambda: device.polls == 4, timeout=5)
    clock[0] = 103.6
    link.poll_clock_moved()
    run_in_link(link, lambda: None, wait_until)
    assert device.polls == 4
    clock[0] = 103.7
    link.poll_clock_moved()
    assert wait_until(lambda: device.polls == 5, timeout=5)


def test_half_duplex_sends_one_request_at_a_time_and_a_poll_waits_for_it(make_link, wait_until):
    clock = [100.0]
    link, device = make_link(parser=ballast.BallastParser(), reply_timeout=2.0, half_duplex=True,
                             poll_period=0.5, poll_clock=lambda: clock[0])
    assert wait_until(lambda: device.polls == 1, timeout=5)

    def send():
        link.request(b'', 'limits', reply_of(ballast.Limits))    # loop:// never answers it
        link.request(ballast.encode(ballast.RateAck(5.0)), 'rate', reply_of(ballast.RateAck))
        return link.transport.counters.bytes_written, [r.kind for r in link.pending]
    assert run_in_link(link, send, wait_until) == (0, ['limits']), 'the second request waits'
    clock[0] = 100.5            # a poll falls due while a request is in flight: it waits too
    link.poll_clock_moved()
    run_in_link(link, lambda: None, wait_until)
    assert device.polls == 1 and link.busy
    assert wait_until(lambda: device.kinds() == [('RateAck', 'rate')], timeout=5), \
        'the second request leaves once the first timed out'
    assert link.counters.no_reply == 1
    assert wait_until(lambda: device.polls == 2, timeout=5), 'then the poll'


def test_a_link_on_the_monotonic_clock_wakes_itself_for_its_polls(make_link, wait_until,
                                                                  monkeypatch):
    monkeypatch.setattr(link_module, 'PATH_CHECK_PERIOD', 3600.0)   # nothing else falls due
    link, device = make_link(poll_period=0.05)
    assert wait_until(lambda: device.polls >= 4, timeout=5)


def test_each_frame_of_one_read_is_stamped_from_its_own_arrival(make_link):
    link, device = make_link(start=False, parser=vn100.Vn100Parser(vn100.ROLE_HOST),
                             frame_delimiter=b'\n')
    line = vn100.encode(vn100.RegisterReply('WRG', 7, ('40',)))
    read_at = 5_000_000_000
    link.feed(line * 3, read_at)
    stamps = [stamp for _, _, stamp in device.messages]
    line_ns = len(line) * BITS_PER_BYTE * 1e9 / BAUD
    assert len(stamps) == 3
    assert stamps[2] == read_at, 'the last frame ended as the read returned'
    assert stamps[1] == pytest.approx(read_at - line_ns, abs=1)
    assert stamps[0] == pytest.approx(read_at - 2 * line_ns, abs=1)
    link.feed(line + line[:10], read_at)          # same read time, a partial line after it
    link.feed(line[10:], read_at)                 # a clock that did not move
    later = [stamp for _, _, stamp in device.messages[3:]]
    assert len(later) == 2
    assert stamps[2] < later[0] < later[1], 'stamps strictly increase whatever the clock does'


def test_line_split_keeps_every_frame_and_counts_garbage_once(make_link):
    link, device = make_link(start=False, frame_delimiter=b'\n')
    link.feed(b'noise\n' + hull.encode(READING) + b'\n\n' + hull.encode(READING)[:-1], 1)
    link.feed(hull.encode(READING)[-1:], 2)
    assert device.kinds() == [('HullReading', None)] * 2
    assert int(link.status.report(0.0).value('errors_garbage_bytes')) > 0


class Pty:
    """A real pty whose slave is reached through a symlink that the test can re-point."""

    def __init__(self, link_path):
        self.link_path = str(link_path)
        self.master = None
        self.plug()

    def plug(self):
        self.master, slave = os.openpty()
        name = os.ttyname(slave)
        os.close(slave)
        if os.path.lexists(self.link_path):
            os.remove(self.link_path)
        os.symlink(name, self.link_path)

    def unplug(self):
        os.close(self.master)
        os.remove(self.link_path)
        self.master = None

    def write(self, data):
        os.write(self.master, data)


@pytest.fixture
def pty(tmp_path):
    device = Pty(tmp_path / 'hull')
    yield device
    if device.master is not None:
        device.unplug()


def test_over_a_pty_lines_arrive_and_an_unplugged_device_comes_back(make_link, pty, wait_until,
                                                                    caplog):
    caplog.set_level(logging.DEBUG, logger='test_link')
    link, device = make_link(port=pty.link_path, frame_delimiter=b'\n', reconnect_period=0.02)
    assert wait_until(lambda: device.connections == 1 and link.status.is_connected, timeout=5)
    pty.write(hull.encode(READING) * 3)
    assert wait_until(lambda: len(device.messages) == 3, timeout=5)
    stamps = [stamp for _, _, stamp in device.messages]
    assert stamps == sorted(set(stamps)), 'one read or several, stamps strictly increase'

    pty.unplug()
    assert wait_until(lambda: not link.status.is_connected, timeout=5)
    assert any(r.levelno == logging.WARNING and 'retrying every' in r.getMessage()
               for r in caplog.records)
    pty.plug()
    assert wait_until(lambda: link.counters.reconnects == 1 and device.connections == 2,
                      timeout=5), \
        (link.status.report(0.0), link.counters, device.connections)
    pty.write(hull.encode(READING))
    assert wait_until(lambda: len(device.messages) == 4, timeout=5)
    report = link.status.report(0.0)
    assert (report.value('connections'), report.value('disconnections')) == ('2', '1')


def test_a_device_gone_while_stopping_is_not_a_warning(make_link, pty, wait_until, caplog):
    caplog.set_level(logging.DEBUG, logger='test_link')
    link, device = make_link(port=pty.link_path, reconnect_period=0.02)
    assert wait_until(lambda: device.connections == 1, timeout=5)
    link.stopping()
    pty.unplug()
    assert wait_until(lambda: not link.status.is_connected, timeout=5)
    gone = [r for r in caplog.records if 'while stopping' in r.getMessage()]
    assert gone and all(r.levelno == logging.DEBUG for r in gone)
    assert not [r for r in caplog.records if r.levelno >= logging.WARNING]


def test_a_failing_callback_is_logged_and_the_thread_goes_on(make_link, wait_until, caplog):
    link, device = make_link(reconnect_period=0.01)
    link.submit(lambda: 1 / 0)
    assert wait_until(lambda: any('ZeroDivisionError' in r.getMessage() for r in caplog.records),
                      timeout=5)
    run_in_link(link, lambda: link.request(hull.encode(READING)), wait_until)
    assert wait_until(lambda: device.messages, timeout=5), 'the I/O thread still runs'
    assert link.status.report(0.0).value('errors_internal') == '1'


def test_an_unanswered_set_up_request_is_sent_again_then_named(make_link, wait_until, caplog):
    link, _ = make_link(parser=ballast.BallastParser(), reply_timeout=0.05)
    run_in_link(link, lambda: link.request(b'', 'limits', reply_of(ballast.Limits), resends=2),
                wait_until)                 # loop:// never answers it
    assert wait_until(lambda: link.counters.no_reply == 3, timeout=5)
    assert wait_until(lambda: any('no reply to the limits request after 3 tries'
                                  in r.getMessage() for r in caplog.records), timeout=5)
    assert link.counters.requests == 3 and link.pending == ()
    with pytest.raises(ValueError, match='resends'):
        link.request(b'', resends=1)


def test_a_request_answered_on_its_second_try_is_done(make_link, pty, wait_until):
    os.set_blocking(pty.master, False)
    link, device = make_link(port=pty.link_path, reply_timeout=0.5)
    set_rate = hull.encode(hull.SetRate(2.0))
    assert wait_until(lambda: device.connections == 1, timeout=5)
    run_in_link(link, lambda: link.request(set_rate, 'rate', reply_of(hull.RateAck), resends=2),
                wait_until)
    received = bytearray()

    def read_master():
        try:
            received.extend(os.read(pty.master, 1024))
        except BlockingIOError:
            pass
        return received.count(set_rate) >= 2
    assert wait_until(read_master, timeout=5), 'the first try timed out and went again'
    pty.write(hull.encode(hull.RateAck(2.0)))
    assert wait_until(lambda: device.messages, timeout=5)
    assert device.kinds() == [('RateAck', 'rate')]
    counters = link.counters      # a loaded machine may let the second try time out too
    assert counters.requests >= 2 and counters.replies == 1
    assert counters.no_reply == counters.requests - 1
    assert link.pending == (), 'answered: not sent again'


def read_master_until(pty, received, wanted):
    """Read what the link wrote to the pty into ``received``; whether it holds ``wanted``."""
    try:
        received.extend(os.read(pty.master, 1024))
    except BlockingIOError:
        pass
    return received.count(wanted)


def test_work_handed_to_an_idle_link_runs_at_once_not_at_its_next_timeout(
        make_link, pty, wait_until, monkeypatch):
    monkeypatch.setattr(link_module, 'PATH_CHECK_PERIOD', 3600.0)   # nothing else falls due
    os.set_blocking(pty.master, False)
    link, device = make_link(port=pty.link_path)
    assert wait_until(lambda: device.connections == 1, timeout=5)
    query = hull.encode(hull.Query())
    received = bytearray()
    for count in range(1, 4):           # nothing arrives: the thread sleeps until woken
        link.submit(lambda: link.request(query))
        assert wait_until(lambda: read_master_until(pty, received, query) == count,
                          timeout=5, period=0.002), f'write {count} never left'


def test_an_idle_link_wakes_a_few_times_a_second(make_link, pty, wait_until):
    link, device = make_link(port=pty.link_path)
    assert wait_until(lambda: device.connections == 1, timeout=5)
    turns, start = link.counters.turns, time.monotonic()
    wait_until(lambda: time.monotonic() - start >= 1.0, timeout=2)     # a window, no condition
    rate = (link.counters.turns - turns) / (time.monotonic() - start)
    assert rate < 10, f'{rate:.0f} wake-ups a second on a silent line'


def test_a_port_path_pointed_at_another_device_is_noticed_while_silent(make_link, pty,
                                                                       wait_until):
    link, device = make_link(port=pty.link_path, frame_delimiter=b'\n', reconnect_period=0.02)
    assert wait_until(lambda: device.connections == 1, timeout=5)
    old_master = pty.master
    pty.plug()                          # a new device behind the path, the old one still open
    try:
        assert wait_until(lambda: link.counters.reconnects == 1 and device.connections == 2,
                          timeout=5), (link.status.report(0.0), link.counters)
        pty.write(hull.encode(READING))
        assert wait_until(lambda: len(device.messages) == 1, timeout=5), 'read from the new one'
    finally:
        os.close(old_master)


def test_polls_on_a_fast_foreign_clock_keep_their_rate(make_link, pty, wait_until):
    clock = [0.0]                       # a pty: loop:// has no descriptor, its reads block
    link, device = make_link(port=pty.link_path, poll_period=0.02, poll_clock=lambda: clock[0])
    assert wait_until(lambda: device.polls == 1, timeout=5)
    polls = device.polls
    for _ in range(500):                # 5 s of a clock 10x the wall clock or faster
        clock[0] += 0.01
        link.poll_clock_moved()         # what the owner's clock does on each tick
        time.sleep(0.001)
    assert wait_until(lambda: device.polls - polls >= 0.8 * 250, timeout=5), \
        f'{device.polls - polls} polls in 5 s of a 50 Hz schedule'
    assert device.polls - polls <= 251


def test_a_clock_tick_before_the_next_poll_does_not_wake_the_thread(make_link, pty, wait_until):
    clock = [0.0]
    link, device = make_link(port=pty.link_path, poll_period=1.0, poll_clock=lambda: clock[0])
    assert wait_until(lambda: device.polls == 1, timeout=5)
    assert wait_until(lambda: not link.pending, timeout=5)      # the first poll timed out
    turns = link.counters.turns
    for _ in range(50):                 # ticks within the period: nothing falls due
        clock[0] += 0.01
        link.poll_clock_moved()
    assert link.counters.turns - turns < 5, 'woken by ticks with nothing due'
    clock[0] = 1.0                      # the next poll's time
    link.poll_clock_moved()
    assert wait_until(lambda: device.polls == 2, timeout=5)
