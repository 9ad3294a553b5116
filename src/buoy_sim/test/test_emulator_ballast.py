"""Ballast emulator: pump dynamics, limits refused (never clipped), stall fault and recovery."""
from buoy_drivers.protocols import ascii_line, ballast
from buoy_sim.emulators.ballast_emulator import BallastEmulator
import pytest


def command(emulator, message, now):
    return ballast.BallastParser().feed(emulator.feed(ballast.encode(message), now))


def test_drives_to_target_at_max_flow():
    emulator = BallastEmulator(rate_hz=0.0, volume_noise=0.0)
    assert command(emulator, ballast.SetTarget(100e-6), 0.0) == [
        ballast.TargetAck('SET', pytest.approx(100e-6))
    ]
    emulator.poll(5.0)
    [state] = command(emulator, ballast.Query(), 5.0)
    assert state.volume == pytest.approx(50e-6, abs=0.1e-6)
    assert state.flow_rate == pytest.approx(10e-6) and state.flags & ballast.FLAG_MOVING
    emulator.poll(20.0)
    [state] = command(emulator, ballast.Query(), 20.0)
    assert state.volume == pytest.approx(100e-6, abs=0.1e-6) and state.flags == 0


def test_beyond_tank_is_refused_with_reason():
    emulator = BallastEmulator()
    [error] = command(emulator, ballast.SetTarget(900e-6), 0.0)
    assert error.code == ascii_line.ERROR_RANGE and '900.0 mL' in error.reason
    assert emulator.pump.target == 0.0
    assert command(emulator, ballast.QueryLimits(), 0.0) == [ballast.Limits(
        pytest.approx(-500e-6), pytest.approx(500e-6), pytest.approx(10e-6))]


def test_at_limit_flag():
    emulator = BallastEmulator(rate_hz=0.0, volume_noise=0.0)
    command(emulator, ballast.SetTarget(-500e-6), 0.0)
    emulator.poll(60.0)
    [state] = command(emulator, ballast.Query(), 60.0)
    assert state.flags & ballast.FLAG_AT_MIN and state.at_limit


def test_stall_latches_refuses_set_until_cleared():
    emulator = BallastEmulator(rate_hz=0.0)
    emulator.inject('stall', duration=2.0, now=0.0)
    command(emulator, ballast.SetTarget(100e-6), 0.0)
    for t in (0.2, 0.4, 0.6, 0.8):
        emulator.poll(t)
    [state] = command(emulator, ballast.Query(), 1.0)
    assert state.flags & ballast.FLAG_STALL and state.flow_rate == 0.0
    [error] = command(emulator, ballast.SetTarget(50e-6), 1.0)
    assert error.code == ascii_line.ERROR_FAULT
    assert (
        command(emulator, ballast.ClearFault(), 1.0)[0].code == ascii_line.ERROR_FAULT
    )  # still jammed
    assert command(emulator, ballast.ClearFault(), 2.5) == [ballast.ClearAck()]
    assert command(emulator, ballast.SetTarget(50e-6), 2.5)[0] == ballast.TargetAck(
        'SET', pytest.approx(50e-6)
    )
