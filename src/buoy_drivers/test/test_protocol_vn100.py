"""VN-100 ASCII codec against the frames printed in the VN-100 User Manual (UM001)."""
import math

from buoy_drivers.protocols import vn100
from buoy_drivers.protocols.ascii_line import CHECKSUM_CRC16, encode_sentence, LineFramer
from buoy_drivers.protocols.checksums import crc16_ccitt, xor8
import pytest

# UM001 section 7.2.3 (register 27, YMR): example read-register response.
YMR_REGISTER_EXAMPLE = (b'$VNRRG,27,+006.380,+000.023,-001.953,+1.0640,-0.2531,+3.0614,+00.005,'
                        b'+00.344,-09.758,-0.001222,-0.000450,-0.001218*4F\r\n')
# UM001 section 5.2.7 (register 6): example command. Error message example (ErrorMode).
ADOR_EXAMPLE = b'$VNWRG,06,0*6C\r\n'
ERROR_EXAMPLE = b'$VNERR,03*72\r\n'
# UM001 section 3.1 command example and the YPR example of register 8.
READ_EXAMPLE = b'$VNRRG,11*73\r\n'
YPR_EXAMPLE = b'$VNRRG,8,+006.271,+000.031,-002.000*66\r\n'


def test_manual_checksums_match_xor8():
    for frame in (YMR_REGISTER_EXAMPLE, ADOR_EXAMPLE, ERROR_EXAMPLE, READ_EXAMPLE, YPR_EXAMPLE):
        body, checksum = frame[1:].rstrip(b'\r\n').split(b'*')
        assert xor8(body) == int(checksum, 16)


def test_crc16_ccitt_check_value():
    assert crc16_ccitt(b'123456789') == 0x31C3


def test_ymr_register_example_decodes_and_re_encodes_byte_for_byte():
    parser = vn100.Vn100Parser(vn100.ROLE_HOST)
    [reply] = parser.feed(YMR_REGISTER_EXAMPLE)
    assert reply.command == 'RRG' and reply.register == 27
    ymr = vn100.YmrMeasurement.from_values(reply.values)
    assert ymr.yaw == pytest.approx(math.radians(6.380))
    assert ymr.acceleration == pytest.approx((0.005, 0.344, -9.758))
    assert ymr.magnetic_field[0] == pytest.approx(1.0640e-4)
    assert vn100.encode(vn100.RegisterReply('RRG', 27, ymr.to_values())) == YMR_REGISTER_EXAMPLE


def test_async_ymr_round_trip():
    ymr = vn100.YmrMeasurement(math.radians(-120.5), math.radians(12.25), math.radians(-3.0),
                               (2e-5, -1e-5, 4.5e-5), (0.1, -0.2, -9.81), (0.01, -0.02, 0.003))
    frame = vn100.encode(ymr)
    assert frame.startswith(b'$VNYMR,-120.500,+012.250,-003.000,+0.2000,-0.1000,+0.4500,')
    [decoded] = vn100.Vn100Parser().feed(frame)
    assert decoded.pitch == pytest.approx(ymr.pitch, abs=1e-5)
    assert decoded.angular_rate == pytest.approx(ymr.angular_rate, abs=1e-6)


def test_device_role_parses_manual_write_and_error_examples():
    assert vn100.Vn100Parser(vn100.ROLE_DEVICE).feed(ADOR_EXAMPLE) == [
        vn100.WriteRegister(6, ('0',))]
    assert vn100.Vn100Parser(vn100.ROLE_HOST).feed(ERROR_EXAMPLE) == [vn100.ErrorReply(3)]
    assert vn100.ErrorReply(3).name == 'invalid checksum'
    assert vn100.encode(vn100.WriteRegister(6, ('0',))) == ADOR_EXAMPLE
    assert vn100.encode(vn100.ErrorReply(3)) == ERROR_EXAMPLE


def test_wildcard_checksum_accepted_only_by_the_device():
    frame = b'$VNWRG,07,40*XX\r\n'
    assert vn100.Vn100Parser(vn100.ROLE_DEVICE).feed(frame) == [vn100.WriteRegister(7, ('40',))]
    host = vn100.Vn100Parser(vn100.ROLE_HOST)
    assert host.feed(frame) == [] and host.stats.checksum_errors == 1


def test_crc16_sentences_are_checked():
    frame = encode_sentence(('VNRRG', '07', '40'), CHECKSUM_CRC16)
    assert vn100.Vn100Parser().feed(frame) == [vn100.RegisterReply('RRG', 7, ('40',))]
    broken = frame.replace(b'40*', b'41*')
    parser = vn100.Vn100Parser()
    assert parser.feed(broken) == [] and parser.stats.checksum_errors == 1


def test_truncated_line_then_good_line():
    framer = LineFramer()
    out = framer.feed(YMR_REGISTER_EXAMPLE[:40] + YMR_REGISTER_EXAMPLE)
    assert len(out) == 1 and framer.stats.framing_errors == 1


def test_wrong_field_count_is_counted_not_raised():
    parser = vn100.Vn100Parser()
    assert parser.feed(encode_sentence(('VNYMR', '1', '2'))) == []
    assert parser.stats.format_errors == 1 and 'YMR needs 12' in parser.stats.last_error


def _ymr_values(**changes):
    values = list(YMR_REGISTER_EXAMPLE.split(b'*')[0].decode().split(',')[2:])
    names = [field.name for field in vn100.YMR_FIELDS]
    for name, text in changes.items():
        values[names.index(name.replace('_', ' '))] = text
    return values


@pytest.mark.parametrize('changes, kind, named', [
    ({'yaw': '+6.380'}, 'format', "yaw '+6.380'"),
    ({'yaw': '006.380'}, 'format', 'yaw'),
    ({'yaw': '+006.38'}, 'format', 'yaw'),
    ({'yaw': '+190.000'}, 'range', 'yaw +190.000 deg outside -180..180 deg'),
    ({'pitch': '-090.001'}, 'range', 'pitch'),
    ({'roll': '+nan.000'}, 'format', 'roll'),
    ({'mag_x': '+10.0000'}, 'format', 'mag x'),
    ({'accel_z': '-9.758'}, 'format', 'accel z'),
    ({'accel_z': '-000.005'}, 'format', 'accel z'),
    ({'accel_z': '-200.000'}, 'range', 'accel z -200.000 m/s^2 outside'),
    ({'gyro_y': '+40.000000'}, 'range', 'gyro y'),
    ({'gyro_y': '+0.00045'}, 'format', 'gyro y'),
    ({'gyro_y': '+0.000_450'}, 'format', 'gyro y'),
])
def test_ymr_fields_are_read_exactly_as_printed_and_range_checked(changes, kind, named):
    parser = vn100.Vn100Parser()
    good = vn100.encode(vn100.RegisterReply('RRG', 27, tuple(_ymr_values())))
    assert good == YMR_REGISTER_EXAMPLE
    bad = encode_sentence(('VNYMR',) + tuple(_ymr_values(**changes)))
    assert parser.feed(bad) == []
    assert parser.stats.error_counts()[kind] == 1 and named in parser.stats.last_error
    assert len(parser.feed(encode_sentence(('VNYMR',) + tuple(_ymr_values())))) == 1


@pytest.mark.parametrize('fields, kind', [
    (('VNERR', '3'), 'format'), (('VNERR', '00'), 'range'), (('VNERR', '+03'), 'format'),
    (('VNRRG', ' 27'), 'format'), (('VNRRG', '300'), 'range'), (('VNRRG', '-1'), 'format'),
])
def test_register_numbers_and_error_codes(fields, kind):
    parser = vn100.Vn100Parser()
    assert parser.feed(encode_sentence(fields)) == []
    assert parser.stats.error_counts()[kind] == 1
