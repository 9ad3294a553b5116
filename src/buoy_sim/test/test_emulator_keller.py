"""Keller transmitter emulator: initialisation, readings, exceptions, faults."""
from buoy_drivers.protocols import keller
from buoy_sim.emulators.keller_emulator import KellerEmulator
from buoy_sim.emulators.values import PressureTruth
import pytest


def ask(emulator, request, now=0.0):
    return keller.KellerParser(keller.ROLE_HOST).feed(emulator.feed(keller.encode(request), now))


def test_requires_initialisation_then_reads_pressure_and_temperature():
    emulator = KellerEmulator(lambda now: PressureTruth(2.0e5, 12.5), noise=0.0, seed=1)
    assert ask(emulator, keller.ReadChannelRequest(1, keller.CHANNEL_P1)) == [
        keller.ExceptionResponse(1, keller.FUNC_READ_CHANNEL_FLOAT, keller.EXC_NOT_INITIALISED)]
    [init] = ask(emulator, keller.InitialiseRequest(250))
    assert (init.device_class, init.status) == (5, 0)
    assert ask(emulator, keller.InitialiseRequest(1))[0].status == 1
    [p1] = ask(emulator, keller.ReadChannelRequest(1, keller.CHANNEL_P1))
    assert p1.value * keller.PASCAL_PER_BAR == pytest.approx(2.0e5, abs=60.0) and p1.status == 0
    [tob1] = ask(emulator, keller.ReadChannelRequest(1, keller.CHANNEL_TOB1))
    assert tob1.value == pytest.approx(12.5, abs=0.05)


def test_noise_is_seeded_and_quantised():
    readings = []
    for _ in range(2):
        emulator = KellerEmulator(lambda now: PressureTruth(1.5e5), noise=200.0, seed=7)
        ask(emulator, keller.InitialiseRequest(1))
        readings.append(
            [ask(emulator, keller.ReadChannelRequest(1, 1))[0].value for _ in range(5)]
        )
    assert readings[0] == readings[1] and len(set(readings[0])) > 1
    steps = [round(v * keller.PASCAL_PER_BAR / 60.0, 3) for v in readings[0]]
    assert all(abs(s - round(s)) < 1e-2 for s in steps)


def test_bad_channel_other_address_and_over_range():
    emulator = KellerEmulator(lambda now: PressureTruth(40e5), noise=0.0)
    ask(emulator, keller.InitialiseRequest(1))
    assert ask(emulator, keller.ReadChannelRequest(1, 9))[0].code == keller.EXC_BAD_PARAMETER
    assert ask(emulator, keller.ReadChannelRequest(2, 1)) == []
    over = ask(emulator, keller.ReadChannelRequest(1, keller.CHANNEL_P1))[0]
    assert over.channel_error(keller.CHANNEL_P1)


def test_unplug_power_cycles_and_silence_answers_nothing():
    emulator = KellerEmulator()
    ask(emulator, keller.InitialiseRequest(1))
    emulator.inject('silence', duration=1.0, now=0.0)
    assert ask(emulator, keller.InitialiseRequest(1), now=0.5) == []
    assert ask(emulator, keller.InitialiseRequest(1), now=1.5)[0].status == 1
    emulator.inject('unplug', duration=1.0, now=2.0)
    assert emulator.unplugged
    emulator.poll(3.5)
    assert ask(emulator, keller.InitialiseRequest(1), now=3.5)[0].status == 0


def test_device_specific_fault_refused_with_its_name():
    with pytest.raises(ValueError, match="depth does not support fault 'leak'"):
        KellerEmulator().inject('leak')
