"""
Property-based fuzzing of every parser.

Random and mutated input never raises and leaves a trace in the counters; a valid
frame after the damage is still decoded; a field is accepted only as its specification
writes it and inside its range; lines over the limit and malformed checksums never pass.
"""
import math

from buoy_drivers.protocols import ballast, dynamixel, hull, keller, vn100
from buoy_drivers.protocols.ascii_line import encode_sentence, MAX_SENTENCE_LENGTH
from buoy_drivers.protocols.checksums import xor8
from hypothesis import given, HealthCheck, settings
from hypothesis import strategies as st
import pytest

YMR = vn100.YmrMeasurement(0.1, 0.2, 0.3, (1e-5,) * 3, (0.0, 0.0, -9.8), (0.0,) * 3)
VALID = {
    'keller': (lambda: keller.KellerParser(keller.ROLE_HOST, keller.P1_PAA_33X_30_BAR),
               keller.encode(keller.ReadChannelResponse(1, 1.5, 0))),
    'keller-device': (lambda: keller.KellerParser(keller.ROLE_DEVICE),
                      keller.encode(keller.ReadChannelRequest(1, 1))),
    'vn100': (vn100.Vn100Parser, vn100.encode(YMR)),
    'dynamixel': (dynamixel.DynamixelParser,
                  dynamixel.encode(dynamixel.StatusPacket(1, 0, b'\xa6\x00\x00\x00'))),
    'dynamixel-state': (lambda: dynamixel.DynamixelParser(read_block=(64, 72)),
                        dynamixel.encode(dynamixel.StatusPacket(1, 0, bytes([1]) + bytes(71)))),
    'hull': (hull.HullParser, hull.encode(hull.HullReading(101325.0, 20.0, 0.5, False))),
    'ballast': (ballast.BallastParser,
                ballast.encode(ballast.BallastReading(1e-4, 2e-4, 1e-6, 1))),
}
FUZZ = settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])

# Sentences whose every numeric field is a Number: (parser, header, fields, other fields).
NUMERIC_SENTENCES = {
    'hull': (hull.HullParser, 'HULL', (hull.PRESSURE, hull.TEMPERATURE, hull.HUMIDITY), ('0',)),
    'ballast': (ballast.BallastParser, 'BLST', (ballast.VOLUME, ballast.TARGET, ballast.FLOW),
                ('01',)),
    'ballast-limits': (ballast.BallastParser, 'BLSA,LIM',
                       (ballast.MIN_VOLUME, ballast.MAX_VOLUME, ballast.MAX_FLOW), ()),
    'vn100': (vn100.Vn100Parser, 'VNYMR', vn100.YMR_FIELDS, ()),
}


def _errors(parser) -> int:
    return sum(parser.stats.error_counts().values())


def _feed_in_chunks(parser, stream: bytes, chunk: int) -> list:
    out = []
    for start in range(0, len(stream), chunk):
        out += parser.feed(stream[start:start + chunk])
    return out


def _mutate(frame: bytes, data) -> bytes:
    mutated = bytearray(frame)
    for _ in range(data.draw(st.integers(1, 4))):
        kind = data.draw(st.sampled_from(['flip', 'drop', 'insert', 'cut']))
        position = data.draw(st.integers(0, max(0, len(mutated) - 1)))
        if kind == 'flip' and mutated:
            mutated[position] ^= data.draw(st.integers(1, 255))
        elif kind == 'drop' and mutated:
            del mutated[position]
        elif kind == 'insert':
            mutated.insert(position, data.draw(st.integers(0, 255)))
        else:
            del mutated[position:]
    return bytes(mutated)


@pytest.mark.parametrize('name', sorted(VALID))
@FUZZ
@given(garbage=st.binary(max_size=300), chunk=st.integers(1, 64))
def test_random_bytes_then_valid_frames(name, garbage, chunk):
    make, frame = VALID[name]
    parser = make()
    out = _feed_in_chunks(parser, garbage + frame + frame, chunk)   # 2nd copy: never eaten
    [reference] = make().feed(frame)
    assert reference in out
    assert parser.stats.frames == len(out)
    assert not garbage or _errors(parser) > 0 or len(out) > 2, 'garbage left no trace'


@pytest.mark.parametrize('name', sorted(VALID))
@FUZZ
@given(data=st.data())
def test_mutated_frames_never_raise_are_counted_and_resynchronise(name, data):
    make, frame = VALID[name]
    damaged = _mutate(frame, data)
    alone = make().feed(damaged)
    parser = make()
    out = parser.feed(damaged) + parser.feed(frame + frame)
    [reference] = make().feed(frame)
    assert out.count(reference) >= 1
    assert parser.stats.frames == len(out)
    if damaged and not alone:
        assert _errors(parser) > 0, f'{damaged!r} vanished without a count'


def _write_all(fields, chosen: int, value: float) -> tuple:
    texts = []
    for index, field in enumerate(fields):
        middle = (field.low + field.high) / 2
        if field.name == 'max volume':
            middle = field.high        # LIM needs min < max
        texts.append(field.write(value if index == chosen else middle))
    return tuple(texts)


@pytest.mark.parametrize('name', sorted(NUMERIC_SENTENCES))
@FUZZ
@given(data=st.data())
def test_a_value_is_published_only_inside_its_range(name, data):
    make, header, fields, rest = NUMERIC_SENTENCES[name]
    chosen = data.draw(st.integers(0, len(fields) - 1))
    field = fields[chosen]
    span = field.high - field.low
    value = data.draw(st.floats(field.low - 2 * span, field.high + 2 * span))
    texts = _write_all(fields, chosen, value)
    parser = make()
    out = parser.feed(encode_sentence(tuple(header.split(',')) + texts + rest))
    inside = field.low <= float(texts[chosen]) <= field.high
    if name == 'ballast-limits':
        inside = inside and float(texts[0]) < float(texts[1])   # LIM: min below max
    assert bool(out) == inside, parser.stats.last_error
    # a value too wide for the field's digits is a format error, any other one a range error
    assert parser.stats.range_errors + parser.stats.format_errors == (not inside)
    if not inside:
        assert field.name in parser.stats.last_error or 'min volume' in parser.stats.last_error


FIELD_TEXT = st.text(alphabet='0123456789+-._eEinfaINF ', max_size=12)


@pytest.mark.parametrize('name', sorted(NUMERIC_SENTENCES))
@FUZZ
@given(data=st.data())
def test_a_field_is_read_only_as_the_spec_writes_it(name, data):
    make, header, fields, rest = NUMERIC_SENTENCES[name]
    chosen = data.draw(st.integers(0, len(fields) - 1))
    field = fields[chosen]
    text = data.draw(FIELD_TEXT)
    texts = list(_write_all(fields, chosen, (field.low + field.high) / 2))
    texts[chosen] = text
    parser = make()
    out = parser.feed(encode_sentence(tuple(header.split(',')) + tuple(texts) + rest))
    if out:
        value = float(text)
        assert field.write(value) == text, f'{text!r} is not how the device writes {value}'
        assert field.low <= value <= field.high
    else:
        assert parser.stats.format_errors + parser.stats.range_errors == 1


@FUZZ
@given(value=st.floats(width=32))
def test_keller_readings_pass_only_inside_the_transmitter_range(value):
    parser = keller.KellerParser(keller.ROLE_HOST, keller.P1_PAA_33X_30_BAR)
    out = parser.feed(keller.encode(keller.ReadChannelResponse(1, value, 0)))
    inside = math.isfinite(value) and 0.0 <= value <= 30.0
    assert bool(out) == inside
    assert parser.stats.range_errors == (not inside)


@FUZZ
@given(length=st.integers(20, 3 * MAX_SENTENCE_LENGTH), chunk=st.integers(1, 300))
def test_lines_pass_only_up_to_the_length_limit(length, chunk):
    short = encode_sentence(('HULE', '3', ''))
    line = encode_sentence(('HULE', '3', 'x' * max(0, length - len(short))))
    reading = hull.encode(hull.HullReading(101325.0, 20.0, 0.5, False))
    parser = hull.HullParser()
    out = _feed_in_chunks(parser, line + reading, chunk)
    assert len(out) == (2 if len(line) <= MAX_SENTENCE_LENGTH else 1)
    assert out[-1] == hull.HullReading(101325.0, 20.0, 0.5, False)
    assert parser.stats.framing_errors == (len(line) > MAX_SENTENCE_LENGTH)


@FUZZ
@given(tail=st.one_of(
    st.sampled_from(['0F', '0f', 'F', '+F', ' F', 'F ', '00F', '0XF']),
    st.text(alphabet='0123456789ABCDEFabcdefX+- \t', max_size=5)))
def test_only_the_exact_checksum_field_passes(tail):
    body = b'HULC,RATE,0.01'          # checksum 0F: a letter, and a value below 0x10
    correct = '%02X' % xor8(body)
    assert correct == '0F'
    parser = hull.HullParser()
    out = parser.feed(b'$' + body + b'*' + tail.encode() + b'\r\n')
    assert bool(out) == (tail == correct)
    assert parser.stats.checksum_errors == (tail != correct)
