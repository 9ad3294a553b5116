"""NMEA-style line framing: the line-length limit, the checksum field, bytes outside ASCII."""
from buoy_drivers.protocols import hull, vn100
from buoy_drivers.protocols.ascii_line import (CHECKSUM_CRC16, encode_sentence, LineFramer,
                                               MAX_SENTENCE_LENGTH)
from buoy_drivers.protocols.checksums import xor8
import pytest

READING_EXAMPLE = b'$HULL,101325,21.50,45.0,0*1E\r\n'    # the README's example
RATE_LINE = b'$HULC,RATE,0.06*08\r\n'                   # a checksum below 0x10


def _error_line(length: int) -> bytes:
    """Build a valid $HULE line of exactly ``length`` bytes, '$' to newline."""
    short = encode_sentence(('HULE', '3', ''))
    return encode_sentence(('HULE', '3', 'x' * (length - len(short))))


def test_lines_up_to_the_limit_pass_and_one_byte_more_is_dropped():
    longest = _error_line(MAX_SENTENCE_LENGTH)
    assert len(longest) == MAX_SENTENCE_LENGTH
    parser = hull.HullParser()
    assert len(parser.feed(longest)) == 1
    assert parser.feed(_error_line(MAX_SENTENCE_LENGTH + 1) + READING_EXAMPLE) == [
        hull.HullReading(101325.0, 21.5, 0.45, False)]
    assert parser.stats.framing_errors == 1 and 'longer than 256' in parser.stats.last_error


@pytest.mark.parametrize('chunk', [1, 7, 100, 5000])
def test_a_1000_byte_reading_with_a_correct_checksum_is_dropped_in_any_chunking(chunk):
    # '0' * 975 + '101325' still reads as 101325 with float(): the limit must stop it whole
    overlong = encode_sentence(('HULL', '0' * 975 + '101325', '21.50', '45.0', '0'))
    assert len(overlong) > 1000
    stream = overlong + READING_EXAMPLE
    parser = hull.HullParser()
    out = []
    for start in range(0, len(stream), chunk):
        out += parser.feed(stream[start:start + chunk])
    assert out == [hull.HullReading(101325.0, 21.5, 0.45, False)]
    assert parser.stats.framing_errors == 1 and parser.stats.format_errors == 0


def test_the_imu_parser_has_the_same_limit():
    ymr = vn100.encode(vn100.YmrMeasurement(0.1, 0.2, 0.3, (1e-5,) * 3, (0.0, 0.0, -9.8),
                                            (0.0,) * 3))
    padded = ymr.replace(b'$VNYMR,', b'$VNYMR,' + b' ' * 200)
    parser = vn100.Vn100Parser()
    assert parser.feed(padded + ymr) and parser.stats.framing_errors == 1


@pytest.mark.parametrize('tail', [b'+8', b' 8', b'8\t', b'8 ', b'8', b'008', b'0008'])
def test_checksum_field_must_be_two_hex_digits(tail):
    assert RATE_LINE.endswith(b'*08\r\n') and hull.HullParser().feed(RATE_LINE)
    parser = hull.HullParser()
    assert parser.feed(RATE_LINE.replace(b'*08', b'*' + tail)) == []
    assert parser.stats.checksum_errors == 1 and 'hex digits' in parser.stats.last_error


def test_lower_case_checksum_is_refused():
    parser = hull.HullParser()
    assert parser.feed(READING_EXAMPLE.replace(b'*1E', b'*1e')) == []
    assert parser.stats.checksum_errors == 1 and 'upper-case' in parser.stats.last_error


def test_wrong_checksum_names_the_expected_one():
    parser = hull.HullParser()
    assert parser.feed(READING_EXAMPLE.replace(b'*1E', b'*1F')) == []
    assert parser.stats.last_error == 'checksum 1F does not match the line (1E)'


def test_crc16_only_where_the_spec_offers_it():
    frame = encode_sentence(('HULC', 'QRY'), CHECKSUM_CRC16)
    parser = hull.HullParser()
    assert parser.feed(frame) == [] and parser.stats.checksum_errors == 1
    crc_frame = encode_sentence(('VNRRG', '07', '40'), CHECKSUM_CRC16)
    assert crc_frame == b'$VNRRG,07,40*A2BC\r\n'
    imu = vn100.Vn100Parser()
    assert imu.feed(crc_frame) == [vn100.RegisterReply('RRG', 7, ('40',))]
    assert imu.feed(crc_frame.replace(b'A2BC', b'a2bc')) == []
    assert imu.feed(crc_frame.replace(b'A2BC', b'+2BC')) == []
    assert imu.stats.checksum_errors == 2


def test_crc16_wildcard_for_the_device_only():
    frame = b'$VNRRG,07*XXXX\r\n'
    assert vn100.Vn100Parser(vn100.ROLE_DEVICE).feed(frame) == [vn100.ReadRegister(7)]
    assert vn100.Vn100Parser(vn100.ROLE_HOST).feed(frame) == []


@pytest.mark.parametrize('byte', [b'\x00', b'\x7f', b'\x1b', b'\xe9', b'\t'])
def test_bytes_outside_printable_ascii_are_framing_errors(byte):
    parser = hull.HullParser()
    bad = b'$HULE,3,bad' + byte + b'*%02X\r\n' % xor8(b'HULE,3,bad' + byte)
    assert parser.feed(bad + READING_EXAMPLE) == [hull.HullReading(101325.0, 21.5, 0.45, False)]
    assert parser.stats.framing_errors == 1 and 'printable' in parser.stats.last_error


def test_a_star_inside_the_body_is_not_a_checksum():
    parser = hull.HullParser()
    assert parser.feed(b'$HULC,QRY*2*%02X\r\n' % xor8(b'HULC,QRY*2')) == []
    assert parser.stats.checksum_errors == 1


def test_garbage_nuls_and_a_10_kb_line_lose_no_valid_frame():
    stream = (b'\x00' * 50 + READING_EXAMPLE + b'x' * 10000 + b'\r\n' + READING_EXAMPLE
              + b'$' + b'9' * 10000 + READING_EXAMPLE)
    framer = LineFramer()
    assert len(framer.feed(stream)) == 3
    assert framer.stats.framing_errors == 1 and framer.stats.bytes_discarded >= 20050
