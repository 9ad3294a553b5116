"""Dynamixel Protocol 2.0 codec against the packets printed in the ROBOTIS e-Manual."""
import math

from buoy_drivers.protocols import dynamixel as dxl
import pytest

# ROBOTIS e-Manual, DYNAMIXEL Protocol 2.0, "Instruction Details" examples (ID 1, XM430-W210).
PING = bytes.fromhex('FF FF FD 00 01 03 00 01 19 4E')
PING_STATUS = bytes.fromhex('FF FF FD 00 01 07 00 55 00 06 04 26 65 5D')
READ_PRESENT_POSITION = bytes.fromhex('FF FF FD 00 01 07 00 02 84 00 04 00 1D 15')
READ_STATUS = bytes.fromhex('FF FF FD 00 01 08 00 55 00 A6 00 00 00 8C C0')
WRITE_GOAL_512 = bytes.fromhex('FF FF FD 00 01 09 00 03 74 00 00 02 00 00 CA 89')
WRITE_STATUS = bytes.fromhex('FF FF FD 00 01 04 00 55 00 A1 0C')
REBOOT = bytes.fromhex('FF FF FD 00 01 03 00 08 2F 4E')


def test_manual_instruction_packets_encode_exactly():
    assert dxl.encode(dxl.ping(1)) == PING
    assert dxl.encode(dxl.read(1, dxl.PRESENT_POSITION)) == READ_PRESENT_POSITION
    assert dxl.encode(dxl.write(1, dxl.GOAL_POSITION, 512)) == WRITE_GOAL_512
    assert dxl.encode(dxl.reboot(1)) == REBOOT


def test_manual_status_packets_decode():
    parser = dxl.DynamixelParser()
    ping, read, write = parser.feed(PING_STATUS + READ_STATUS + WRITE_STATUS)
    assert ping == dxl.StatusPacket(1, 0, bytes([0x06, 0x04, 0x26]))
    assert dxl.unpack_value(ping.params[:2], 2) == 1030
    assert dxl.unpack_value(read.params, 4) == 166
    assert write == dxl.StatusPacket(1, 0, b'')
    assert dxl.encode(read) == READ_STATUS


def test_byte_stuffing_round_trip():
    packet = dxl.StatusPacket(1, 0, bytes.fromhex('FF FF FD 00 FF FF FD'))
    frame = dxl.encode(packet)
    assert frame.count(b'\xff\xff\xfd\xfd') == 2
    assert dxl.DynamixelParser().feed(frame) == [packet]


def test_alert_bit_and_error_number():
    status = dxl.StatusPacket(1, dxl.ERROR_ALERT | dxl.ERR_DATA_LIMIT)
    assert status.alert and status.error_number == dxl.ERR_DATA_LIMIT


def test_angle_conversion_centre_and_quarter_turns():
    assert dxl.position_from_angle(0.0) == 2048
    assert dxl.position_from_angle(math.pi / 2) == 3072
    assert dxl.position_from_angle(-math.pi / 2) == 1024
    assert dxl.angle_from_position(3072) == pytest.approx(math.pi / 2)


def test_garbage_and_false_header_resynchronise():
    parser = dxl.DynamixelParser()
    out = parser.feed(b'\x00\xff\xff\xfd\x00\x01\xff\xff' + PING_STATUS)
    assert out == [dxl.StatusPacket(1, 0, bytes([0x06, 0x04, 0x26]))]
    assert parser.stats.bytes_discarded > 0


def test_truncated_packet_before_a_good_one():
    parser = dxl.DynamixelParser()
    assert parser.feed(READ_STATUS[:9] + PING_STATUS) == [
        dxl.StatusPacket(1, 0, bytes([6, 4, 0x26]))]
    assert parser.stats.framing_errors == 1


def test_bad_crc_counted():
    parser = dxl.DynamixelParser()
    assert parser.feed(PING_STATUS[:-1] + b'\x00') == []
    assert parser.stats.checksum_errors == 1


def test_packet_split_across_reads():
    parser = dxl.DynamixelParser()
    assert parser.feed(READ_STATUS[:3]) == []
    assert parser.feed(READ_STATUS[3:]) == [dxl.StatusPacket(1, 0, bytes([0xA6, 0, 0, 0]))]


BLOCK_START, BLOCK_LENGTH = dxl.TORQUE_ENABLE[0], 72      # the wing driver's Read: 64..135


def _block(**items) -> bytes:
    block = bytearray(BLOCK_LENGTH)
    values = {'TORQUE_ENABLE': 1, 'GOAL_POSITION': 2048, 'PRESENT_POSITION': 2040,
              'PRESENT_VELOCITY': -12, 'PROFILE_VELOCITY': 40}
    values.update(items)
    for name, value in values.items():
        address, size = getattr(dxl, name)
        block[address - BLOCK_START:address - BLOCK_START + size] = dxl.pack_value(value, size)
    return bytes(block)


@pytest.mark.parametrize('items, problem', [
    ({}, ''),
    ({'HARDWARE_ERROR_STATUS': dxl.HW_ERROR_OVERLOAD}, ''),
    ({'PRESENT_VELOCITY': 1023, 'GOAL_POSITION': -1048575}, ''),
    ({'MOVING': 2}, 'item 122 = 2 outside 0..1'),
    ({'TORQUE_ENABLE': 7}, 'item 64 = 7 outside 0..1'),
    ({'PRESENT_VELOCITY': -1024}, 'item 128 = -1024 outside -1023..1023'),
    ({'GOAL_POSITION': 2000000}, 'item 116'),
    ({'HARDWARE_ERROR_STATUS': 0x02}, 'undefined bits'),
])
def test_read_block_values_outside_the_xm430_table_are_counted_not_returned(items, problem):
    parser = dxl.DynamixelParser(read_block=(BLOCK_START, BLOCK_LENGTH))
    packet = dxl.StatusPacket(1, 0, _block(**items))
    out = parser.feed(dxl.encode(packet) + WRITE_STATUS)
    assert out == ([] if problem else [packet]) + [dxl.StatusPacket(1, 0, b'')]
    assert parser.stats.range_errors == bool(problem) and problem in parser.stats.last_error


def test_only_status_packets_of_the_block_length_are_checked():
    parser = dxl.DynamixelParser(read_block=(BLOCK_START, BLOCK_LENGTH))
    assert parser.feed(READ_STATUS + PING_STATUS) == [
        dxl.StatusPacket(1, 0, bytes([0xA6, 0, 0, 0])),
        dxl.StatusPacket(1, 0, bytes([6, 4, 0x26]))]
