"""
The buoy's hull-status board: a bespoke NMEA-style line protocol (specified in the README).

Board -> host:
  ``$HULL,<pressure Pa>,<temperature degC>,<humidity %>,<leak 0|1>*hh``  reading, streamed
  ``$HULA,RATE,<Hz>*hh``                                                 rate change accepted
  ``$HULE,<code>,<reason>*hh``                                           error (ascii_line.ERROR_*)
Host -> board:
  ``$HULC,RATE,<Hz>*hh``   streaming rate, 0 (off) .. MAX_RATE_HZ
  ``$HULC,QRY*hh``         send one reading now
"""
from dataclasses import dataclass

from .ascii_line import (DeviceError, encode_sentence, expect_fields, Number, NumberFields,
                         SentenceParser)
from .stream_parser import ProtocolError, UnknownMessage

MAX_RATE_HZ = 10.0
ERROR_HEADER = 'HULE'

# Field formats and ranges (the board's specification, src/buoy_drivers/README.md).
PRESSURE = Number('pressure', 'Pa', 30000, 110000)
TEMPERATURE = Number('temperature', 'degC', -40.0, 85.0, decimals=2)
HUMIDITY = Number('humidity', '%', 0.0, 100.0, decimals=1)
RATE = Number('rate', 'Hz', 0.0, MAX_RATE_HZ, decimals=(0, 3))
_READING = NumberFields((PRESSURE, TEMPERATURE, HUMIDITY))


@dataclass(frozen=True)
class HullReading:
    """One reading of the board (``$HULL``)."""

    internal_pressure: float   # Pa, absolute
    temperature: float         # degrees Celsius
    relative_humidity: float   # 0..1
    leak: bool

    def to_fields(self) -> tuple:
        """Sentence fields, as the board writes them."""
        return ('HULL', PRESSURE.write(self.internal_pressure),
                TEMPERATURE.write(self.temperature),
                HUMIDITY.write(self.relative_humidity * 100.0), '1' if self.leak else '0')


@dataclass(frozen=True)
class SetRate:
    """Host command: stream readings at ``rate_hz`` (0 = off)."""

    rate_hz: float

    def to_fields(self) -> tuple:
        """Sentence fields."""
        return ('HULC', 'RATE', RATE.write(self.rate_hz))


@dataclass(frozen=True)
class Query:
    """Host command: send one reading now."""

    def to_fields(self) -> tuple:
        """Sentence fields."""
        return ('HULC', 'QRY')


@dataclass(frozen=True)
class RateAck:
    """Board reply: the streaming rate now in force."""

    rate_hz: float

    def to_fields(self) -> tuple:
        """Sentence fields."""
        return ('HULA', 'RATE', RATE.write(self.rate_hz))


def encode(message) -> bytes:
    """Bytes of a hull-board message."""
    if isinstance(message, DeviceError):
        return encode_sentence(message.to_fields(ERROR_HEADER))
    return encode_sentence(message.to_fields())


def decode_fields(fields):
    """Message of a checked sentence (either direction); ProtocolError / RangeError if invalid."""
    header = fields[0]
    if header == 'HULL':
        expect_fields(fields, 5)
        pressure, temperature, humidity = _READING.parse(fields[1:4])
        if fields[4] not in ('0', '1'):
            raise ProtocolError(f'leak flag must be 0 or 1, got {fields[4]!r}')
        return HullReading(pressure, temperature, humidity / 100.0, fields[4] == '1')
    if header == ERROR_HEADER:
        return DeviceError.from_fields(fields)
    if header in ('HULC', 'HULA') and len(fields) >= 2:
        word = fields[1]
        if word == 'RATE':
            expect_fields(fields, 3)
            rate = RATE.parse(fields[2])
            return SetRate(rate) if header == 'HULC' else RateAck(rate)
        if word == 'QRY' and header == 'HULC':
            expect_fields(fields, 2)
            return Query()
        raise UnknownMessage(f'unknown hull command {word!r}')
    raise UnknownMessage(f'unknown hull sentence {header!r}')


class HullParser(SentenceParser):
    """Stream parser for both directions (the sentence ids differ)."""

    def __init__(self):
        super().__init__(decode_fields)
