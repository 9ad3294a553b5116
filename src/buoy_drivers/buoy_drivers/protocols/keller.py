"""
Keller Series 30 (e.g. PAA-33X) RS485 bus protocol, "KELLER bus" functions (subset).

From KELLER "Communication protocol Series 30 and Series 40" (Class.Group 5.20/5.21).
A frame is ``DevAddr, Function, data..., CRC16_H, CRC16_L``: the CRC-16 (reflected
polynomial 0xA001, initial 0xFFFF, as Modbus) covers every byte before it and, unlike
Modbus, is sent high byte first. There is no start delimiter: the parser frames by the
length each function code implies and resynchronises by sliding one byte on a bad CRC.

Implemented functions: 48 initialise and release, 69 read serial number, 73 read a
channel as IEEE 754 float, and exception replies (function | 0x80, code).
Channel values are in the transmitter's units (bar for pressure, degrees Celsius for
temperature); ``PASCAL_PER_BAR`` converts. An F73 reply does not say which channel it
answers, so a host parser is given the range of the one channel its host reads
(:class:`ReadingRange`, e.g. ``P1_PAA_33X_30_BAR``): a value outside it, or not finite, is
counted as ERROR_RANGE and not returned.
"""
from dataclasses import dataclass
import math
import struct
import sys

from .checksums import crc16_modbus
from .stream_parser import BufferedParser, ERROR_CHECKSUM, ERROR_RANGE

FUNC_INITIALISE = 48
FUNC_READ_SERIAL_NUMBER = 69
FUNC_READ_CHANNEL_FLOAT = 73
EXCEPTION_FLAG = 0x80

TRANSPARENT_ADDRESS = 250     # every device answers it (stand-alone use only)
MAX_DEVICE_ADDRESS = 249

CHANNEL_CH0 = 0
CHANNEL_P1 = 1
CHANNEL_P2 = 2
CHANNEL_T = 3
CHANNEL_TOB1 = 4
CHANNEL_TOB2 = 5
MAX_CHANNEL = 5

EXC_NOT_IMPLEMENTED = 1
EXC_BAD_PARAMETER = 2
EXC_BAD_DATA = 3
EXC_NOT_INITIALISED = 32

PASCAL_PER_BAR = 1e5

ROLE_HOST = 'host'
ROLE_DEVICE = 'device'


@dataclass(frozen=True)
class ReadingRange:
    """The values one channel of a transmitter can report (its data sheet's range)."""

    channel: int
    low: float             # bar or degrees Celsius
    high: float
    unit: str


# The modelled transmitter: PAA-33X, 30 bar absolute (0..30 bar on P1).
P1_PAA_33X_30_BAR = ReadingRange(CHANNEL_P1, 0.0, 30.0, 'bar')


def channel_error_bit(channel: int) -> int:
    """STAT bit that flags a measuring error on a channel (CH0 = bit 0 ... TOB2 = bit 5)."""
    return 1 << channel


@dataclass(frozen=True)
class InitialiseRequest:
    """Function 48: initialise the transmitter at ``address``."""

    address: int


@dataclass(frozen=True)
class InitialiseResponse:
    """Answer to function 48: device class, firmware and status."""

    address: int
    device_class: int      # 5 = Series 30
    group: int             # 20 = from 2002 on
    year: int              # firmware version
    week: int
    buffer_length: int
    status: int            # 0 = first addressed since power-on, 1 = already initialised


@dataclass(frozen=True)
class SerialNumberRequest:
    """Function 69: read the serial number."""

    address: int


@dataclass(frozen=True)
class SerialNumberResponse:
    """Answer to function 69."""

    address: int
    serial_number: int


@dataclass(frozen=True)
class ReadChannelRequest:
    """Function 73: read one channel as a float."""

    address: int
    channel: int


@dataclass(frozen=True)
class ReadChannelResponse:
    """Answer to function 73: the value (bar or degC) and the STAT byte."""

    address: int
    value: float           # bar or degrees Celsius, as float32
    status: int            # STAT byte

    def channel_error(self, channel: int) -> bool:
        """Whether STAT flags a measuring error on ``channel``."""
        return bool(self.status & channel_error_bit(channel))


@dataclass(frozen=True)
class ExceptionResponse:
    """Exception reply: ``function`` failed with exception ``code``."""

    address: int
    function: int
    code: int


@dataclass(frozen=True)
class UnknownRequest:
    """A CRC-valid request with a function this codec does not implement."""

    address: int
    function: int
    data: bytes


def _payload(message) -> bytes:
    if isinstance(message, InitialiseRequest):
        return bytes((message.address, FUNC_INITIALISE))
    if isinstance(message, SerialNumberRequest):
        return bytes((message.address, FUNC_READ_SERIAL_NUMBER))
    if isinstance(message, ReadChannelRequest):
        return bytes((message.address, FUNC_READ_CHANNEL_FLOAT, message.channel))
    if isinstance(message, InitialiseResponse):
        return bytes((message.address, FUNC_INITIALISE, message.device_class, message.group,
                      message.year, message.week, message.buffer_length, message.status))
    if isinstance(message, SerialNumberResponse):
        return (bytes((message.address, FUNC_READ_SERIAL_NUMBER))
                + struct.pack('>I', message.serial_number))
    if isinstance(message, ReadChannelResponse):
        return (bytes((message.address, FUNC_READ_CHANNEL_FLOAT))
                + struct.pack('>f', message.value) + bytes((message.status,)))
    if isinstance(message, ExceptionResponse):
        return bytes((message.address, message.function | EXCEPTION_FLAG, message.code))
    if isinstance(message, UnknownRequest):
        return bytes((message.address, message.function)) + message.data
    raise TypeError(f'not a Keller bus message: {message!r}')


def encode(message) -> bytes:
    """Bytes of a Keller bus message, CRC high byte first."""
    payload = _payload(message)
    return payload + struct.pack('>H', crc16_modbus(payload))


_REQUEST_LENGTHS = {FUNC_INITIALISE: 4, FUNC_READ_SERIAL_NUMBER: 4, FUNC_READ_CHANNEL_FLOAT: 5}
_RESPONSE_LENGTHS = {FUNC_INITIALISE: 10, FUNC_READ_SERIAL_NUMBER: 8, FUNC_READ_CHANNEL_FLOAT: 9}
_EXCEPTION_LENGTH = 5
_UNKNOWN_LENGTHS = range(4, 17)   # lengths tried, on what has arrived, for unimplemented functions


def _decode(frame: bytes, role: str):
    address, function = frame[0], frame[1]
    if role == ROLE_DEVICE:
        if function == FUNC_INITIALISE:
            return InitialiseRequest(address)
        if function == FUNC_READ_SERIAL_NUMBER:
            return SerialNumberRequest(address)
        if function == FUNC_READ_CHANNEL_FLOAT:
            return ReadChannelRequest(address, frame[2])
        return UnknownRequest(address, function, bytes(frame[2:-2]))
    if function & EXCEPTION_FLAG:
        return ExceptionResponse(address, function & ~EXCEPTION_FLAG, frame[2])
    if function == FUNC_INITIALISE:
        return InitialiseResponse(address, *frame[2:8])
    if function == FUNC_READ_SERIAL_NUMBER:
        return SerialNumberResponse(address, struct.unpack('>I', frame[2:6])[0])
    return ReadChannelResponse(address, struct.unpack('>f', frame[2:6])[0], frame[6])


def _crc_ok(frame) -> bool:
    return crc16_modbus(frame[:-2]) == (frame[-2] << 8 | frame[-1])


class KellerParser(BufferedParser):
    """
    Stream parser; role ROLE_HOST parses transmitter replies, ROLE_DEVICE host requests.

    ``reading_range`` (host role): the range F73 replies must fall in (the channel the host
    reads); without it only non-finite values are refused.
    """

    def __init__(self, role: str = ROLE_HOST, reading_range: ReadingRange = None):
        if role not in (ROLE_HOST, ROLE_DEVICE):
            raise ValueError(f'role must be {ROLE_HOST!r} or {ROLE_DEVICE!r}, not {role!r}')
        if reading_range is not None and role != ROLE_HOST:
            raise ValueError('a reading range applies to the host role only')
        super().__init__()
        self.role = role
        self.reading_range = reading_range
        self._low, self._high = (reading_range.low, reading_range.high) if reading_range \
            else (-sys.float_info.max, sys.float_info.max)     # finite values

    def _frame_length(self, function: int):
        """Return the frame length, 0 if the function is unknown, None if undecidable (device)."""
        if self.role == ROLE_DEVICE:
            return _REQUEST_LENGTHS.get(function)
        if function & EXCEPTION_FLAG:
            return _EXCEPTION_LENGTH if function & ~EXCEPTION_FLAG else 0
        return _RESPONSE_LENGTHS.get(function, 0)

    def _known_request_within(self, length: int) -> bool:
        """Tell whether a whole, CRC-valid known request starts inside buf[1:length]."""
        buf = self._buffer
        for start in range(1, length - 1):
            size = _REQUEST_LENGTHS.get(buf[start + 1])
            if size and start + size <= len(buf) and _crc_ok(buf[start:start + size]):
                return True
        return False

    def feed(self, data: bytes) -> list:
        """Parse ``data``; return the complete frames it ends."""
        buf = self._buffer
        buf += data
        out = []
        while len(buf) >= 2:
            length = self._frame_length(buf[1])
            if length == 0:
                self._discard(1)
                continue
            if length is None:                    # a request for a function we do not implement
                matched = next((n for n in _UNKNOWN_LENGTHS
                                if n <= len(buf) and _crc_ok(buf[:n])), None)
                if matched is None or self._known_request_within(matched):
                    # not whole, not a frame, or garbage whose CRC happens to match across a
                    # real request: resynchronise rather than swallow the request
                    self._discard(1)
                    continue
                length = matched
            if len(buf) < length:
                break
            frame = bytes(buf[:length])
            if not _crc_ok(frame):
                self.stats.count(ERROR_CHECKSUM, f'CRC mismatch on a {length}-byte frame of '
                                                 f'function {frame[1]}')
                self._discard(1)
                continue
            del buf[:length]
            message = _decode(frame, self.role)
            if type(message) is ReadChannelResponse \
                    and not self._low <= message.value <= self._high:   # NaN fails it too
                self._count_out_of_range(message.value)
                continue
            self.stats.frames += 1
            out.append(message)
        return out

    def _count_out_of_range(self, value: float) -> None:
        """Count an F73 value outside the reading range (or not finite) and say why."""
        limits = self.reading_range
        if not math.isfinite(value) or limits is None:
            self.stats.count(ERROR_RANGE, f'F73 value {value} is not a finite number')
            return
        self.stats.count(ERROR_RANGE, f'F73 value {value:g} {limits.unit} outside '
                                      f'{limits.low:g}..{limits.high:g} {limits.unit} '
                                      f'of channel {limits.channel}')
