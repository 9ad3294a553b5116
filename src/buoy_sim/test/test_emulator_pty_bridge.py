"""Pty bridge with pyserial on the real symlink: answers, streaming, unplug and replug."""
import os
import time

from buoy_drivers.protocols import dynamixel as dxl
from buoy_drivers.protocols import hull
from buoy_sim.emulators import pty_bridge
from buoy_sim.emulators.dynamixel_emulator import DynamixelEmulator
from buoy_sim.emulators.hull_emulator import HullEmulator
from buoy_sim.emulators.pty_bridge import PtyBridge
import pytest
import serial


def read_frames(port, parser, count, timeout=2.0):
    """
    Return the first ``count`` frames read within ``timeout`` (fewer if they do not come).

    A starved emulator thread sends the frames due meanwhile in one burst, so a read may
    hold more than ``count``.
    """
    out, deadline = [], time.monotonic() + timeout
    while len(out) < count and time.monotonic() < deadline:
        out += parser.feed(port.read(port.in_waiting or 1))
    return out[:count]


def test_request_answer_unplug_and_replug(tmp_path):
    link = tmp_path / 'wing'
    with PtyBridge(DynamixelEmulator(), str(link)) as bridge:
        assert os.path.islink(link) and bridge.device_path.startswith('/dev/')
        with serial.serial_for_url(str(link), baudrate=57600, timeout=0.2) as port:
            port.write(dxl.encode(dxl.ping(1)))
            assert read_frames(port, dxl.DynamixelParser(), 1)[0].dxl_id == 1
            bridge.unplug()
            assert not os.path.lexists(link) and not bridge.plugged
            with pytest.raises(serial.SerialException):
                port.read(1)
        bridge.replug()
        assert os.path.islink(link)
        with serial.serial_for_url(str(link), timeout=0.2) as port:
            port.write(dxl.encode(dxl.ping(1)))
            assert read_frames(port, dxl.DynamixelParser(), 1)[0].dxl_id == 1
    assert not os.path.lexists(link)


def test_streaming_and_unplug_fault_with_duration(tmp_path, wait_until):
    link = tmp_path / 'hull'
    with PtyBridge(HullEmulator(rate_hz=10.0), str(link)) as bridge:
        with serial.Serial(str(link), timeout=0.1) as port:
            assert len(read_frames(port, hull.HullParser(), 5, timeout=2.0)) == 5
        bridge.inject('unplug', duration=0.3)
        assert wait_until(
            lambda: not os.path.lexists(link), timeout=5.0
        ), 'unplugged: the link goes'
        assert wait_until(
            lambda: os.path.islink(link), timeout=5.0
        ), 'the fault ends: the link is back'
        with serial.Serial(str(link), timeout=0.1) as port:
            assert len(read_frames(port, hull.HullParser(), 2, timeout=2.0)) == 2


def test_missing_directory_is_named(tmp_path):
    with pytest.raises(FileNotFoundError, match='directory'):
        PtyBridge(HullEmulator(), str(tmp_path / 'nope' / 'hull')).start()


def test_an_idle_bridge_wakes_when_a_fault_ends(tmp_path, wait_until, monkeypatch):
    monkeypatch.setattr(pty_bridge, 'IDLE_WAIT', 3600.0)    # only what is due wakes it
    link = tmp_path / 'wing'
    with PtyBridge(DynamixelEmulator(), str(link)) as bridge:
        bridge.inject('unplug', duration=0.3)
        assert wait_until(lambda: not os.path.lexists(link), timeout=5.0)
        assert wait_until(lambda: os.path.islink(link), timeout=5.0), \
            'the fault ends: the link is back'
        with serial.serial_for_url(str(link), baudrate=57600, timeout=0.2) as port:
            port.write(dxl.encode(dxl.ping(1)))
            assert read_frames(port, dxl.DynamixelParser(), 1)[0].dxl_id == 1
