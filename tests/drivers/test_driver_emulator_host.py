"""
The device_emulators node (buoy_sim) with a driver on its pty: scripted motion, inject_fault.

Clean exit.
"""

import math
import os

from buoy_drivers.diagnostics import OK, STALE
from buoy_msgs.msg import Depth
from buoy_msgs.srv import InjectFault
import pytest

DEVICES = ('depth', 'imu', 'hull', 'wing', 'ballast')


@pytest.mark.slow
def test_emulator_host_serves_a_driver_takes_faults_and_removes_its_ptys(
    tmp_path, processes, python, driver, listen, diagnostics, started, spin, wait_level, ros_node,
    call_service
):
    device_dir = tmp_path / 'devices'
    host = processes.start(
        [
            python,
            '-m',
            'buoy_bringup.executables',
            'buoy_sim',
            'device_emulators',
            '--ros-args',
            '-p',
            f'device_dir:={device_dir}',
            '-p',
            'max_depth:=2.0',
            '-p',
            'period:=4.0',
        ],
        name='device_emulators',
    )
    assert (
        spin(
            lambda: all(os.path.islink(device_dir / name) for name in DEVICES)
            or host.poll() is not None,
            timeout=20.0,
        )
        and host.poll() is None
    ), processes.output(host)
    assert all(os.readlink(device_dir / name).startswith('/dev/pts/') for name in DEVICES)

    depth_driver = driver(
        'depth_driver', port=str(device_dir / 'depth'), rate_hz=20.0, timeout=0.5, warn_hold=0.5
    )
    depth = listen(Depth, 'depth')
    watch = diagnostics('depth_driver')
    started(depth_driver, depth)
    assert spin(
        lambda: max(m.depth for m in depth.messages) - min(m.depth for m in depth.messages) > 0.5,
        timeout=4.0,
    ), 'the scripted dive makes the depth change'
    assert all(-0.05 < m.depth < 2.05 for m in depth.messages)

    client = ros_node.create_client(InjectFault, 'inject_fault')

    def inject(**fields):
        reply = call_service(ros_node, client, InjectFault.Request(**fields), timeout=20.0)
        assert reply is not None, 'inject_fault did not answer'
        return reply

    reply = inject(device='depth', fault='silence', duration=1.5)
    assert reply.success, reply.message
    assert reply.message == 'depth: silence for 1.5 s'
    wait_level(watch, STALE)
    wait_level(watch, OK, timeout=6.0)

    refused = inject(device='sonar', fault='silence')
    assert not refused.success and "unknown device 'sonar'" in refused.message
    refused = inject(device='depth', fault='overload')
    assert not refused.success and "does not support fault 'overload'" in refused.message

    assert processes.stop(host) == 0
    assert not any(
        os.path.lexists(device_dir / name) for name in DEVICES
    ), 'every pty link removed'
    assert depth_driver.poll() is None, 'the driver outlives its device'


def test_dive_profile_dives_nose_down_and_climbs_nose_up():
    from buoy_drivers.conversions import STANDARD_GRAVITY
    from buoy_sim.device_rack import DiveProfile
    profile = DiveProfile(max_depth=4.0, period=100.0)
    assert profile.depth(0.0) == 0.0
    assert profile.depth(50.0) == pytest.approx(4.0)
    assert profile.depth(100.0) == pytest.approx(0.0, abs=1e-12)
    assert profile.pressure(50.0).pressure == pytest.approx(
        101325.0 + 1025.0 * STANDARD_GRAVITY * 4.0
    )
    diving, climbing = profile.imu(25.0), profile.imu(75.0)
    assert (
        diving.pitch < 0 < climbing.pitch
    ), 'NED pitch: nose-down while diving, nose-up while climbing'
    force = diving.specific_force
    assert math.hypot(*force) == pytest.approx(STANDARD_GRAVITY)
    assert (
        force[0] < 0 and force[2] < 0
    ), 'nose-down: gravity pulls forward, specific force points back and up'
    with pytest.raises(ValueError, match='period > 0'):
        DiveProfile(period=0.0)


def test_device_rack_links_every_device_and_removes_them(tmp_path):
    from buoy_sim.device_rack import DeviceRack
    with DeviceRack(str(tmp_path / 'devices')) as rack:
        assert sorted(os.listdir(tmp_path / 'devices')) == sorted(DEVICES)
        assert rack.inject('wing', 'overload', 2.0) == 'wing: overload for 2 s'
        assert rack.emulators['wing'].hardware_error
        with pytest.raises(ValueError, match="unknown device 'sonar'"):
            rack.inject('sonar', 'silence')
    assert os.listdir(tmp_path / 'devices') == []


def test_device_rack_refuses_to_replace_a_file(tmp_path):
    from buoy_sim.device_rack import DeviceRack
    (tmp_path / 'imu').write_text('not a link')
    with pytest.raises(FileExistsError, match='imu exists and is not a device link'):
        DeviceRack(str(tmp_path)).start()
    assert not any(
        os.path.lexists(tmp_path / name) for name in ('depth', 'hull', 'wing', 'ballast')
    )
