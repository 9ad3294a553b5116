"""
What every stream parser shares: the errors a decoder raises, the counters and the byte buffer.

A parser never raises on bad input: it counts it in :class:`ParserStats` under one of
the kinds below (the names the drivers' /diagnostics use, ``errors_<kind>``) and keeps
the reason of the last one in ``ParserStats.last_error``.
"""
from dataclasses import dataclass

ERROR_GARBAGE = 'garbage_bytes'   # bytes dropped while resynchronising
ERROR_CHECKSUM = 'checksum'       # delimited frames whose checksum/CRC field is wrong
ERROR_FRAMING = 'framing'         # truncated, overlong or undecodable frames
ERROR_FORMAT = 'format'           # checked frames not written as the protocol specifies
ERROR_RANGE = 'range'             # checked frames with a value outside the device's range


class ProtocolError(ValueError):
    """A frame that is well delimited and checksummed but not written as the protocol says."""


class UnknownMessage(ProtocolError):
    """A valid frame whose header or command word the codec does not know."""


class RangeError(ProtocolError):
    """A well-written value outside the range the device's specification allows."""


@dataclass
class ParserStats:
    """What a parser has seen since it was created."""

    frames: int = 0            # valid frames decoded
    checksum_errors: int = 0   # ERROR_CHECKSUM
    framing_errors: int = 0    # ERROR_FRAMING
    format_errors: int = 0     # ERROR_FORMAT
    range_errors: int = 0      # ERROR_RANGE
    bytes_discarded: int = 0   # ERROR_GARBAGE: bytes dropped while resynchronising
    last_error: str = ''       # why the last frame was dropped ('' if none was)

    def error_counts(self) -> dict:
        """Errors so far by kind (the ERROR_* names); garbage counted in bytes."""
        return {ERROR_GARBAGE: self.bytes_discarded, ERROR_CHECKSUM: self.checksum_errors,
                ERROR_FRAMING: self.framing_errors, ERROR_FORMAT: self.format_errors,
                ERROR_RANGE: self.range_errors}

    def count(self, kind: str, reason: str) -> None:
        """Count one dropped frame of ``kind`` (not ERROR_GARBAGE) and remember why."""
        if kind == ERROR_CHECKSUM:
            self.checksum_errors += 1
        elif kind == ERROR_FRAMING:
            self.framing_errors += 1
        elif kind == ERROR_FORMAT:
            self.format_errors += 1
        elif kind == ERROR_RANGE:
            self.range_errors += 1
        else:
            raise ValueError(f'unknown error kind {kind!r}')
        self.last_error = reason

    def count_decode_error(self, error: ProtocolError) -> None:
        """Count a frame its decoder rejected: ERROR_RANGE for a RangeError, else ERROR_FORMAT."""
        self.count(ERROR_RANGE if isinstance(error, RangeError) else ERROR_FORMAT, str(error))


class BufferedParser:
    """The bytes a stream parser has not framed yet, and its counters."""

    def __init__(self):
        self.stats = ParserStats()
        self._buffer = bytearray()

    def reset(self) -> None:
        """Forget a partial frame (after a reply timeout or a reconnect)."""
        self.stats.bytes_discarded += len(self._buffer)
        self._buffer.clear()

    def _discard(self, count: int) -> None:
        self.stats.bytes_discarded += count
        del self._buffer[:count]
