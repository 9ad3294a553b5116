"""Common behaviour of the emulators: time, streaming, fault injection on the bytes they send."""
import math
import random

from .faults import (DEFAULT_GARBAGE_BYTES, FAULT_CORRUPT_CHECKSUM, FAULT_GARBAGE, FAULT_SILENCE,
                     FAULT_TRUNCATE, FAULT_UNPLUG, FaultState, LINE_FAULTS)

MAX_LATE_FRAMES = 10              # streamed frames one late poll still sends


class DeviceEmulator:
    """
    Base class; a subclass implements _answer(data) and may implement _stream / _update.

    A streaming device gives its rate in :meth:`stream_rate` and streams the frames
    :meth:`_frames_due` counts: a device keeps its rate in simulation time, so a poll that
    comes late (its host thread starved of CPU) sends the frames that fell due meanwhile,
    up to MAX_LATE_FRAMES; a longer gap drops the rest, as a full output buffer would.
    """

    device = ''                       # InjectFault DEVICE_* name
    device_faults = frozenset()       # faults beyond the line faults

    def __init__(self, seed: int = 0):
        self.rng = random.Random(seed)
        self.faults = FaultState(self.device, LINE_FAULTS | self.device_faults)
        self.now = 0.0
        self._next_frame = None

    # -- driven from outside -------------------------------------------------------------
    def feed(self, data: bytes, now: float = None) -> bytes:
        """Bytes received from the host; returns the device's answer."""
        self._advance(now)
        return self._send(self._answer(bytes(data)))

    def poll(self, now: float) -> bytes:
        """Bytes the device streams by time now."""
        self._advance(now)
        return self._send(self._stream())

    def stream_rate(self) -> float:
        """Return the frames per second the device streams now (0: it does not stream)."""
        return 0.0

    def next_due(self):
        """Time of the next streamed frame (s), or None while the device does not stream."""
        if self.stream_rate() <= 0.0:
            return None
        if self._next_frame is None:
            self._next_frame = self.now
        return self._next_frame

    def inject(
        self, fault: str, duration: float = 0.0, value: float = 0.0, now: float = None
    ) -> None:
        """Inject a fault (see faults.py) for duration seconds (0 = until 'clear')."""
        self._advance(now)
        self.faults.inject(fault, duration, value, self.now)
        self._on_fault_change()

    @property
    def unplugged(self) -> bool:
        """Whether the ``unplug`` fault is active."""
        return self.faults.active(FAULT_UNPLUG)

    # -- for subclasses --------------------------------------------------------------------
    def _answer(self, data: bytes) -> list:
        raise NotImplementedError

    def _stream(self) -> list:
        return []

    def _frames_due(self) -> int:
        """Count the streamed frames due by now (at most MAX_LATE_FRAMES); schedule the next."""
        due = self.next_due()
        if due is None or due > self.now:
            return 0
        period = 1.0 / self.stream_rate()
        late = math.floor((self.now - due) / period)
        self._next_frame = due + (late + 1) * period
        return min(late + 1, MAX_LATE_FRAMES)

    def _restart_stream(self) -> None:
        """Stream the next frame at once (the rate or the output changed)."""
        self._next_frame = None

    def _update(self, now: float) -> None:
        """Advance internal dynamics to now."""

    def _on_fault_change(self) -> None:
        """React to a fault starting or ending."""

    # -- internals -------------------------------------------------------------------------
    def _advance(self, now) -> None:
        if now is not None and now > self.now:
            self.now = now
        before = self.faults.names
        self.faults.expire(self.now)
        self._update(self.now)
        if self.faults.names != before:
            self._on_fault_change()

    def _send(self, frames: list) -> bytes:
        if not frames or self.faults.active(FAULT_SILENCE) or self.faults.active(FAULT_UNPLUG):
            return b''
        out = bytearray()
        for frame in frames:
            if self.faults.active(FAULT_CORRUPT_CHECKSUM):
                frame = _corrupt(frame)
            if self.faults.active(FAULT_TRUNCATE):
                keep = int(self.faults.value(FAULT_TRUNCATE, len(frame) // 2))
                frame = frame[:max(1, min(keep, len(frame) - 1))]
            if self.faults.active(FAULT_GARBAGE):
                count = int(self.faults.value(FAULT_GARBAGE, DEFAULT_GARBAGE_BYTES))
                out += bytes(self.rng.getrandbits(8) for _ in range(count))
            out += frame
        return bytes(out)


def _corrupt(frame: bytes) -> bytes:
    """Change the checksum of a frame: the last hex digit of an ASCII line, else the last byte."""
    if frame.endswith(b'\r\n') and len(frame) > 3:
        digit = frame[-3]
        return frame[:-3] + (b'1' if digit == ord('0') else b'0') + b'\r\n'
    return frame[:-1] + bytes((frame[-1] ^ 0xFF,))
