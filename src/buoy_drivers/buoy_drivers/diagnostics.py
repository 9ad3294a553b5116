"""
Health of one serial device, as the drivers report it on /diagnostics (no ROS here).

:class:`DeviceStatus` is fed events by a driver (connected, disconnected, a valid frame,
an error of some kind, a device fault raised or cleared, a transient warning) and turns
them into a :class:`StatusReport` whose level follows diagnostic_msgs/DiagnosticStatus:

- ERROR: the port is not connected, or a device fault is present (servo overload, pump stall);
- STALE: connected but no valid frame for ``stale_after`` seconds (the device went silent);
- WARN: errors were counted, or a warning was raised (e.g. a refused command), in the last
  ``warn_hold`` seconds, or since the last report (so a 1 Hz publisher never misses one);
- OK otherwise.

Precedence is that order, except that silence wins over a device fault: a fault reported by
a device that has stopped talking is itself stale. All methods are thread-safe.
"""
import collections
from dataclasses import dataclass, field
import threading

from .protocols import stream_parser

OK = 0
WARN = 1
ERROR = 2
STALE = 3

CONNECTED = 'connected'
DISCONNECTED = 'disconnected'

# Error kinds the drivers count: the parsers' (see protocols.stream_parser), and the link's.
ERROR_GARBAGE = stream_parser.ERROR_GARBAGE
ERROR_CHECKSUM = stream_parser.ERROR_CHECKSUM
ERROR_FRAMING = stream_parser.ERROR_FRAMING
ERROR_NO_REPLY = 'no_reply'            # a request the device did not answer in time
ERROR_IO = 'io'                        # port reads/writes that failed (device gone)
ERROR_DEVICE = 'device_error'          # error replies from the device
ERROR_REFUSED = 'refused_command'      # commands the driver refused (out of range)


@dataclass(frozen=True)
class StatusReport:
    """One snapshot: what a DiagnosticStatus carries."""

    name: str
    hardware_id: str
    level: int
    message: str
    values: tuple = field(default_factory=tuple)   # (key, text) pairs

    def value(self, key: str) -> str:
        """Return the text of value ``key``; KeyError naming it if absent."""
        for name, text in self.values:
            if name == key:
                return text
        raise KeyError(f"status '{self.name}' has no value '{key}'")


class DeviceStatus:
    """Event counters and health rules of one device; ``now`` is seconds on any monotonic clock."""

    def __init__(self, name: str, hardware_id: str, stale_after: float,
                 warn_hold: float = 5.0, rate_window: float = 5.0):
        if stale_after <= 0:
            raise ValueError(f'stale_after of {name} must be positive, got {stale_after}')
        if warn_hold < 0 or rate_window <= 0:
            raise ValueError(f'warn_hold must be >= 0 and rate_window > 0 for {name}')
        self.name = name
        self.hardware_id = hardware_id
        self.stale_after = float(stale_after)
        self.warn_hold = float(warn_hold)
        self.rate_window = float(rate_window)
        self._lock = threading.Lock()
        self._state = DISCONNECTED
        self._reason = 'not opened yet'
        self._connected_at = None
        self._last_frame = None
        self._frames = 0
        self._frame_times = collections.deque()
        self._errors = collections.Counter()
        self._last_error_at = None
        self._last_error_kind = None
        self._error_reported = True
        self._connections = 0
        self._disconnections = 0
        self._faults = {}
        self._warning = None      # (message, time raised, reported yet)

    # --- events ------------------------------------------------------------------------
    def connected(self, now: float) -> None:
        """Record that the port is open (counted once per connection)."""
        with self._lock:
            if self._state != CONNECTED:
                self._state = CONNECTED
                self._connected_at = now
                self._connections += 1
                self._reason = ''

    def disconnected(self, now: float, reason: str) -> None:
        """Record that the port failed or could not be opened; ``reason`` says why."""
        with self._lock:
            if self._state == CONNECTED:
                self._disconnections += 1
            self._state = DISCONNECTED
            self._reason = reason
            self._frame_times.clear()

    def frame(self, now: float) -> None:
        """Record a valid frame."""
        with self._lock:
            self._frames += 1
            self._last_frame = now
            self._frame_times.append(now)
            self._trim(now)

    def error(self, kind: str, now: float, count: int = 1) -> None:
        """``count`` errors of ``kind`` (e.g. ERROR_CHECKSUM) happened."""
        if count <= 0:
            return
        with self._lock:
            self._errors[kind] += count
            self._last_error_at = now
            self._last_error_kind = kind
            self._error_reported = False

    def set_fault(self, key: str, message: str) -> None:
        """Record a device fault (ERROR until :meth:`clear_fault`)."""
        with self._lock:
            self._faults[key] = message

    def clear_fault(self, key: str) -> None:
        """Clear the device fault ``key`` (no-op if not set)."""
        with self._lock:
            self._faults.pop(key, None)

    def warn(self, message: str, now: float) -> None:
        """Record a transient warning, reported for ``warn_hold`` seconds."""
        with self._lock:
            self._warning = (message, now, False)

    # --- queries -----------------------------------------------------------------------
    @property
    def is_connected(self) -> bool:
        """Whether the port is open."""
        return self._state == CONNECTED

    def frame_rate(self, now: float) -> float:
        """Return valid frames per second over the last ``rate_window`` s of connection."""
        with self._lock:
            return self._frame_rate(now)

    def report(self, now: float, extra_values=()) -> StatusReport:
        """Report the level, a one-line message and the values (plus ``extra_values`` pairs)."""
        with self._lock:
            level, message = self._level(now)
            age = now - self._last_frame if self._last_frame is not None else None
            values = [
                ('connection', self._state),
                ('frames', str(self._frames)),
                ('frame_rate_hz', '%.2f' % self._frame_rate(now)),
                ('seconds_since_last_frame', 'never' if age is None else '%.3f' % age),
                ('connections', str(self._connections)),
                ('disconnections', str(self._disconnections)),
                ('errors_total', str(sum(self._errors.values()))),
            ]
            values += [('errors_' + kind, str(count))
                       for kind, count in sorted(self._errors.items())]
            values += [('fault_' + key, text) for key, text in sorted(self._faults.items())]
            self._error_reported = True
            if self._warning is not None:
                self._warning = self._warning[:2] + (True,)
        values += [(str(k), str(v)) for k, v in extra_values]
        return StatusReport(self.name, self.hardware_id, level, message, tuple(values))

    # --- internals (lock held) ---------------------------------------------------------
    def _trim(self, now: float) -> None:
        while self._frame_times and self._frame_times[0] < now - self.rate_window:
            self._frame_times.popleft()

    def _frame_rate(self, now: float) -> float:
        if self._state != CONNECTED:
            return 0.0
        self._trim(now)
        span = min(self.rate_window, now - self._connected_at)
        return len(self._frame_times) / span if span > 0 else 0.0

    def _level(self, now: float):
        if self._state != CONNECTED:
            return ERROR, f'disconnected: {self._reason}'
        fresh = self._last_frame is not None and self._last_frame >= self._connected_at
        since = self._last_frame if fresh else self._connected_at
        if now - since > self.stale_after:
            return STALE, f'no valid data for {now - since:.1f} s (timeout {self.stale_after:g} s)'
        if self._faults:
            return ERROR, '; '.join(self._faults[key] for key in sorted(self._faults))
        recent = []
        if self._warning is not None and (now - self._warning[1] <= self.warn_hold
                                          or not self._warning[2]):
            recent.append(self._warning[0])
        if self._last_error_at is not None and (now - self._last_error_at <= self.warn_hold
                                                or not self._error_reported):
            kind = self._last_error_kind
            recent.append(f'{kind} errors: {self._errors[kind]} '
                          f'({sum(self._errors.values())} errors of all kinds)')
        if recent:
            return WARN, '; '.join(recent)
        return OK, 'receiving data'
