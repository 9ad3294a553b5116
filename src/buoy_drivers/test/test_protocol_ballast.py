"""Ballast-controller line protocol: example lines of the README, round trips, bad input."""
from buoy_drivers.protocols import ballast
from buoy_drivers.protocols.ascii_line import DeviceError, encode_sentence
import pytest

STATE_EXAMPLE = b'$BLST,120.0,200.0,5.00,01*12\r\n'
LIMITS_EXAMPLE = b'$BLSA,LIM,-500.0,500.0,10.00*56\r\n'
SET_EXAMPLE = b'$BLSC,SET,100.0*73\r\n'


def test_readme_examples():
    state, limits, command = ballast.BallastParser().feed(
        STATE_EXAMPLE + LIMITS_EXAMPLE + SET_EXAMPLE)
    assert state.volume == pytest.approx(120e-6) and state.flags == ballast.FLAG_MOVING
    assert limits == ballast.Limits(pytest.approx(-500e-6), pytest.approx(500e-6),
                                    pytest.approx(10e-6))
    assert command.target == pytest.approx(100e-6)
    assert ballast.encode(ballast.SetTarget(100e-6)) == SET_EXAMPLE


@pytest.mark.parametrize('message', [
    ballast.Stop(), ballast.Query(), ballast.QueryLimits(), ballast.SetRate(5.0),
    ballast.ClearFault(), ballast.RateAck(2.0), ballast.ClearAck(),
    DeviceError(5, 'fault flags 08 latched; send CLR'),
])
def test_round_trip_exact(message):
    assert ballast.BallastParser().feed(ballast.encode(message)) == [message]


def test_state_round_trip_at_wire_resolution():
    reading = ballast.BallastReading(-123.4e-6, -200.0e-6, -7.25e-6,
                                     ballast.FLAG_AT_MIN | ballast.FLAG_STALL)
    [decoded] = ballast.BallastParser().feed(ballast.encode(reading))
    assert decoded.volume == pytest.approx(reading.volume, abs=0.05e-6)
    assert decoded.flow_rate == pytest.approx(reading.flow_rate, abs=0.005e-6)
    assert decoded.flags == reading.flags and decoded.at_limit


def test_flags_out_of_range_and_unknown_word_are_named():
    parser = ballast.BallastParser()
    assert parser.feed(encode_sentence(('BLST', '1.0', '2.0', '3.00', 'FF'))) == []
    assert 'flags' in parser.stats.last_error and parser.stats.range_errors == 1
    assert parser.feed(encode_sentence(('BLSC', 'PUMP'))) == []
    assert 'PUMP' in parser.stats.last_error and parser.stats.format_errors == 1


@pytest.mark.parametrize('fields, kind, named', [
    (('BLST', '120', '200.0', '5.00', '01'), 'format', "volume '120'"),
    (('BLST', '120.0', '200.0', '5.0', '01'), 'format', 'flow'),
    (('BLST', '120.0', '200.0', '5.00', '1'), 'format', 'flags'),
    (('BLST', '120.0', '200.0', '5.00', '0a'), 'format', 'flags'),
    (('BLST', '120.0', '200.0', '5.00', '40'), 'range', 'flags 40'),
    (('BLST', '12000.0', '200.0', '5.00', '01'), 'range', 'volume 12000.0 mL outside'),
    (('BLST', '120.0', '-10000.1', '5.00', '01'), 'range', 'target -10000.1 mL'),
    (('BLST', '120.0', '200.0', '1500.00', '01'), 'range', 'flow 1500.00 mL/s'),
    (('BLST', '1_20.0', '200.0', '5.00', '01'), 'format', 'volume'),
    (('BLSA', 'LIM', '500.0', '-500.0', '10.00'), 'range', 'not below max volume'),
    (('BLSA', 'LIM', '-500.0', '500.0', '-1.00'), 'range', 'max flow -1.00 mL/s'),
    (('BLSC', 'SET', 'nan'), 'format', 'target'),
    (('BLSC', 'RATE', '25'), 'range', 'rate 25 Hz outside 0..20 Hz'),
    (('BLSE', '0', 'zero'), 'range', 'error code 0'),
])
def test_fields_not_written_as_the_spec_or_out_of_range_are_counted_by_kind(fields, kind, named):
    parser = ballast.BallastParser()
    [state] = parser.feed(encode_sentence(fields) + STATE_EXAMPLE)
    assert state.flags == ballast.FLAG_MOVING
    assert parser.stats.error_counts() == {'garbage_bytes': 0, 'checksum': 0, 'framing': 0,
                                           'format': kind == 'format', 'range': kind == 'range'}
    assert named in parser.stats.last_error


def test_the_fault_codes_are_the_ballast_state_constants():
    from buoy_msgs.msg import BallastState
    codes = {name: getattr(ballast, name) for name in dir(ballast) if name.startswith('FAULT_')}
    assert codes == {name: getattr(BallastState, name) for name in dir(BallastState)
                     if name.startswith('FAULT_')}


@pytest.mark.parametrize('flags, fault', [
    (0, ballast.FAULT_NONE), (ballast.FLAG_MOVING | ballast.FLAG_AT_MAX, ballast.FAULT_NONE),
    (ballast.FLAG_STALL, ballast.FAULT_STALL), (ballast.FLAG_SENSOR, ballast.FAULT_SENSOR),
    (ballast.FLAG_STALL | ballast.FLAG_OVERCURRENT | ballast.FLAG_SENSOR,
     ballast.FAULT_OVERCURRENT),
    (ballast.FLAG_STALL | ballast.FLAG_SENSOR, ballast.FAULT_STALL)])
def test_the_fault_of_the_flags_is_the_most_severe(flags, fault):
    assert ballast.fault_of(flags) == fault
