"""
Byte transport to one serial device: a device path, a pty, or any pyserial URL (``loop://``).

No ROS here. A :class:`SerialTransport` opens, reads with a timeout, writes, closes and
reopens its port, counts the bytes both ways, and turns every pyserial/OS failure into a
:class:`TransportError` that names the port. A device that disappears (USB unplug, the
pty's other side closing) surfaces as a TransportError from :meth:`read` or :meth:`write`,
and a port path that vanished or now names another device (a udev or pty symlink) from
:meth:`check_present`; the caller closes and calls :meth:`open` again until it succeeds.
:meth:`fileno` gives the descriptor to wait on (None for URLs such as ``loop://``).
"""
from dataclasses import dataclass
import io
import os
import threading

import serial

MAX_READ_SIZE = 4096


class TransportError(IOError):
    """The port cannot be opened, read or written; the message names the port."""

    def __init__(self, port: str, reason: str):
        super().__init__(f"serial port '{port}': {reason}")
        self.port = port
        self.reason = reason


@dataclass
class TransportCounters:
    """Totals since the transport was created (they survive reconnections)."""

    bytes_read: int = 0
    bytes_written: int = 0
    opens: int = 0             # successful opens, the first included
    open_failures: int = 0
    io_errors: int = 0         # reads or writes that failed (device gone)


def _is_url(port: str) -> bool:
    return '://' in port


class SerialTransport:
    """
    One serial port, opened with ``serial.serial_for_url``.

    ``timeout`` (s) bounds each :meth:`read`; ``write_timeout`` (s) bounds each write.
    Thread use: one thread reads while others write; open/close are serialised.
    """

    def __init__(self, port: str, baudrate: int = 115200, timeout: float = 0.05,
                 write_timeout: float = 0.5):
        if not isinstance(port, str) or not port.strip():
            raise ValueError('port must be a non-empty device path or pyserial URL')
        if int(baudrate) <= 0:
            raise ValueError(f"baudrate of '{port}' must be positive, got {baudrate}")
        if timeout <= 0 or write_timeout <= 0:
            raise ValueError(f"timeouts of '{port}' must be positive, "
                             f'got {timeout} and {write_timeout}')
        self.port = port
        self.baudrate = int(baudrate)
        self.timeout = float(timeout)
        self.write_timeout = float(write_timeout)
        self.counters = TransportCounters()
        self._serial = None
        self._opened_path = None   # what a symlinked port pointed to when opened
        self._lock = threading.Lock()

    @property
    def is_open(self) -> bool:
        """Whether the port is open."""
        return self._serial is not None

    def open(self) -> None:  # noqa: A003 - the transport's verb, as pyserial's
        """Open the port (no-op if open); raise TransportError naming the port and the reason."""
        with self._lock:
            if self._serial is not None:
                return
            if not _is_url(self.port) and not os.path.exists(self.port):
                self.counters.open_failures += 1
                raise TransportError(self.port,
                                     'no such device (not plugged in, or the path is wrong)')
            try:
                handle = serial.serial_for_url(
                    self.port, baudrate=self.baudrate, timeout=self.timeout,
                    write_timeout=self.write_timeout,
                    exclusive=None if _is_url(self.port) else True)
            except (serial.SerialException, OSError, ValueError) as error:
                self.counters.open_failures += 1
                raise TransportError(self.port, f'cannot open: {error}') from error
            handle.reset_input_buffer()
            self._serial = handle
            self._opened_path = None if _is_url(self.port) else os.path.realpath(self.port)
            self.counters.opens += 1

    def close(self) -> None:
        """Close the port if open; never raises."""
        with self._lock:
            handle, self._serial = self._serial, None
        if handle is not None:
            try:
                handle.close()
            except (serial.SerialException, OSError):
                pass

    def fileno(self):
        """Return the open port's file descriptor to wait on, or None (not open, or a URL)."""
        handle = self._serial
        if handle is None:
            return None
        try:
            return handle.fileno()
        except io.UnsupportedOperation:    # io.RawIOBase's answer: a URL without one
            return None

    def read(self, size: int = MAX_READ_SIZE) -> bytes:
        """Return what arrived (waiting at most ``timeout`` for the first byte); b'' on timeout."""
        handle = self._require_open()
        try:
            first = handle.read(1)
            if not first:
                return b''
            waiting = handle.in_waiting
            data = first + (handle.read(min(waiting, size - 1)) if waiting and size > 1 else b'')
        except (serial.SerialException, OSError) as error:
            self.counters.io_errors += 1
            raise TransportError(self.port, f'read failed, device gone? ({error})') from error
        self.counters.bytes_read += len(data)
        return data

    def write(self, data: bytes) -> None:
        """Write all of ``data``; raise TransportError if the port is closed or the write fails."""
        handle = self._require_open()
        try:
            handle.write(data)
            handle.flush()
        except (serial.SerialException, OSError) as error:
            self.counters.io_errors += 1
            raise TransportError(self.port, f'write failed, device gone? ({error})') from error
        self.counters.bytes_written += len(data)

    def check_present(self) -> None:
        """Raise if the port's path vanished or now names another device (udev link, pty link)."""
        self._require_open()
        if self._opened_path is None:
            return
        if not os.path.exists(self.port) or os.path.realpath(self.port) != self._opened_path:
            self.counters.io_errors += 1
            raise TransportError(self.port, 'device path disappeared or was replaced (unplugged?)')

    def _require_open(self):
        handle = self._serial
        if handle is None:
            raise TransportError(self.port, 'not open')
        return handle

    def __enter__(self):
        self.open()
        return self

    def __exit__(self, *exc):
        self.close()
