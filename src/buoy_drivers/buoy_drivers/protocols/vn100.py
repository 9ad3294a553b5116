"""
VectorNav VN-100 ASCII serial protocol (subset), from the VN-100 User Manual (UM001).

Implemented: the asynchronous ``$VNYMR`` output (yaw, pitch, roll, magnetic field,
acceleration, angular rate), ``$VNRRG`` read register, ``$VNWRG`` write register for
register 6 (Async Data Output Type) and 7 (Async Data Output Frequency), the register
27 (YMR) read, and ``$VNERR`` error replies; 8-bit XOR checksum or CRC16-CCITT.

Units on the wire: degrees, Gauss, m/s^2, rad/s. The dataclasses are SI: radians and
tesla. Frames: body x forward, y right, z down (FRD); attitude is the 3-2-1 Euler
sequence of the body relative to North-East-Down. The accelerometer reports specific
force, so a level sensor at rest reads z = -9.8 m/s^2.
"""
from dataclasses import dataclass
import math

from .ascii_line import (CHECKSUM_CRC16, CHECKSUM_XOR8, encode_sentence, Number, NumberFields,
                         SentenceParser, SIGN_NONE, SIGN_REQUIRED)
from .stream_parser import ProtocolError, UnknownMessage
from ..conversions import STANDARD_GRAVITY

REG_ASYNC_OUTPUT_TYPE = 6
REG_ASYNC_OUTPUT_FREQUENCY = 7
REG_YMR = 27

ADOR_OFF = 0
ADOR_YMR = 14
ASYNC_FREQUENCIES_HZ = (1, 2, 4, 5, 10, 20, 25, 40, 50, 100, 200)

ERROR_NAMES = {
    1: 'hard fault', 2: 'serial buffer overflow', 3: 'invalid checksum', 4: 'invalid command',
    5: 'not enough parameters', 6: 'too many parameters', 7: 'invalid parameter',
    8: 'invalid register', 9: 'unauthorized access', 10: 'watchdog reset',
    11: 'output buffer overflow', 12: 'insufficient baud rate', 255: 'error buffer overflow',
}
ERR_INVALID_CHECKSUM = 3
ERR_INVALID_COMMAND = 4
ERR_NOT_ENOUGH_PARAMETERS = 5
ERR_TOO_MANY_PARAMETERS = 6
ERR_INVALID_PARAMETER = 7
ERR_INVALID_REGISTER = 8
ERR_UNAUTHORIZED_ACCESS = 9

TESLA_PER_GAUSS = 1e-4
CHECKSUMS = (CHECKSUM_XOR8, CHECKSUM_CRC16)   # UM001 3.8: 8-bit checksum or 16-bit CRC

# Register 27 fields as the sensor prints them (UM001 7.2.3 example: sign, zero-padded
# digits, fixed decimals), each within the VN-100's range: attitude +-180 / +-90 / +-180 deg,
# accelerometer +-16 g, gyro +-2000 deg/s (data sheet); the magnetometer field by what its
# one integer digit can print (the manual's own examples read 3.06 Gauss, beyond the
# +-2.5 Gauss often quoted for the sensor).
ACCEL_LIMIT = 16 * STANDARD_GRAVITY                   # m/s^2
GYRO_LIMIT = math.radians(2000.0)             # rad/s
MAG_LIMIT = 9.9999                            # Gauss
YMR_FIELDS = (
    Number('yaw', 'deg', -180.0, 180.0, 3, SIGN_REQUIRED, (3, 3)),
    Number('pitch', 'deg', -90.0, 90.0, 3, SIGN_REQUIRED, (3, 3)),
    Number('roll', 'deg', -180.0, 180.0, 3, SIGN_REQUIRED, (3, 3)),
) + tuple(
    Number(f'mag {axis}', 'Gauss', -MAG_LIMIT, MAG_LIMIT, 4, SIGN_REQUIRED, (1, 1))
    for axis in 'xyz'
) + tuple(
    Number(f'accel {axis}', 'm/s^2', -ACCEL_LIMIT, ACCEL_LIMIT, 3, SIGN_REQUIRED, (2, 3))
    for axis in 'xyz'
) + tuple(
    Number(f'gyro {axis}', 'rad/s', -GYRO_LIMIT, GYRO_LIMIT, 6, SIGN_REQUIRED, (1, 2))
    for axis in 'xyz'
)
YMR_FIELD_COUNT = len(YMR_FIELDS)
_YMR_VALUES = NumberFields(YMR_FIELDS)
REGISTER = Number('register', '', 0, 255, sign=SIGN_NONE, int_digits=(1, 3), free_padding=True)
ERROR_CODE = Number('error code', '', 1, 255, sign=SIGN_NONE, int_digits=(2, 3))

ROLE_HOST = 'host'       # parse what the sensor sends
ROLE_DEVICE = 'device'   # parse what the host sends


@dataclass(frozen=True)
class YmrMeasurement:
    """Attitude, magnetic field, specific force and angular rate (SI, body FRD / NED)."""

    yaw: float
    pitch: float
    roll: float
    magnetic_field: tuple     # T
    acceleration: tuple       # m/s^2, specific force
    angular_rate: tuple       # rad/s

    def to_values(self) -> tuple:
        """Print the 12 register-27 fields as the sensor does."""
        wire = (math.degrees(self.yaw), math.degrees(self.pitch), math.degrees(self.roll)) \
            + tuple(b / TESLA_PER_GAUSS for b in self.magnetic_field) \
            + tuple(self.acceleration) + tuple(self.angular_rate)
        return tuple(field.write(value) for field, value in zip(YMR_FIELDS, wire))

    @classmethod
    def from_values(cls, values) -> 'YmrMeasurement':
        """Decode the 12 printed values; ProtocolError / RangeError naming a bad one."""
        if len(values) != YMR_FIELD_COUNT:
            raise ProtocolError(f'YMR needs {YMR_FIELD_COUNT} values, got {len(values)}')
        v = _YMR_VALUES.parse(values)
        return cls(math.radians(v[0]), math.radians(v[1]), math.radians(v[2]),
                   tuple(b * TESLA_PER_GAUSS for b in v[3:6]), tuple(v[6:9]), tuple(v[9:12]))


@dataclass(frozen=True)
class ReadRegister:
    """Host command ``$VNRRG,<reg>``."""

    register: int


@dataclass(frozen=True)
class WriteRegister:
    """Host command ``$VNWRG,<reg>,<values...>`` (values as printed)."""

    register: int
    values: tuple


@dataclass(frozen=True)
class RegisterReply:
    """Sensor reply to a read (command 'RRG') or a write (command 'WRG')."""

    command: str
    register: int
    values: tuple


@dataclass(frozen=True)
class ErrorReply:
    """Sensor error ``$VNERR,<code>``."""

    code: int

    @property
    def name(self) -> str:
        """Return the error code's name in the VN-100 manual."""
        return ERROR_NAMES.get(self.code, 'unknown error')


def _register_field(register: int) -> str:
    return '%02d' % register


def to_fields(message) -> tuple:
    """Return the sentence fields of any VN-100 message."""
    if isinstance(message, YmrMeasurement):
        return ('VNYMR',) + message.to_values()
    if isinstance(message, ReadRegister):
        return ('VNRRG', _register_field(message.register))
    if isinstance(message, WriteRegister):
        return ('VNWRG', _register_field(message.register)) + tuple(message.values)
    if isinstance(message, RegisterReply):
        return ('VN' + message.command, _register_field(message.register)) + tuple(message.values)
    if isinstance(message, ErrorReply):
        return ('VNERR', ERROR_CODE.write(message.code))
    raise TypeError(f'not a VN-100 message: {message!r}')


def encode(message, checksum: str = CHECKSUM_XOR8) -> bytes:
    """Bytes of a VN-100 message."""
    return encode_sentence(to_fields(message), checksum)


def decode_fields(fields, role: str):
    """Message from sentence fields; role says who sent it (ROLE_HOST parses sensor output)."""
    header = fields[0]
    if header == 'VNYMR':
        return YmrMeasurement.from_values(fields[1:])
    if header == 'VNERR':
        if len(fields) != 2:
            raise ProtocolError(f'VNERR needs 1 field, got {len(fields) - 1}')
        return ErrorReply(ERROR_CODE.parse(fields[1]))
    if header in ('VNRRG', 'VNWRG'):
        if len(fields) < 2:
            raise ProtocolError(f'{header} without a register number')
        register = REGISTER.parse(fields[1])
        values = tuple(fields[2:])
        if role == ROLE_HOST:
            return RegisterReply(header[2:], register, values)
        if header == 'VNRRG':
            if values:
                raise ProtocolError(f'VNRRG,{register} read command takes no values')
            return ReadRegister(register)
        return WriteRegister(register, values)
    raise UnknownMessage(f'unknown VN-100 header {header!r}')


class Vn100Parser(SentenceParser):
    """Stream parser: bytes in, VN-100 messages out (invalid ones counted, never raised)."""

    def __init__(self, role: str = ROLE_HOST):
        if role not in (ROLE_HOST, ROLE_DEVICE):
            raise ValueError(f'role must be {ROLE_HOST!r} or {ROLE_DEVICE!r}, not {role!r}')
        self.role = role
        super().__init__(lambda fields: decode_fields(fields, role), CHECKSUMS,
                         accept_wildcard=role == ROLE_DEVICE)
