"""Hull-board emulator: stream, rate command, range errors, leak and truncate faults."""
from buoy_drivers.protocols import ascii_line, hull
from buoy_sim.emulators.hull_emulator import HullEmulator
from buoy_sim.emulators.values import HullTruth, ScriptedValues
import pytest


def collect(emulator, start, stop, step=0.01):
    parser, out, t = hull.HullParser(), [], start
    while t < stop - 1e-9:
        out += parser.feed(emulator.poll(t))
        t += step
    return out, parser


def test_stream_follows_a_scripted_truth():
    script = ScriptedValues(
        [(0.0, HullTruth(internal_pressure=90000.0)), (2.0, HullTruth(relative_humidity=0.8))]
    )
    emulator = HullEmulator(script, rate_hz=2.0, seed=1)
    readings, _ = collect(emulator, 0.0, 4.0)
    assert len(readings) == 8
    assert readings[0].internal_pressure == pytest.approx(90000.0, abs=50.0)
    assert readings[-1].relative_humidity == pytest.approx(0.8, abs=0.02)


def test_rate_command_and_out_of_range_refusal():
    emulator = HullEmulator(rate_hz=1.0)
    parser = hull.HullParser()
    assert parser.feed(emulator.feed(hull.encode(hull.SetRate(5.0)), 0.0)) == [hull.RateAck(5.0)]
    [error] = parser.feed(emulator.feed(hull.encode(hull.SetRate(50.0)), 0.0))
    assert error.code == ascii_line.ERROR_RANGE and '50' in error.reason
    assert emulator.rate_hz == 5.0
    [error] = parser.feed(emulator.feed(b'$HULC,BOOM*00\r\n', 0.0))
    assert error.code == ascii_line.ERROR_CHECKSUM
    [error] = parser.feed(emulator.feed(ascii_line.encode_sentence(('HULC', 'BOOM')), 0.0))
    assert error.code == ascii_line.ERROR_UNKNOWN


def test_leak_fault_for_a_duration():
    emulator = HullEmulator(rate_hz=1.0)
    emulator.inject('leak', duration=2.0, now=0.0)
    readings, _ = collect(emulator, 0.0, 4.0)
    assert [r.leak for r in readings] == [True, True, False, False]


def test_truncate_fault_gives_framing_errors_only():
    emulator = HullEmulator(rate_hz=10.0)
    emulator.inject('truncate', now=0.0)
    readings, parser = collect(emulator, 0.0, 1.0)
    assert readings == [] and parser.stats.framing_errors >= 9
