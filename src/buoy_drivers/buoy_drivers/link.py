"""
The link to one serial device: I/O thread, polls, request/reply matching, reconnects (no ROS).

A :class:`DeviceLink` owns a :class:`~buoy_drivers.transport.SerialTransport` and the
device's stream parser while it runs. Its thread, and only its thread, touches them:

- it sleeps in one wait until something is due: bytes arrive on the port, a poll falls
  due, the oldest pending request's reply times out, or another thread hands it work
  (:meth:`submit`, :meth:`poll_clock_moved`, :meth:`stop` wake it at once). A port without a file
  descriptor (a pyserial URL such as ``loop://``) is read with its ``transport.timeout``
  instead, a bounded wait;
- it feeds what it reads to the parser; a valid message goes to
  ``on_message(message, request, stamp_ns)``, where ``request`` is the :class:`Request` it
  answers, or None for a message the device sent unasked;
- a request names the replies that answer it (``answered_by``, a predicate on a decoded
  message): a reply goes to the oldest pending request it answers, never to another one;
  a request still unanswered ``reply_timeout`` seconds after it was sent counts as
  ``no_reply`` (and, with ``resync_on_timeout``, the parser drops a half-received reply);
  a request made with ``resends`` is then sent again, up to that many times, and a warning
  names it when its last try goes unanswered (set-up requests: a device still starting, or
  a reply lost on the line, must not leave the device unconfigured);
- with ``half_duplex`` (a bus such as RS-485, where the device's reply and the next request
  would collide) one request is in flight at a time: the next one waits in a queue until the
  reply comes or times out, and a poll falls due only when nothing is in flight or queued;
- it calls ``poll()`` (request/response devices) every ``poll_period`` seconds of
  ``poll_clock``. On the default monotonic clock the wait ends when the next poll is due;
  any other clock (simulation time) runs at a rate the link does not know, so its owner
  calls :meth:`poll_clock_moved` whenever that clock advances. Reply timeouts and
  reconnects always run on the monotonic wall clock;
- while the line is silent it checks, every ``PATH_CHECK_PERIOD`` at most, that the port's
  path still names the device it opened (never while bytes flow: a device that goes away
  also fails its reads at once);
- on a transport failure it closes the port and reopens it every ``reconnect_period``
  seconds, then calls ``on_connected()`` again (the device's set-up requests).

Each message is stamped from its own arrival: the read time less the time the bytes after
its frame took on the line (10 bits a byte at the transport's baud rate), split at
``frame_delimiter`` (line protocols); stamps strictly increase. Health events go to a
:class:`~buoy_drivers.diagnostics.DeviceStatus`.
"""
import collections
from dataclasses import dataclass
import queue
import select
import socket
import threading
import time
from typing import Callable

from . import diagnostics
from .transport import TransportError

BITS_PER_BYTE = 10          # 8N1: start bit, 8 data bits, stop bit
LOG_THROTTLE = 5.0          # s between two logs of the same failing handler
PATH_CHECK_PERIOD = 0.5     # s of silence on the line between two checks of the port's path


@dataclass(frozen=True)
class Request:
    """A request sent to the device: what it was, what answers it, when it left (monotonic s)."""

    kind: str
    answered_by: Callable[[object], bool]
    sent_at: float
    data: bytes = b''
    resends: int = 0           # times it is still sent again when unanswered
    tries: int = 1             # times it has been sent


def reply_of(*types, where=None) -> Callable[[object], bool]:
    """Return a predicate: a message of one of ``types`` for which ``where(message)`` holds."""
    def answers(message) -> bool:
        return isinstance(message, types) and (where is None or where(message))
    return answers


@dataclass
class LinkCounters:
    """What the link has done since it was created."""

    requests: int = 0          # requests sent that await a reply
    replies: int = 0           # messages matched to a pending request
    no_reply: int = 0          # requests that timed out
    unsolicited: int = 0       # messages that answer no pending request (streamed data)
    reconnects: int = 0        # times the port was reopened after a failure
    turns: int = 0             # turns of the I/O loop, each one after a wait (wake-ups)


def _ignore(*_args) -> None:
    pass


def next_poll_time(due: float, now: float, period: float) -> float:
    """
    Return when the poll after one due at ``due`` and sent at ``now`` falls due.

    On schedule: a poll late by less than a period leaves the next one where it was, so a
    late cycle costs no rate; a longer stall starts the schedule afresh from ``now``.
    """
    following = due + period
    return following if following > now else now + period


class DeviceLink:
    """
    One device behind one serial transport, run by one I/O thread (see the module docstring).

    ``on_connected()``, ``poll()`` and ``on_message(message, request, stamp_ns)`` run in the
    I/O thread; they may call :meth:`request`. ``stamp_clock()`` gives stamps in ns (the
    node's clock), ``poll_clock()`` seconds; ``log`` is a logger with
    debug/info/warning/error.
    """

    def __init__(self, transport, parser, status: diagnostics.DeviceStatus, log, *,
                 on_message, on_connected=_ignore, poll=_ignore, poll_period: float = None,
                 reply_timeout: float = 0.1, reconnect_period: float = 0.2,
                 resync_on_timeout: bool = False, half_duplex: bool = False,
                 frame_delimiter: bytes = None,
                 poll_clock=time.monotonic, stamp_clock=time.time_ns):
        if poll_period is not None and poll_period <= 0:
            raise ValueError(f'poll_period must be positive, got {poll_period}')
        if reply_timeout <= 0 or reconnect_period <= 0:
            raise ValueError('reply_timeout and reconnect_period must be positive, '
                             f'got {reply_timeout} and {reconnect_period}')
        self.transport = transport
        self.parser = parser
        self.status = status
        self.log = log
        self.counters = LinkCounters()
        self.poll_period = poll_period
        self.reply_timeout = float(reply_timeout)
        self.reconnect_period = float(reconnect_period)
        self.resync_on_timeout = resync_on_timeout
        self.half_duplex = half_duplex
        self.frame_delimiter = frame_delimiter
        self.poll_clock = poll_clock
        self._poll_clock_is_wall = poll_clock is time.monotonic    # the wait knows its rate
        self.stamp_clock = stamp_clock
        self._on_message = on_message
        self._on_connected = on_connected
        self._poll = poll
        self._pending = collections.deque()
        self._queued = collections.deque()      # half duplex: _submit() arguments to send
        self._outbox = queue.SimpleQueue()
        self._stop = threading.Event()
        self._stopping = threading.Event()
        self._thread = None
        self._waker = None          # (receiving, sending) socket pair while the thread runs
        self._waker_lock = threading.Lock()
        self._wake_receiver = None  # the thread's end of the pair
        self._last_stamp = 0
        self._next_poll = None      # poll_clock s of the next poll
        self._quiet_since = 0.0     # monotonic s of the last byte read or path check
        self._last_failure_log = -LOG_THROTTLE
        self._lost = False          # the port failed at least once

    # --- control (any thread) ----------------------------------------------------------
    @property
    def running(self) -> bool:
        """Whether the I/O thread runs."""
        return self._thread is not None

    def start(self, name: str = 'device-io') -> 'DeviceLink':
        """Start the I/O thread (set-up requests first); returns self."""
        if self._thread is None:
            self._stop.clear()
            self._stopping.clear()
            receiving, sending = socket.socketpair()
            receiving.setblocking(False)
            sending.setblocking(False)
            self._waker = (receiving, sending)
            self._wake_receiver = receiving
            self._thread = threading.Thread(target=self._run, name=name, daemon=True)
            self._thread.start()
        return self

    def stop(self, timeout: float = 2.0) -> None:
        """Stop the I/O thread (the port stays as it is: the owner closes it)."""
        self._stopping.set()
        self._stop.set()
        self._wake()
        if self._thread is not None:
            self._thread.join(timeout=timeout)
            self._thread = None
        with self._waker_lock:
            waker, self._waker = self._waker, None
        for end in waker or ():
            end.close()

    def stopping(self) -> None:
        """
        Expect the device to vanish: the process is stopping, that is no fault.

        Only sets a flag, so a signal handler may call it.
        """
        self._stopping.set()

    def submit(self, work) -> None:
        """Run ``work()`` in the I/O thread (e.g. from a ROS callback); dropped on a failure."""
        self._outbox.put(work)
        self._wake()

    def poll_clock_moved(self, *_jump) -> None:
        """
        Tell the I/O thread that ``poll_clock`` moved (any thread); it wakes if a poll is due.

        Fit to be a clock's jump callback (the jump it is given is not needed). Every /clock
        message calls it: the thread wakes only when the next poll has fallen due, or the
        clock went back (a stale ``_next_poll`` read here costs one turn at most).
        """
        next_poll = self._next_poll
        if next_poll is not None and self.poll_period is not None:
            now = self.poll_clock()
            if next_poll - self.poll_period <= now < next_poll:
                return
        self._wake()

    def _wake(self) -> None:
        """Make the I/O thread's wait return (a byte on the wake-up socket)."""
        with self._waker_lock:
            if self._waker is None:
                return
            try:
                self._waker[1].send(b'\0')
            except OSError:         # full: the thread has wake-ups to read already
                pass

    # --- for the callbacks (I/O thread) ------------------------------------------------
    def request(self, data: bytes, kind: str = None, answered_by=None, resends: int = 0) -> None:
        """
        Write ``data``; with ``kind``, await a reply ``answered_by(message)`` accepts.

        An unanswered request is sent again, up to ``resends`` times.
        """
        if (kind is None) != (answered_by is None):
            raise ValueError('a request needs both kind and answered_by, or neither')
        if resends < 0 or (resends and kind is None):
            raise ValueError(f'resends must be 0, or positive for a request that awaits a '
                             f'reply, got {resends}')
        self._submit(data, kind, answered_by, resends, 1)

    def _submit(self, data: bytes, kind, answered_by, resends, tries) -> None:
        """Send now, or (half duplex, a request in flight) queue; ``tries`` counts this one."""
        if self.busy:
            self._queued.append((data, kind, answered_by, resends, tries))
        else:
            self._send(data, kind, answered_by, resends, tries)

    @property
    def pending(self) -> tuple:
        """Return the requests awaiting their reply, oldest first."""
        return tuple(self._pending)

    @property
    def busy(self) -> bool:
        """Whether a half-duplex link has a request in flight or queued (a poll waits)."""
        return self.half_duplex and bool(self._pending or self._queued)

    def _send(self, data: bytes, kind, answered_by, resends, tries) -> None:
        self.transport.write(data)
        if kind is not None:
            self._pending.append(Request(kind, answered_by, time.monotonic(), data, resends,
                                         tries))
            self.counters.requests += 1

    def _send_queued(self) -> None:
        """Half duplex: send queued requests while none is in flight."""
        while self._queued and not self._pending:
            self._send(*self._queued.popleft())

    # --- the I/O thread ----------------------------------------------------------------
    def _run(self) -> None:
        need_setup = True
        while not self._stop.is_set():
            try:
                if not self.transport.is_open:
                    self.transport.open()
                    self.status.connected(time.monotonic())
                    if self._lost:
                        self.counters.reconnects += 1
                        self.log.info(f"reconnected to '{self.transport.port}'")
                    need_setup = True
                if need_setup:
                    self._pending.clear()
                    self._queued.clear()
                    self.parser.reset()
                    self._next_poll = None
                    self._quiet_since = time.monotonic()
                    self._on_connected()
                    need_setup = False
                self._cycle()
            except TransportError as error:
                self._on_lost(error)
            except Exception as error:    # a bug in a callback must not kill the I/O thread
                now = time.monotonic()
                if now - self._last_failure_log >= LOG_THROTTLE:
                    self.log.error(f'device I/O error: {error!r}')
                    self._last_failure_log = now
                self.status.error('internal', now)
                self._stop.wait(self.reconnect_period)

    def _cycle(self) -> None:
        """One turn: submitted work, expired requests, a poll if due, one wait and read."""
        self._run_submitted()
        self._expire(time.monotonic())
        self._poll_if_due()
        self._send_queued()
        data = self._wait_and_read(self._wait_time(time.monotonic()))
        self.counters.turns += 1
        if data:
            self._quiet_since = time.monotonic()
            self.feed(data, self.stamp_clock())
        else:
            self._check_path()
        self._send_queued()

    def _poll_if_due(self) -> None:
        if self.poll_period is None or self.busy:
            return
        now = self.poll_clock()
        if self._next_poll is None or now < self._next_poll - self.poll_period:
            self._next_poll = now               # first poll, or the clock went back
        if now >= self._next_poll:
            self._poll()
            self._next_poll = next_poll_time(self._next_poll, now, self.poll_period)

    def _wait_time(self, now: float) -> float:
        """Return how long the wait may last: until the first thing that falls due."""
        due = self._quiet_since + PATH_CHECK_PERIOD
        if self._pending:
            due = min(due, min(r.sent_at for r in self._pending) + self.reply_timeout)
        if self._next_poll is not None and not self.busy and self._poll_clock_is_wall:
            due = min(due, self._next_poll)     # other clocks: poll_clock_moved() wakes
        return max(0.0, due - now)

    def _wait_and_read(self, timeout: float) -> bytes:
        """Wait up to ``timeout`` s for bytes or a wake-up; return the bytes read (or b'')."""
        fd = self.transport.fileno()
        receiving = self._wake_receiver
        if fd is None:                      # no descriptor to wait on: a bounded read
            self._drain(receiving)
            return self.transport.read()
        readable, _, _ = select.select((fd, receiving), (), (), timeout)
        if receiving in readable:
            self._drain(receiving)
        return self.transport.read() if fd in readable else b''

    @staticmethod
    def _drain(receiving: socket.socket) -> None:
        try:
            receiving.recv(4096)
        except BlockingIOError:
            pass

    def _check_path(self) -> None:
        """Silent for PATH_CHECK_PERIOD: check that the port's path still names the device."""
        now = time.monotonic()
        if now - self._quiet_since >= PATH_CHECK_PERIOD:
            self._quiet_since = now
            self.transport.check_present()

    def _on_lost(self, error: TransportError) -> None:
        self._lost = True
        if self._stopping.is_set():
            self.log.debug(f'{error} (while stopping)')
        elif self.status.is_connected:
            self.log.warning(f'{error}; retrying every {self.reconnect_period:g} s')
            self.status.error(diagnostics.ERROR_IO, time.monotonic())
        self.status.disconnected(time.monotonic(), str(error))
        self.transport.close()
        self._drop_submitted()
        self._stop.wait(self.reconnect_period)

    def feed(self, data: bytes, read_stamp: int) -> None:
        """
        Parse ``data`` read at ``read_stamp`` (ns); stamp and dispatch each message.

        The I/O thread calls it for every read; a test may call it directly.
        """
        now = time.monotonic()
        ns_per_byte = BITS_PER_BYTE * 1e9 / self.transport.baudrate
        for end, chunk in self._chunks(data):
            arrival = read_stamp - round((len(data) - end) * ns_per_byte)
            for message in self._parse(chunk, now):
                self._last_stamp = max(arrival, self._last_stamp + 1)
                self.status.frame(now)
                self._on_message(message, self._match(message), self._last_stamp)

    def _chunks(self, data: bytes):
        """(end offset, bytes) pieces of ``data``, each ending after a frame delimiter."""
        if self.frame_delimiter is None:
            yield len(data), data
            return
        start = 0
        while start < len(data):
            found = data.find(self.frame_delimiter, start)
            end = len(data) if found < 0 else found + len(self.frame_delimiter)
            yield end, data[start:end]
            start = end

    def _parse(self, chunk: bytes, now: float) -> list:
        before = self.parser.stats.error_counts()
        messages = self.parser.feed(chunk)
        for kind, count in self.parser.stats.error_counts().items():   # errors_<kind>
            self.status.error(kind, now, count - before[kind])
        return messages

    def _match(self, message):
        """Return (and remove) the oldest pending request ``message`` answers, or None."""
        for request in self._pending:
            if request.answered_by(message):
                self._pending.remove(request)
                self.counters.replies += 1
                return request
        self.counters.unsolicited += 1
        return None

    def _expire(self, now: float) -> None:
        expired = [r for r in self._pending if now - r.sent_at >= self.reply_timeout]
        if not expired:
            return
        for request in expired:
            self._pending.remove(request)
        self.counters.no_reply += len(expired)
        self.status.error(diagnostics.ERROR_NO_REPLY, now, len(expired))
        if self.resync_on_timeout:      # a half reply would corrupt the next one
            self.parser.reset()
        for request in expired:
            if request.resends:
                self._submit(request.data, request.kind, request.answered_by,
                             request.resends - 1, request.tries + 1)
            elif request.tries > 1:
                self.log.warning(f'no reply to the {request.kind} request after '
                                 f'{request.tries} tries')

    def _run_submitted(self) -> None:
        while True:
            try:
                work = self._outbox.get_nowait()
            except queue.Empty:
                return
            work()

    def _drop_submitted(self) -> None:
        while True:
            try:
                self._outbox.get_nowait()
            except queue.Empty:
                return
