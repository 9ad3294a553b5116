"""Hull-board line protocol: example lines of the README, round trips, bad input."""
from buoy_drivers.protocols import hull
from buoy_drivers.protocols.ascii_line import DeviceError, encode_sentence
import pytest

# The README's example lines (checksums computed by hand with XOR of the body).
READING_EXAMPLE = b'$HULL,101325,21.50,45.0,0*1E\r\n'
RATE_EXAMPLE = b'$HULC,RATE,2*22\r\n'


def test_readme_examples():
    parser = hull.HullParser()
    assert parser.feed(READING_EXAMPLE + RATE_EXAMPLE) == [
        hull.HullReading(101325.0, 21.5, 0.45, False), hull.SetRate(2.0)]
    assert hull.encode(hull.HullReading(101325.0, 21.5, 0.45, False)) == READING_EXAMPLE


@pytest.mark.parametrize('message', [
    hull.HullReading(80000.0, -1.25, 0.5, True), hull.SetRate(0.5), hull.Query(),
    hull.RateAck(10.0),
    DeviceError(4, 'rate 50 Hz outside 0..10'),
])
def test_round_trip(message):
    assert hull.HullParser().feed(hull.encode(message)) == [message]


def test_bad_leak_flag_is_reported_with_its_name():
    parser = hull.HullParser()
    assert parser.feed(encode_sentence(('HULL', '101325', '21.50', '45.0', 'wet'))) == []
    assert 'leak' in parser.stats.last_error and parser.stats.format_errors == 1


def test_corrupted_checksum_counted():
    parser = hull.HullParser()
    assert parser.feed(READING_EXAMPLE.replace(b'*1E', b'*1F')) == []
    assert parser.stats.checksum_errors == 1


@pytest.mark.parametrize('fields, kind, named', [
    (('HULL', '101325', '21.50', '450.0', '0'), 'range', 'humidity 450.0 % outside 0..100 %'),
    (('HULL', '101325', '21.50', '-5.0', '0'), 'range', 'humidity -5.0 % outside'),
    (('HULL', '101325', '21.50', '45', '0'), 'format', 'humidity'),
    (('HULL', '101325', '21.50', '45.00', '0'), 'format', 'humidity'),
    (('HULL', '200_005', '21.50', '45.0', '0'), 'format', "pressure '200_005'"),
    (('HULL', '200005', '21.50', '45.0', '0'), 'range', 'pressure 200005 Pa outside'),
    (('HULL', '101325.0', '21.50', '45.0', '0'), 'format', 'pressure'),
    (('HULL', '0101325', '21.50', '45.0', '0'), 'format', 'pressure'),
    (('HULL', '+101325', '21.50', '45.0', '0'), 'format', 'pressure'),
    (('HULL', ' 101325', '21.50', '45.0', '0'), 'format', 'pressure'),
    (('HULL', '101325', '21.5', '45.0', '0'), 'format', 'temperature'),
    (('HULL', '101325', 'inf', '45.0', '0'), 'format', 'temperature'),
    (('HULL', '101325', 'nan', '45.0', '0'), 'format', 'temperature'),
    (('HULL', '101325', '1e1', '45.0', '0'), 'format', 'temperature'),
    (('HULL', '101325', '95.00', '45.0', '0'), 'range', 'temperature 95.00 degC outside'),
    (('HULL', '101325', '21.50', '45.0', '0', '0'), 'format', 'needs 4 fields'),
    (('HULC', 'RATE', '50'), 'range', 'rate 50 Hz outside 0..10 Hz'),
    (('HULC', 'RATE', '2.0'), 'format', 'rate'),
    (('HULC', 'RATE', '2.'), 'format', 'rate'),
    (('HULA', 'RATE', '-1'), 'range', 'rate -1 Hz'),
    (('HULE', '9', 'who knows'), 'range', 'error code 9 outside 1..5'),
    (('HULE', '03', 'syntax'), 'format', 'error code'),
    (('HULX', '1'), 'format', "unknown hull sentence 'HULX'"),
])
def test_fields_not_written_as_the_spec_or_out_of_range_are_counted_by_kind(fields, kind, named):
    parser = hull.HullParser()
    assert parser.feed(encode_sentence(fields) + READING_EXAMPLE) == [
        hull.HullReading(101325.0, 21.5, 0.45, False)]
    assert parser.stats.error_counts() == {'garbage_bytes': 0, 'checksum': 0, 'framing': 0,
                                           'format': kind == 'format', 'range': kind == 'range'}
    assert named in parser.stats.last_error


@pytest.mark.parametrize('line', [b'$HULL,30000,-40.00,0.0,1*36\r\n',
                                  b'$HULL,110000,85.00,100.0,0*21\r\n'])
def test_range_limits_themselves_are_readings(line):
    parser = hull.HullParser()
    assert len(parser.feed(line)) == 1, parser.stats.last_error
