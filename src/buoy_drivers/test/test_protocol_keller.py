"""Keller Series 30 bus codec: published frames, round trips, resynchronisation."""
import struct

from buoy_drivers.protocols import keller
from buoy_drivers.protocols.checksums import crc16_modbus
import pytest

# Frames as sent to a Series 30 transmitter at the transparent address 250 (see README: sources).
F48_REQUEST = bytes([0xFA, 0x30, 0x04, 0x43])
F73_P1_REQUEST = bytes([0xFA, 0x49, 0x01, 0xA1, 0xA7])


def test_published_request_frames_encode_exactly():
    assert keller.encode(keller.InitialiseRequest(250)) == F48_REQUEST
    assert keller.encode(keller.ReadChannelRequest(250, keller.CHANNEL_P1)) == F73_P1_REQUEST


def test_crc_is_sent_high_byte_first():
    payload = F48_REQUEST[:2]
    assert crc16_modbus(payload) == 0x0443
    assert F48_REQUEST[2:] == struct.pack('>H', 0x0443)


def test_device_parser_decodes_published_requests():
    parser = keller.KellerParser(keller.ROLE_DEVICE)
    assert parser.feed(F48_REQUEST + F73_P1_REQUEST) == [
        keller.InitialiseRequest(250), keller.ReadChannelRequest(250, 1)]
    assert parser.stats.frames == 2 and parser.stats.bytes_discarded == 0


@pytest.mark.parametrize('message', [
    keller.InitialiseResponse(1, 5, 20, 10, 30, 10, 0),
    keller.SerialNumberResponse(1, 0x01020304),
    keller.ReadChannelResponse(1, 1.25, 0),
    keller.ReadChannelResponse(7, 23.5, keller.channel_error_bit(keller.CHANNEL_P1)),
    keller.ExceptionResponse(1, keller.FUNC_READ_CHANNEL_FLOAT, keller.EXC_NOT_INITIALISED),
])
def test_responses_round_trip(message):
    assert keller.KellerParser(keller.ROLE_HOST).feed(keller.encode(message)) == [message]


def test_float_is_ieee754_big_endian():
    frame = keller.encode(keller.ReadChannelResponse(1, 1.0, 0))
    assert frame[2:6] == bytes([0x3F, 0x80, 0x00, 0x00])


def test_garbage_then_frame_resynchronises_and_counts():
    parser = keller.KellerParser(keller.ROLE_HOST)
    good = keller.encode(keller.ReadChannelResponse(1, 2.5, 0))
    out = parser.feed(b'\x00\x49\x13\x37' + good)
    assert out == [keller.ReadChannelResponse(1, 2.5, 0)]
    assert parser.stats.bytes_discarded == 4


def test_corrupted_crc_is_rejected_and_counted():
    parser = keller.KellerParser(keller.ROLE_HOST)
    bad = bytearray(keller.encode(keller.ReadChannelResponse(1, 2.5, 0)))
    bad[-1] ^= 0x01
    assert parser.feed(bytes(bad)) == []
    assert parser.stats.checksum_errors >= 1


def test_truncated_frame_followed_by_good_one():
    parser = keller.KellerParser(keller.ROLE_HOST)
    good = keller.encode(keller.ReadChannelResponse(1, 2.5, 0))
    assert parser.feed(good[:5] + good) == [keller.ReadChannelResponse(1, 2.5, 0)]


def test_split_delivery_waits_for_the_rest():
    parser = keller.KellerParser(keller.ROLE_HOST)
    good = keller.encode(keller.SerialNumberResponse(1, 42))
    assert parser.feed(good[:3]) == []
    assert parser.feed(good[3:]) == [keller.SerialNumberResponse(1, 42)]


def test_unknown_function_request_is_framed_by_crc():
    frame = keller.encode(keller.UnknownRequest(1, 30, b'\x05'))
    assert keller.KellerParser(keller.ROLE_DEVICE).feed(frame) == [
        keller.UnknownRequest(1, 30, b'\x05')]


def test_bad_role_is_refused_by_name():
    with pytest.raises(ValueError, match='role'):
        keller.KellerParser('master')


def test_garbage_with_a_chance_crc_match_does_not_swallow_the_requests_after_it():
    """
    Let the real requests win over garbage whose CRC matches by chance.

    As fuzzing found: four bytes of garbage naming an unimplemented function whose CRC
    happens to match across the two real requests after them.
    """
    request = keller.encode(keller.ReadChannelRequest(1, 1))
    garbage = bytes.fromhex('c401810c')
    assert keller._crc_ok(garbage + request + request[:3] + request[3:5])   # the chance match
    parser = keller.KellerParser(keller.ROLE_DEVICE)
    assert parser.feed(garbage + request + request) == [keller.ReadChannelRequest(1, 1)] * 2


@pytest.mark.parametrize('value, accepted', [
    (0.0, True), (1.25, True), (30.0, True), (-0.01, False), (30.5, False), (1e6, False),
    (float('nan'), False), (float('inf'), False), (float('-inf'), False),
])
def test_p1_readings_outside_the_transmitter_range_are_counted_not_returned(value, accepted):
    parser = keller.KellerParser(keller.ROLE_HOST, keller.P1_PAA_33X_30_BAR)
    reply = keller.ReadChannelResponse(1, value, 0)
    out = parser.feed(keller.encode(reply))
    assert (out == [reply]) == accepted
    assert parser.stats.range_errors == (0 if accepted else 1)
    assert parser.stats.frames == len(out)
    if not accepted:
        assert 'F73 value' in parser.stats.last_error


def test_without_a_range_only_non_finite_values_are_refused():
    parser = keller.KellerParser(keller.ROLE_HOST)
    assert parser.feed(keller.encode(keller.ReadChannelResponse(1, 500.0, 0)))
    assert parser.feed(keller.encode(keller.ReadChannelResponse(1, float('nan'), 0))) == []
    assert parser.stats.range_errors == 1


def test_a_reading_range_is_for_the_host_role():
    with pytest.raises(ValueError, match='host role'):
        keller.KellerParser(keller.ROLE_DEVICE, keller.P1_PAA_33X_30_BAR)
