"""
The buoy's ballast-pump controller: a bespoke NMEA-style line protocol (see the README).

Volumes on the wire are millilitres of sea water relative to neutral trim (positive =
heavier), flows mL/s; the dataclasses are SI (m^3, m^3/s).

Controller -> host:
  ``$BLST,<volume mL>,<target mL>,<flow mL/s>,<flags hex>*hh``  state, streamed
  ``$BLSA,SET,<target mL>*hh`` / ``$BLSA,STOP,<target mL>*hh``  command accepted
  ``$BLSA,LIM,<min mL>,<max mL>,<max flow mL/s>*hh``           limits
  ``$BLSA,RATE,<Hz>*hh`` / ``$BLSA,CLR*hh``                     accepted
  ``$BLSE,<code>,<reason>*hh``                                  error (ascii_line.ERROR_*)
Host -> controller:
  ``$BLSC,SET,<target mL>*hh``  drive to a volume (refused with ERROR_RANGE beyond the tank)
  ``$BLSC,STOP*hh``             hold the present volume
  ``$BLSC,QRY*hh``              send one state line now
  ``$BLSC,LIM*hh``              send the limits
  ``$BLSC,RATE,<Hz>*hh``        streaming rate, 0 (off) .. MAX_RATE_HZ
  ``$BLSC,CLR*hh``              clear a latched stall / overcurrent fault
"""
from dataclasses import dataclass

from .ascii_line import (DeviceError, encode_sentence, expect_fields, Number, NumberFields,
                         SentenceParser)
from .stream_parser import ProtocolError, RangeError, UnknownMessage

M3_PER_ML = 1e-6
MAX_RATE_HZ = 20.0
ERROR_HEADER = 'BLSE'

FLAG_MOVING = 0x01
FLAG_AT_MIN = 0x02
FLAG_AT_MAX = 0x04
FLAG_STALL = 0x08
FLAG_OVERCURRENT = 0x10
FLAG_SENSOR = 0x20
FLAG_MASK = 0x3F

# The fault codes of ballast/state: BallastState.FAULT_* (buoy_msgs), here for the pure code
# (the campaign engine); a test checks they equal the message's constants.
FAULT_NONE = 0
FAULT_STALL = 1
FAULT_OVERCURRENT = 2
FAULT_SENSOR = 3


def fault_of(flags: int) -> int:
    """FAULT_* (BallastState's) of the controller's flags, the most severe first."""
    if flags & FLAG_OVERCURRENT:
        return FAULT_OVERCURRENT
    if flags & FLAG_STALL:
        return FAULT_STALL
    if flags & FLAG_SENSOR:
        return FAULT_SENSOR
    return FAULT_NONE


# Field formats and ranges (the controller's specification, src/buoy_drivers/README.md).
MAX_VOLUME_ML = 10000.0
MAX_FLOW_ML_S = 1000.0
VOLUME = Number('volume', 'mL', -MAX_VOLUME_ML, MAX_VOLUME_ML, decimals=1)
TARGET = Number('target', 'mL', -MAX_VOLUME_ML, MAX_VOLUME_ML, decimals=1)
MIN_VOLUME = Number('min volume', 'mL', -MAX_VOLUME_ML, MAX_VOLUME_ML, decimals=1)
MAX_VOLUME = Number('max volume', 'mL', -MAX_VOLUME_ML, MAX_VOLUME_ML, decimals=1)
FLOW = Number('flow', 'mL/s', -MAX_FLOW_ML_S, MAX_FLOW_ML_S, decimals=2)
MAX_FLOW = Number('max flow', 'mL/s', 0.0, MAX_FLOW_ML_S, decimals=2)
RATE = Number('rate', 'Hz', 0.0, MAX_RATE_HZ, decimals=(0, 3))
_STATE = NumberFields((VOLUME, TARGET, FLOW))
_FLAGS_FIELDS = {'%02X' % value: value for value in range(256)}


def _ml(field: Number, volume: float) -> str:
    return field.write(volume / M3_PER_ML)


def _volume(field: Number, text: str) -> float:
    return field.parse(text) * M3_PER_ML


def _flags(text: str) -> int:
    flags = _FLAGS_FIELDS.get(text)
    if flags is None:
        raise ProtocolError(f'flags {text!r} are not 2 upper-case hex digits')
    if flags & ~FLAG_MASK:
        raise RangeError(f'flags {text} set bits outside the defined {FLAG_MASK:02X}')
    return flags


@dataclass(frozen=True)
class BallastReading:
    """Controller state ``$BLST``: volumes m^3 from neutral trim, flow m^3/s."""

    volume: float          # m^3
    target: float          # m^3
    flow_rate: float       # m^3/s, positive while taking water in
    flags: int             # FLAG_* bits

    @property
    def at_limit(self) -> bool:
        """Whether the tank is at its minimum or maximum volume."""
        return bool(self.flags & (FLAG_AT_MIN | FLAG_AT_MAX))

    def to_fields(self) -> tuple:
        """Return the sentence fields, in mL and mL/s."""
        return ('BLST', _ml(VOLUME, self.volume), _ml(TARGET, self.target),
                _ml(FLOW, self.flow_rate), '%02X' % self.flags)


@dataclass(frozen=True)
class SetTarget:
    """Host command ``$BLSC,SET``: drive to ``target`` m^3."""

    target: float          # m^3

    def to_fields(self) -> tuple:
        """Return the sentence fields, in mL."""
        return ('BLSC', 'SET', _ml(TARGET, self.target))


@dataclass(frozen=True)
class Stop:
    """Host command ``$BLSC,STOP``: hold the present volume."""

    def to_fields(self) -> tuple:
        """Return the sentence fields."""
        return ('BLSC', 'STOP')


@dataclass(frozen=True)
class Query:
    """Host command ``$BLSC,QRY``: send one state line now."""

    def to_fields(self) -> tuple:
        """Return the sentence fields."""
        return ('BLSC', 'QRY')


@dataclass(frozen=True)
class QueryLimits:
    """Host command ``$BLSC,LIM``: send the tank limits."""

    def to_fields(self) -> tuple:
        """Return the sentence fields."""
        return ('BLSC', 'LIM')


@dataclass(frozen=True)
class SetRate:
    """Host command ``$BLSC,RATE``: stream state at ``rate_hz`` Hz (0 = off)."""

    rate_hz: float

    def to_fields(self) -> tuple:
        """Return the sentence fields."""
        return ('BLSC', 'RATE', RATE.write(self.rate_hz))


@dataclass(frozen=True)
class ClearFault:
    """Host command ``$BLSC,CLR``: clear a latched stall or over-current."""

    def to_fields(self) -> tuple:
        """Return the sentence fields."""
        return ('BLSC', 'CLR')


@dataclass(frozen=True)
class TargetAck:
    """Controller ``$BLSA,SET|STOP``: the command was accepted, target m^3."""

    command: str           # 'SET' or 'STOP'
    target: float          # m^3

    def to_fields(self) -> tuple:
        """Return the sentence fields, in mL."""
        return ('BLSA', self.command, _ml(TARGET, self.target))


@dataclass(frozen=True)
class Limits:
    """Controller ``$BLSA,LIM``: tank limits, m^3 from neutral trim, and m^3/s."""

    min_volume: float      # m^3
    max_volume: float      # m^3
    max_flow_rate: float   # m^3/s

    def to_fields(self) -> tuple:
        """Return the sentence fields, in mL and mL/s."""
        return ('BLSA', 'LIM', _ml(MIN_VOLUME, self.min_volume), _ml(MAX_VOLUME, self.max_volume),
                _ml(MAX_FLOW, self.max_flow_rate))


@dataclass(frozen=True)
class RateAck:
    """Controller ``$BLSA,RATE``: the streaming rate was set, Hz."""

    rate_hz: float

    def to_fields(self) -> tuple:
        """Return the sentence fields."""
        return ('BLSA', 'RATE', RATE.write(self.rate_hz))


@dataclass(frozen=True)
class ClearAck:
    """Controller ``$BLSA,CLR``: the latched fault was cleared."""

    def to_fields(self) -> tuple:
        """Return the sentence fields."""
        return ('BLSA', 'CLR')


def encode(message) -> bytes:
    """Bytes of a ballast-controller message."""
    if isinstance(message, DeviceError):
        return encode_sentence(message.to_fields(ERROR_HEADER))
    return encode_sentence(message.to_fields())


def decode_fields(fields):
    """Message of a checked sentence (either direction); ProtocolError / RangeError if invalid."""
    header = fields[0]
    if header == 'BLST':
        expect_fields(fields, 5)
        volume, target, flow = _STATE.parse(fields[1:4])
        return BallastReading(volume * M3_PER_ML, target * M3_PER_ML, flow * M3_PER_ML,
                              _flags(fields[4]))
    if header == ERROR_HEADER:
        return DeviceError.from_fields(fields)
    if header not in ('BLSC', 'BLSA') or len(fields) < 2:
        raise UnknownMessage(f'unknown ballast sentence {header!r}')
    word, command = fields[1], header == 'BLSC'
    if word == 'SET':
        expect_fields(fields, 3)
        target = _volume(TARGET, fields[2])
        return SetTarget(target) if command else TargetAck('SET', target)
    if word == 'STOP':
        if command:
            expect_fields(fields, 2)
            return Stop()
        expect_fields(fields, 3)
        return TargetAck('STOP', _volume(TARGET, fields[2]))
    if word == 'RATE':
        expect_fields(fields, 3)
        rate = RATE.parse(fields[2])
        return SetRate(rate) if command else RateAck(rate)
    if word == 'LIM':
        if command:
            expect_fields(fields, 2)
            return QueryLimits()
        expect_fields(fields, 5)
        low, high = _volume(MIN_VOLUME, fields[2]), _volume(MAX_VOLUME, fields[3])
        if not low < high:
            raise RangeError(f'min volume {fields[2]} mL not below max volume {fields[3]} mL')
        return Limits(low, high, _volume(MAX_FLOW, fields[4]))
    if word in ('QRY', 'CLR'):
        expect_fields(fields, 2)
        if word == 'CLR':
            return ClearFault() if command else ClearAck()
        if command:
            return Query()
    raise UnknownMessage(f'unknown ballast command {header},{word}')


class BallastParser(SentenceParser):
    """Stream parser for both directions (the sentence ids differ)."""

    def __init__(self):
        super().__init__(decode_fields)
