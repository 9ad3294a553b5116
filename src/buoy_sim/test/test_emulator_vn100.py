"""VN-100 emulator: streaming at the configured rate, register access, errors, faults."""
import math

from buoy_drivers.protocols import vn100
from buoy_drivers.protocols.ascii_line import encode_sentence
from buoy_sim.emulators.device import MAX_LATE_FRAMES
from buoy_sim.emulators.values import ImuTruth
from buoy_sim.emulators.vn100_emulator import Vn100Emulator
import pytest


def stream(emulator, seconds, step=0.001, start=0.0):
    parser, out, t = vn100.Vn100Parser(), [], start
    while t < start + seconds - 1e-9:
        out += parser.feed(emulator.poll(t))
        t += step
    return out, parser


def test_streams_at_configured_rate_with_truth():
    truth = ImuTruth(pitch=math.radians(10.0), angular_rate=(0.0, 0.05, 0.0))
    emulator = Vn100Emulator(lambda now: truth, rate_hz=40, seed=3)
    samples, parser = stream(emulator, 1.0)
    assert len(samples) == 40 and parser.stats.checksum_errors == 0
    mean_pitch = sum(s.pitch for s in samples) / len(samples)
    assert mean_pitch == pytest.approx(truth.pitch, abs=math.radians(0.05))
    assert samples[0].acceleration[2] == pytest.approx(-9.80665, abs=0.05)


def test_a_late_poll_sends_the_frames_due_meanwhile_up_to_a_limit():
    emulator = Vn100Emulator(rate_hz=50, seed=1)
    parser = vn100.Vn100Parser()
    assert len(parser.feed(emulator.poll(0.0))) == 1
    # 0.1 s late: the frames due at 0.02, 0.04, ... 0.1 s, each with its own noise.
    late = parser.feed(emulator.poll(0.1))
    assert len(late) == 5 and len({sample.pitch for sample in late}) == 5
    assert parser.feed(emulator.poll(0.105)) == []          # the next is due at 0.12 s
    # A gap of 2 s (100 frames) sends MAX_LATE_FRAMES and keeps the rate afterwards.
    assert len(parser.feed(emulator.poll(2.1))) == MAX_LATE_FRAMES
    assert len(parser.feed(emulator.poll(2.12))) == 1
    assert parser.stats.checksum_errors == 0


def test_rate_and_output_type_register_writes():
    emulator = Vn100Emulator(rate_hz=40)
    reply = vn100.Vn100Parser().feed(emulator.feed(b'$VNWRG,07,10*XX\r\n', 0.0))
    assert reply == [vn100.RegisterReply('WRG', 7, ('10',))]
    assert len(stream(emulator, 1.0)[0]) == 10
    assert vn100.Vn100Parser().feed(
        emulator.feed(vn100.encode(vn100.WriteRegister(6, ('0',))), 1.0)
    ) == [vn100.RegisterReply('WRG', 6, ('0',))]
    assert stream(emulator, 1.0, start=1.0)[0] == []
    assert vn100.Vn100Parser().feed(emulator.feed(vn100.encode(vn100.ReadRegister(7)), 2.0)) == [
        vn100.RegisterReply('RRG', 7, ('10',))]


@pytest.mark.parametrize('command, code', [
    (b'$VNWRG,07,33*XX\r\n', vn100.ERR_INVALID_PARAMETER),
    (b'$VNWRG,07*XX\r\n', vn100.ERR_NOT_ENOUGH_PARAMETERS),
    (b'$VNWRG,07,10,1*XX\r\n', vn100.ERR_TOO_MANY_PARAMETERS),
    (b'$VNRRG,99*XX\r\n', vn100.ERR_INVALID_REGISTER),
    (b'$VNWRG,27,0*XX\r\n', vn100.ERR_UNAUTHORIZED_ACCESS),
    (b'$VNFOO,1*XX\r\n', vn100.ERR_INVALID_COMMAND),
    (b'$VNRRG,07*00\r\n', vn100.ERR_INVALID_CHECKSUM),
])
def test_errors_are_answered_with_vnerr(command, code):
    emulator = Vn100Emulator()
    emulator.inject('silence')      # only the answer, no stream
    emulator.inject('clear')
    assert vn100.Vn100Parser().feed(emulator.feed(command, 0.0)) == [vn100.ErrorReply(code)]


def test_corrupt_checksum_and_garbage_faults():
    emulator = Vn100Emulator(rate_hz=100, seed=5)
    emulator.inject('corrupt_checksum', duration=0.5, now=0.0)
    samples, parser = stream(emulator, 1.0)
    assert parser.stats.checksum_errors == 50 and len(samples) == 50
    emulator.inject('garbage', value=20, now=1.0)
    samples, parser = stream(emulator, 0.5, start=1.0)
    assert len(samples) >= 45 and parser.stats.bytes_discarded >= 45 * 10


def test_read_register_27_answers_a_measurement():
    emulator = Vn100Emulator(lambda now: ImuTruth(yaw=1.0))
    [reply] = vn100.Vn100Parser().feed(emulator.feed(encode_sentence(('VNRRG', '27')), 0.0))
    assert vn100.YmrMeasurement.from_values(reply.values).yaw == pytest.approx(1.0, abs=0.02)


def test_invalid_construction_rate():
    with pytest.raises(ValueError, match='output rate'):
        Vn100Emulator(rate_hz=33)


def test_freeze_repeats_the_last_sample_at_the_rate_until_it_ends():
    truth = ImuTruth(pitch=math.radians(10.0), angular_rate=(0.0, 0.05, 0.0))
    emulator = Vn100Emulator(lambda now: truth, rate_hz=40, seed=7)
    live, _ = stream(emulator, 0.5)
    assert len(set(live)) == len(live)              # noise: no two samples alike
    emulator.inject('freeze', duration=1.0, now=0.5)
    frozen, _ = stream(emulator, 1.0, start=0.5)
    assert len(frozen) == 40 and set(frozen) == {live[-1]}
    after, _ = stream(emulator, 0.5, start=1.5)
    assert len(set(after)) == len(after) and live[-1] not in after
