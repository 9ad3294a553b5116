"""
ROBOTIS Dynamixel Protocol 2.0 packets and the X-series (XM430) control table subset.

From the ROBOTIS e-Manual, "DYNAMIXEL Protocol 2.0" and "XM430-W350" control table.
Packet: ``FF FF FD 00 | ID | LEN_L LEN_H | INST | PARAMS... | CRC_L CRC_H`` where LEN
counts INST, PARAMS and CRC; a status packet has INST 0x55 and an ERROR byte first in
its parameters. CRC-16 polynomial 0x8005, initial 0, over everything before it. In the
INST..PARAMS region every ``FF FF FD`` is stuffed to ``FF FF FD FD`` before LEN and CRC
are computed. Multi-byte values are little-endian.
"""
from dataclasses import dataclass
import math
import struct

from .checksums import crc16_dynamixel
from .stream_parser import BufferedParser, ERROR_CHECKSUM, ERROR_FRAMING, ERROR_RANGE

HEADER = b'\xff\xff\xfd\x00'
BROADCAST_ID = 0xFE
MAX_ID = 252
MAX_LENGTH = 512              # largest LEN accepted (our packets are far smaller)

INST_PING = 0x01
INST_READ = 0x02
INST_WRITE = 0x03
INST_REBOOT = 0x08
INST_STATUS = 0x55

ERR_RESULT_FAIL = 0x01
ERR_INSTRUCTION = 0x02
ERR_CRC = 0x03
ERR_DATA_RANGE = 0x04
ERR_DATA_LENGTH = 0x05
ERR_DATA_LIMIT = 0x06
ERR_ACCESS = 0x07
ERROR_ALERT = 0x80            # hardware error: read Hardware Error Status

# XM430-W350 control table: name -> (address, size in bytes)
MODEL_NUMBER = (0, 2)
FIRMWARE_VERSION = (6, 1)
ID = (7, 1)
OPERATING_MODE = (11, 1)
MOVING_THRESHOLD = (24, 4)
MAX_POSITION_LIMIT = (48, 4)
MIN_POSITION_LIMIT = (52, 4)
TORQUE_ENABLE = (64, 1)
HARDWARE_ERROR_STATUS = (70, 1)
PROFILE_VELOCITY = (112, 4)
GOAL_POSITION = (116, 4)
MOVING = (122, 1)
PRESENT_VELOCITY = (128, 4)
PRESENT_POSITION = (132, 4)
PRESENT_TEMPERATURE = (146, 1)
EEPROM_END = 64               # addresses below are locked while torque is enabled

HW_ERROR_INPUT_VOLTAGE = 0x01
HW_ERROR_OVERHEATING = 0x04
HW_ERROR_ENCODER = 0x08
HW_ERROR_ELECTRICAL_SHOCK = 0x10
HW_ERROR_OVERLOAD = 0x20
HW_ERROR_MASK = 0x3D          # the bits the XM430 defines (1, 6 and 7 unused)

# XM430-W350 control table ranges (e-Manual "Control Table of RAM Area") of the items
# this codec names; Present Position has none (the full int32), it is not checked.
ITEM_RANGES = {
    TORQUE_ENABLE: (0, 1),
    PROFILE_VELOCITY: (0, 32767),
    GOAL_POSITION: (-1048575, 1048575),
    MOVING: (0, 1),
    PRESENT_VELOCITY: (-1023, 1023),   # +-Velocity Limit, itself 0..1023
    PRESENT_TEMPERATURE: (0, 100),     # degC, up to the Temperature Limit (max 100)
}

MODEL_XM430_W350 = 1020
TICKS_PER_REVOLUTION = 4096
CENTRE_POSITION = 2048
VELOCITY_UNIT = 0.229 * 2.0 * math.pi / 60.0   # rad/s per unit of velocity registers (0.229 rpm)


_ITEM_FORMATS = {1: struct.Struct('<B'), 2: struct.Struct('<H'), 4: struct.Struct('<i')}


def position_from_angle(angle: float) -> int:
    """Position ticks of a shaft angle in radians (0 rad = 2048)."""
    return CENTRE_POSITION + round(angle * TICKS_PER_REVOLUTION / (2.0 * math.pi))


def angle_from_position(position: int) -> float:
    """Shaft angle in radians of position ticks."""
    return (position - CENTRE_POSITION) * 2.0 * math.pi / TICKS_PER_REVOLUTION


def pack_value(value: int, size: int) -> bytes:
    """Little-endian bytes of a control-table item (signed for 4-byte items)."""
    return _ITEM_FORMATS[size].pack(value)


def unpack_value(data: bytes, size: int) -> int:
    """Return a control-table item from its little-endian bytes."""
    return _ITEM_FORMATS[size].unpack(data)[0]


@dataclass(frozen=True)
class InstructionPacket:
    """Host -> servo packet: an instruction and its parameter bytes."""

    dxl_id: int
    instruction: int
    params: bytes = b''


@dataclass(frozen=True)
class StatusPacket:
    """Servo -> host packet: the error byte and the parameter bytes."""

    dxl_id: int
    error: int
    params: bytes = b''

    @property
    def alert(self) -> bool:
        """Whether the Alert bit is set (a hardware error is latched)."""
        return bool(self.error & ERROR_ALERT)

    @property
    def error_number(self) -> int:
        """Return the error number of the packet (0 = none)."""
        return self.error & 0x7F


def ping(dxl_id: int) -> InstructionPacket:
    """Return a Ping of servo ``dxl_id``."""
    return InstructionPacket(dxl_id, INST_PING)


def read(dxl_id: int, item, length: int = 0) -> InstructionPacket:
    """Read `length` bytes (default: the item's size) starting at a control-table item."""
    address, size = item
    return InstructionPacket(dxl_id, INST_READ, struct.pack('<HH', address, length or size))


def write(dxl_id: int, item, value: int) -> InstructionPacket:
    """Return a Write of ``value`` (raw control-table units) to an item of servo ``dxl_id``."""
    address, size = item
    return InstructionPacket(dxl_id, INST_WRITE,
                             struct.pack('<H', address) + pack_value(value, size))


def reboot(dxl_id: int) -> InstructionPacket:
    """Return a Reboot of servo ``dxl_id`` (clears a latched hardware error)."""
    return InstructionPacket(dxl_id, INST_REBOOT)


def block_error(start: int, data: bytes) -> str:
    """Say which control-table value in ``data`` (read from ``start``) is out of range, or ''."""
    end = start + len(data)
    for item, (low, high) in ITEM_RANGES.items():
        address, size = item
        if start <= address and address + size <= end:
            value = unpack_value(data[address - start:address - start + size], size)
            if not low <= value <= high:
                return f'control-table item {address} = {value} outside {low}..{high}'
    address = HARDWARE_ERROR_STATUS[0]
    if start <= address < end and data[address - start] & ~HW_ERROR_MASK:
        return f'Hardware Error Status {data[address - start]:#04x} sets undefined bits'
    return ''


def stuff(data: bytes) -> bytes:
    """Insert 0xFD after every FF FF FD."""
    return data.replace(b'\xff\xff\xfd', b'\xff\xff\xfd\xfd')


def unstuff(data: bytes) -> bytes:
    """Remove the 0xFD stuffed after every FF FF FD."""
    return data.replace(b'\xff\xff\xfd\xfd', b'\xff\xff\xfd')


def encode(packet) -> bytes:
    """Bytes of an instruction or status packet (stuffed, with LEN and CRC)."""
    if isinstance(packet, InstructionPacket):
        body = bytes((packet.instruction,)) + packet.params
    elif isinstance(packet, StatusPacket):
        body = bytes((INST_STATUS, packet.error)) + packet.params
    else:
        raise TypeError(f'not a Dynamixel packet: {packet!r}')
    body = stuff(body)
    frame = HEADER + struct.pack('<BH', packet.dxl_id, len(body) + 2) + body
    return frame + struct.pack('<H', crc16_dynamixel(frame))


class DynamixelParser(BufferedParser):
    """
    Stream parser: bytes in, InstructionPacket / StatusPacket out.

    ``read_block`` (start address, length): a status packet with exactly ``length``
    parameter bytes answers the host's Read of that block, and is dropped as ERROR_RANGE
    when a control-table value in it is outside ITEM_RANGES (see :func:`block_error`).
    """

    def __init__(self, read_block=None):
        super().__init__()
        self.read_block = read_block

    def feed(self, data: bytes) -> list:
        """Parse ``data``; return the complete packets it ends."""
        buf = self._buffer
        buf += data
        out = []
        while True:
            start = buf.find(HEADER)
            if start < 0:
                keep = next((n for n in (3, 2, 1) if buf.endswith(HEADER[:n])), 0)
                self._discard(len(buf) - keep)
                break
            if start:
                self._discard(start)
            if len(buf) < 7:
                break
            length = buf[5] | buf[6] << 8
            if length < 3 or length > MAX_LENGTH or buf[4] in (0xFD, 0xFF):
                self.stats.count(ERROR_FRAMING, f'packet with ID {buf[4]} and LEN {length} '
                                                f'(3..{MAX_LENGTH}, ID not FD/FF)')
                self._discard(1)
                continue
            total = 7 + length
            inner = buf.find(HEADER, 4, min(total - 2, len(buf)))
            if inner >= 0 and inner + 4 <= total - 2:   # a header inside the body: truncated frame
                self.stats.count(ERROR_FRAMING, 'truncated packet: a new header came inside it')
                self._discard(inner)
                continue
            if len(buf) < total:
                break
            frame = bytes(buf[:total])
            if crc16_dynamixel(frame[:-2]) != (frame[-2] | frame[-1] << 8):
                self.stats.count(ERROR_CHECKSUM, f'CRC mismatch on a {total}-byte packet')
                self._discard(1)
                continue
            del buf[:total]
            body = unstuff(frame[7:-2])
            if body[0] == INST_STATUS:
                if len(body) < 2:
                    self.stats.count(ERROR_FRAMING, 'status packet without an error byte')
                    continue
                params = body[2:]
                if self.read_block is not None and len(params) == self.read_block[1]:
                    problem = block_error(self.read_block[0], params)
                    if problem:
                        self.stats.count(ERROR_RANGE, problem)
                        continue
                out.append(StatusPacket(frame[4], body[1], params))
            else:
                out.append(InstructionPacket(frame[4], body[0], body[1:]))
            self.stats.frames += 1
        return out
