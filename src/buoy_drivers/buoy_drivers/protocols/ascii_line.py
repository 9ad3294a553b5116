r"""
NMEA-style ASCII sentences: ``$FIELD,FIELD,...*hh<CR><LF>``.

Used by the VectorNav VN-100 and by the buoy's bespoke hull and ballast boards.
The checksum is the 8-bit XOR of the characters between ``$`` and ``*`` as exactly two
upper-case hex digits, or (VectorNav option) a CRC16-CCITT as exactly four. A line, from
``$`` to its ``\n``, holds at most ``MAX_SENTENCE_LENGTH`` bytes of printable ASCII.
"""
from dataclasses import dataclass
import re

from . import stream_parser
from .checksums import crc16_ccitt, xor8
from .stream_parser import BufferedParser, ProtocolError, RangeError

_CHECKSUM = stream_parser.ERROR_CHECKSUM
_FRAMING = stream_parser.ERROR_FRAMING

CHECKSUM_XOR8 = 'xor8'
CHECKSUM_CRC16 = 'crc16'
CHECKSUM_WILDCARD = 'wildcard'   # "XX" / "XXXX": the sender asks not to check (VectorNav)

MAX_SENTENCE_LENGTH = 256        # bytes from '$' to '\n' inclusive

_HEX_DIGITS = b'0123456789ABCDEF'
_XOR8_FIELDS = {b'%02X' % value: value for value in range(256)}


@dataclass(frozen=True)
class Sentence:
    """One checked sentence: fields[0] is the header (e.g. 'VNYMR')."""

    fields: tuple
    checksum: str = CHECKSUM_XOR8


def encode_sentence(fields, checksum: str = CHECKSUM_XOR8) -> bytes:
    r"""Frame fields as ``$a,b,c*hh\r\n``."""
    body = ','.join(fields).encode('ascii')
    if checksum == CHECKSUM_XOR8:
        tail = b'%02X' % xor8(body)
    elif checksum == CHECKSUM_CRC16:
        tail = b'%04X' % crc16_ccitt(body)
    elif checksum == CHECKSUM_WILDCARD:
        tail = b'XX'
    else:
        raise ValueError(f'unknown checksum kind {checksum!r}; use xor8, crc16 or wildcard')
    return b'$' + body + b'*' + tail + b'\r\n'


SIGN_NONE = ''         # digits only (VectorNav register numbers and error codes)
SIGN_MINUS = '-'       # an optional leading '-' (the bespoke boards, as printf '%f' writes)
SIGN_REQUIRED = '+-'   # always a '+' or a '-' (VectorNav measurements, printf '%+f')


class Number:
    """
    One numeric field: how the device writes it, and the range its specification allows.

    ``decimals`` is the count of digits after the point (0: an integer, no point), or
    ``(0, n)`` for up to n digits with trailing zeros dropped. ``int_digits`` is
    ``(fewest, most)`` for integer digits zero-padded to ``fewest`` (VectorNav; with
    ``free_padding`` any count in that span, leading zeros or not); None means digits
    without leading zeros. Values are in the field's wire ``unit``. What the pattern
    accepts is exactly what :meth:`write` writes (for fixed padding).
    """

    def __init__(self, name: str, unit: str, low: float, high: float, decimals=0,
                 sign: str = SIGN_MINUS, int_digits=None, free_padding: bool = False):
        if sign not in (SIGN_NONE, SIGN_MINUS, SIGN_REQUIRED):
            raise ValueError(f'sign must be one of {SIGN_NONE!r}, {SIGN_MINUS!r}, '
                             f'{SIGN_REQUIRED!r}, not {sign!r}')
        self.name, self.unit, self.low, self.high = name, unit, low, high
        self.decimals, self.sign, self.int_digits = decimals, sign, int_digits
        sign_pattern, sign_text = {SIGN_NONE: ('', 'no sign'), SIGN_MINUS: ('-?', 'an optional -'),
                                   SIGN_REQUIRED: ('[+-]', 'a + or - sign')}[sign]
        if int_digits is None:
            int_pattern, int_text = '(?:0|[1-9][0-9]*)', 'digits without leading zeros'
        elif free_padding:
            int_pattern, int_text = '[0-9]{%d,%d}' % int_digits, '%d to %d digits' % int_digits
        else:
            fewest, most = int_digits
            wider = ''.join('|[1-9][0-9]{%d}' % (count - 1)
                            for count in range(fewest + 1, most + 1))
            int_pattern = '(?:[0-9]{%d}%s)' % (fewest, wider)
            int_text = f'{fewest} zero-padded digit' + ('s' if fewest > 1 else '') \
                + (f' (up to {most})' if most > fewest else '')
        if isinstance(decimals, tuple):
            point_pattern = r'(?:\.[0-9]{0,%d}[1-9])?' % (decimals[1] - 1)
            point_text = f', then up to {decimals[1]} decimals without trailing zeros'
        elif decimals:
            point_pattern = r'\.[0-9]{%d}' % decimals
            point_text = f', a point and exactly {decimals} decimals'
        else:
            point_pattern, point_text = '', ' (an integer)'
        if decimals == 0 and int_digits is None and sign == SIGN_MINUS:
            sign_pattern, int_pattern = '', '(?:0|-?[1-9][0-9]*)'     # no '-0'
        self.pattern = sign_pattern + int_pattern + point_pattern
        self._match = re.compile(self.pattern).fullmatch
        self.written_as = f'{sign_text}, {int_text}{point_text}'
        self._is_integer = decimals == 0

    def parse(self, text: str):
        """Return the value (int for an integer field); ProtocolError / RangeError naming it."""
        if self._match(text) is None:
            raise ProtocolError(f'{self.name} {text!r} is not written as {self.written_as}')
        value = int(text) if self._is_integer else float(text)
        if not self.low <= value <= self.high:
            unit = ' ' + self.unit if self.unit else ''
            raise RangeError(f'{self.name} {text}{unit} outside {self.low:g}..{self.high:g}{unit}')
        return value

    def write(self, value: float) -> str:
        """Write the field as the device does (no range check: that is the reader's)."""
        if isinstance(self.decimals, tuple):
            return ('%.*f' % (self.decimals[1], value)).rstrip('0').rstrip('.')
        if self.int_digits is None:
            return '%d' % round(value) if self._is_integer else '%.*f' % (self.decimals, value)
        plus = self.sign == SIGN_REQUIRED
        width = plus + self.int_digits[0] + (1 + self.decimals if self.decimals else 0)
        return ('%+0*.*f' if plus else '%0*.*f') % (width, self.decimals, value)


class NumberFields:
    """Consecutive Number fields read together: one pattern match, then the ranges."""

    def __init__(self, fields):
        self.fields = tuple(fields)
        self._match = re.compile(','.join(field.pattern for field in self.fields)).fullmatch
        self._lows = tuple(field.low for field in self.fields)
        self._highs = tuple(field.high for field in self.fields)

    def parse(self, texts) -> list:
        """Return the values (floats) of ``texts``; the first bad field's error as Number.parse."""
        if self._match(','.join(texts)) is not None:     # also rules out a wrong count
            values = [float(text) for text in texts]
            for low, value, high in zip(self._lows, values, self._highs):
                if not low <= value <= high:
                    break
            else:
                return values
        if len(texts) != len(self.fields):
            raise ProtocolError(f'{len(self.fields)} values needed, got {len(texts)}')
        return [float(field.parse(text)) for field, text in zip(self.fields, texts)]


class LineFramer(BufferedParser):
    """
    Cut a byte stream into checked sentences, resynchronising on ``$``.

    ``checksums`` are the kinds a sentence may carry (CHECKSUM_XOR8, CHECKSUM_CRC16);
    ``accept_wildcard`` also lets through ``XX`` (and ``XXXX`` with CRC16). Lines longer
    than ``max_length`` bytes, with a byte outside printable ASCII, or without a checksum
    are framing errors; a checksum field not written exactly as specified, or not
    matching, is a checksum error.
    """

    def __init__(self, checksums=(CHECKSUM_XOR8,), accept_wildcard: bool = False,
                 max_length: int = MAX_SENTENCE_LENGTH):
        super().__init__()
        unknown = set(checksums) - {CHECKSUM_XOR8, CHECKSUM_CRC16}
        if unknown or not checksums:
            raise ValueError(f'checksums must be among {CHECKSUM_XOR8!r}, {CHECKSUM_CRC16!r}, '
                             f'got {tuple(checksums)!r}')
        self.crc16 = CHECKSUM_CRC16 in checksums
        self.xor8 = CHECKSUM_XOR8 in checksums
        self.accept_wildcard = accept_wildcard
        self.max_length = max_length

    def feed(self, data: bytes) -> list:
        """Append data; return the complete, valid sentences it finished."""
        buf = self._buffer
        buf += data
        stats = self.stats
        out = []
        while buf:
            start = buf.find(b'$')
            if start < 0:
                self._discard(len(buf))
                break
            if start:
                self._discard(start)
            end = buf.find(b'\n')
            restart = buf.find(b'$', 1, end if end >= 0 else len(buf))
            if restart > 0:          # a new sentence began before this one ended: truncated
                stats.count(_FRAMING, 'truncated sentence: a new $ came before the line end')
                self._discard(restart)
                continue
            if end < 0:
                if len(buf) >= self.max_length:
                    stats.count(_FRAMING, f'line longer than {self.max_length} bytes')
                    self._discard(len(buf))
                break
            if end >= self.max_length:
                stats.count(_FRAMING, f'line of {end + 1} bytes, longer than {self.max_length}')
                self._discard(end + 1)
                continue
            line = bytes(buf[1:end])
            del buf[:end + 1]
            if line.endswith(b'\r'):
                line = line[:-1]
            star = line.find(b'*')
            if star < 0:
                stats.count(_FRAMING, 'sentence without a * checksum field')
                continue
            body, tail = line[:star], line[star + 1:]
            if self.xor8 and _XOR8_FIELDS.get(tail) == xor8(body):    # the common case
                kind = CHECKSUM_XOR8
            else:
                kind = self._check(body, tail)
                if kind is None:
                    continue
            try:
                text = body.decode('ascii')
            except UnicodeDecodeError:
                text = '\n'                                          # not printable either
            if not text.isprintable():
                stats.count(_FRAMING, 'sentence with a byte outside printable ASCII')
                continue
            out.append(Sentence(tuple(text.split(',')), kind))
        return out

    def _check(self, body: bytes, tail: bytes):
        """Return the checksum kind if tail is body's checksum field; else count why not."""
        if len(tail) == 2:
            value = _XOR8_FIELDS.get(tail)
            if value is not None and self.xor8:
                if value == xor8(body):
                    return CHECKSUM_XOR8
                return self._mismatch(tail, b'%02X' % xor8(body))
            if tail == b'XX' and self.accept_wildcard:
                return CHECKSUM_WILDCARD
        elif len(tail) == 4 and self.crc16:
            if not tail.strip(_HEX_DIGITS):
                expected = crc16_ccitt(body)
                if int(tail, 16) == expected:
                    return CHECKSUM_CRC16
                return self._mismatch(tail, b'%04X' % expected)
            if tail == b'XXXX' and self.accept_wildcard:
                return CHECKSUM_WILDCARD
        allowed = ' or '.join(text for flag, text in ((self.xor8, '2'), (self.crc16, '4')) if flag)
        self.stats.count(_CHECKSUM,
                         f'checksum field {tail!r} is not {allowed} upper-case hex digits')
        return None

    def _mismatch(self, tail: bytes, expected: bytes) -> None:
        self.stats.count(_CHECKSUM, f'checksum {tail.decode()} does not match the line '
                                    f'({expected.decode()})')
        return None


# Shared by the bespoke (hull, ballast) protocols: error replies ``$xxxE,<code>,<reason>*hh``.
ERROR_CHECKSUM = 1       # the command's checksum did not match
ERROR_UNKNOWN = 2        # unknown command word
ERROR_SYNTAX = 3         # wrong number of fields or a field not written as specified
ERROR_RANGE = 4          # a value outside the device's limits
ERROR_FAULT = 5          # refused because a fault is latched (clear it first)

ERROR_CODE = Number('error code', '', ERROR_CHECKSUM, ERROR_FAULT)


@dataclass(frozen=True)
class DeviceError:
    """An error reply of a bespoke board: one of the ERROR_* codes and a free-text reason."""

    code: int
    reason: str

    def to_fields(self, header: str) -> tuple:
        """Sentence fields under ``header`` (the reason's ',', '*', '$' replaced)."""
        reason = self.reason.replace(',', ';').replace('*', ' ').replace('$', ' ')
        return (header, str(self.code), reason)

    @classmethod
    def from_fields(cls, fields) -> 'DeviceError':
        """Decode ``header,code,reason``; ProtocolError if malformed."""
        if len(fields) != 3:
            raise ProtocolError(f'{fields[0]} needs 2 fields (code, reason), '
                                f'got {len(fields) - 1}')
        return cls(ERROR_CODE.parse(fields[1]), fields[2])


def expect_fields(fields, count: int) -> None:
    """Raise ProtocolError unless the sentence has ``count`` fields (header included)."""
    if len(fields) != count:
        raise ProtocolError(f'{",".join(fields[:2])} needs {count - 1} fields, '
                            f'got {len(fields) - 1}')


class SentenceParser:
    """
    Stream parser: sentences decoded by ``decode(fields)``; bad ones counted, never raised.

    A decoder's RangeError counts as ERROR_RANGE, any other ProtocolError as ERROR_FORMAT;
    ``stats.last_error`` keeps the reason.
    """

    def __init__(self, decode, checksums=(CHECKSUM_XOR8,), accept_wildcard: bool = False):
        self._decode = decode
        self.framer = LineFramer(checksums, accept_wildcard)
        self.stats = self.framer.stats

    def reset(self) -> None:
        """Forget a partial sentence."""
        self.framer.reset()

    def feed(self, data: bytes) -> list:
        """Append data; return the messages of the valid sentences it finished."""
        out = []
        for sentence in self.framer.feed(data):
            try:
                out.append(self._decode(sentence.fields))
            except ProtocolError as error:
                self.stats.count_decode_error(error)
                continue
            self.stats.frames += 1
        return out
