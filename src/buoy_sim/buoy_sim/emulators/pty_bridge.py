"""
Expose an emulator on a pseudo-terminal at a stable path, with unplug and replug.

A background thread reads what the host writes to the pty, feeds it to the emulator,
writes the answers back, and calls ``poll()`` when the emulator's next streamed frame
is due or a fault's duration ends, on the bridge's clock: the monotonic clock, or a
simulation clock running ``speed`` times faster than the wall clock (the bridge divides its
waits by ``speed``). It sleeps in one wait until then, or until the host writes or a call
(unplug, replug, inject, stop) wakes it. ``unplug()``
closes the pty and removes the symlink, so an open
port errors like a pulled USB adapter; ``replug()`` creates a new pty behind the same
symlink. An emulator whose ``unplug`` fault is active is unplugged the same way until
the fault ends. Bytes the host does not read are dropped once the pty buffer is full.
"""
import os
import select
import threading
import time
import tty

IDLE_WAIT = 1.0         # s, longest sleep when nothing is due
READ_SIZE = 4096


class PtyBridge:
    """Run one emulator behind ``link_path`` (a symlink to the pty's slave device)."""

    def __init__(self, emulator, link_path: str, clock=time.monotonic, speed: float = 1.0):
        if not speed > 0:
            raise ValueError(
                f'speed must be positive (clock seconds per wall second), got {speed!r}'
            )
        self.emulator = emulator
        self.link_path = os.path.abspath(link_path)
        self.clock = clock
        self.speed = speed
        self._lock = threading.RLock()
        self._master = self._slave = None
        self._wake_read, self._wake_write = os.pipe()
        self._stopping = threading.Event()
        self._thread = None
        self._unplugged_by_call = False

    # -- public API (thread-safe) ----------------------------------------------------------
    def start(self) -> 'PtyBridge':
        """Open the pty, link it and start the thread; returns self."""
        if not os.path.isdir(os.path.dirname(self.link_path)):
            raise FileNotFoundError(
                f'directory of the device link does not exist: {self.link_path}'
            )
        with self._lock:
            self._open()
        self._thread = threading.Thread(
            target=self._run, name=f'pty-{os.path.basename(self.link_path)}', daemon=True
        )
        self._thread.start()
        return self

    def stop(self) -> None:
        """Stop the thread, close the pty and remove the link."""
        self._stopping.set()
        self._wake()
        if self._thread is not None:
            self._thread.join(timeout=2.0)
        with self._lock:
            self._close()
        os.close(self._wake_read)
        os.close(self._wake_write)

    def unplug(self) -> None:
        """Unplug the device: the pty closes and the symlink is removed."""
        with self._lock:
            self._unplugged_by_call = True
            self._close()
        self._wake()

    def replug(self) -> None:
        """Plug the device back in, on a new pty behind the same symlink."""
        with self._lock:
            self._unplugged_by_call = False
            if self._master is None and not self.emulator.unplugged:
                self._open()
        self._wake()

    def inject(self, fault: str, duration: float = 0.0, value: float = 0.0) -> None:
        """Inject a fault into the emulator (see emulators.faults)."""
        with self._lock:
            self.emulator.inject(fault, duration, value, now=self.clock())
        self._wake()

    def call(self, function):
        """Return ``function(emulator)``, run while the pty thread keeps off the emulator."""
        with self._lock:
            return function(self.emulator)

    @property
    def plugged(self) -> bool:
        """Whether the pty is open (the device is plugged in)."""
        with self._lock:
            return self._master is not None

    @property
    def device_path(self) -> str:
        """Return the pty slave the symlink points to now ('' while unplugged)."""
        with self._lock:
            return os.ttyname(self._slave) if self._slave is not None else ''

    def __enter__(self):
        return self.start()

    def __exit__(self, *exc):
        self.stop()

    # -- internals -------------------------------------------------------------------------
    def _wake(self) -> None:
        try:
            os.write(self._wake_write, b'x')
        except OSError:
            pass

    def _open(self) -> None:
        master, slave = os.openpty()
        tty.setraw(slave)
        os.set_blocking(master, False)
        self._master, self._slave = master, slave
        temporary = f'{self.link_path}.{os.getpid()}.tmp'
        if os.path.lexists(temporary):
            os.unlink(temporary)
        os.symlink(os.ttyname(slave), temporary)
        os.replace(temporary, self.link_path)

    def _close(self) -> None:
        if self._master is None:
            return
        if os.path.islink(self.link_path):
            os.unlink(self.link_path)
        os.close(self._master)
        os.close(self._slave)
        self._master = self._slave = None

    def _write(self, data: bytes) -> None:
        if data and self._master is not None:
            try:
                os.write(self._master, data)
            except (BlockingIOError, OSError):
                pass                                    # nobody reads: the bytes are lost

    def _follow_unplug_fault(self) -> None:
        if self.emulator.unplugged and self._master is not None:
            self._close()
        elif not self.emulator.unplugged and self._master is None and not self._unplugged_by_call:
            self._open()

    def _timeout(self) -> float:
        frame = self.emulator.next_due() if self._master is not None else None
        due = [t for t in (frame, self.emulator.faults.next_end()) if t is not None]
        if not due:
            return IDLE_WAIT
        return min(IDLE_WAIT, max(0.0, (min(due) - self.clock()) / self.speed))

    def _run(self) -> None:
        while not self._stopping.is_set():
            with self._lock:
                if self._master is None:
                    self.emulator.poll(self.clock())    # keeps time (and fault expiry) moving
                self._follow_unplug_fault()
                master = self._master
                timeout = self._timeout()
            watched = [self._wake_read] + ([master] if master is not None else [])
            readable, _, _ = select.select(watched, [], [], timeout)
            if self._wake_read in readable:
                os.read(self._wake_read, READ_SIZE)
            with self._lock:
                if self._master is None or self._master != master:
                    continue
                if master in readable:
                    try:
                        data = os.read(master, READ_SIZE)
                    except (BlockingIOError, OSError):
                        data = b''
                    if data:
                        self._write(self.emulator.feed(data, self.clock()))
                self._write(self.emulator.poll(self.clock()))
