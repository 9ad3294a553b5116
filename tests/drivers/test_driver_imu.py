"""
imu_driver against the VN-100 emulator on a real pty: REP 103 signs, REP 145 covariances.

Faults. One smoke test runs the driver executable over DDS; the others run the driver node
in the test process.
"""

import math

from buoy_drivers.conversions import euler_zyx_from_quaternion
from buoy_drivers.diagnostics import ERROR, OK, WARN
from buoy_drivers.imu_driver import ImuDriver
import pytest
from sensor_msgs.msg import Imu

G = 9.80665
NOSE_DOWN = math.radians(20.0)
PARAMETERS = {'timeout': 0.5, 'warn_hold': 0.3, 'orientation_stddev': 0.02,
              'angular_velocity_stddev': 0.002, 'linear_acceleration_stddev': 0.05}


class Truth:
    """What the emulated sensor measures; a test changes it while the driver runs."""

    def __init__(self):
        from buoy_sim.emulators.values import ImuTruth
        self.value = ImuTruth()

    def __call__(self, now):
        return self.value


@pytest.fixture
def vn100(bridge):
    from buoy_sim.emulators.vn100_emulator import Vn100Emulator
    truth = Truth()
    emulator = Vn100Emulator(values=truth, rate_hz=40)
    return bridge(emulator, 'imu'), emulator, truth


@pytest.fixture
def imu_setup(vn100, local_driver, listen):
    device, emulator, truth = vn100
    imu = listen(Imu, 'imu/data')
    node, status = local_driver(ImuDriver, imu, port=device.link_path, rate_hz=100.0,
                                **PARAMETERS)
    return device, emulator, truth, imu, status


def mean(values):
    values = list(values)
    return sum(values) / len(values)


def pitch_of(message):
    orientation = message.orientation
    return euler_zyx_from_quaternion(
        (orientation.w, orientation.x, orientation.y, orientation.z))[1]


def nose_down_truth():
    from buoy_sim.emulators.values import ImuTruth
    return ImuTruth(pitch=-NOSE_DOWN, angular_rate=(0.0, -0.1, 0.0),
                    specific_force=(-G * math.sin(NOSE_DOWN), 0.0, -G * math.cos(NOSE_DOWN)))


def after_the_change(imu, spin, count):
    """
    Return ``count`` messages that all measure the nose-down truth.

    Messages already on their way when the truth changed are skipped: the first one
    pitched more than half-way down starts the run.
    """
    def first_changed():
        return next((i for i, m in enumerate(imu.messages) if pitch_of(m) > NOSE_DOWN / 2), None)
    assert spin(lambda: first_changed() is not None), 'no message reflects the new attitude'
    start = first_changed()
    assert spin(lambda: len(imu) >= start + count)
    return imu.messages[start:start + count]


def check_level_at_rest(imu):
    """Gravity is +z in FLU, facing north is yaw +90 deg in ENU, level is zero pitch and roll."""
    recent = imu.messages[-10:]
    assert mean(m.linear_acceleration.z for m in recent) == pytest.approx(G, abs=0.05)
    assert mean(m.linear_acceleration.x for m in recent) == pytest.approx(0.0, abs=0.05)
    yaw, pitch, roll = euler_zyx_from_quaternion(
        (imu.last.orientation.w, imu.last.orientation.x, imu.last.orientation.y,
         imu.last.orientation.z))
    assert yaw == pytest.approx(math.pi / 2, abs=0.05), 'facing north is yaw +90 deg in ENU'
    assert pitch == pytest.approx(0.0, abs=0.01) and roll == pytest.approx(0.0, abs=0.01)
    assert imu.last.header.frame_id == 'imu_link'


def check_nose_down(messages):
    """Nose-down is a positive pitch about FLU y, gravity leans to -x."""
    assert mean(pitch_of(m) for m in messages) == pytest.approx(NOSE_DOWN, abs=0.01)
    assert mean(m.angular_velocity.y for m in messages) == pytest.approx(0.1, abs=0.01), \
        'pitching nose-down is a positive rate about FLU y'
    assert mean(m.linear_acceleration.x for m in messages) == pytest.approx(
        -G * math.sin(NOSE_DOWN), abs=0.05)
    assert mean(m.linear_acceleration.z for m in messages) == pytest.approx(
        G * math.cos(NOSE_DOWN), abs=0.05)


@pytest.mark.slow
def test_smoke_over_dds_signs_diagnostics_and_garbage(
        vn100, driver, listen, diagnostics, started, spin, wait_level):
    device, emulator, truth = vn100
    process = driver('imu_driver', port=device.link_path, rate_hz=20.0, **PARAMETERS)
    imu = listen(Imu, 'imu/data')
    watch = diagnostics('imu_driver')
    started(process, imu)
    assert spin(lambda: len(imu) >= 10)
    check_level_at_rest(imu)
    wait_level(watch, OK)
    truth.value = nose_down_truth()
    check_nose_down(after_the_change(imu, spin, 8))
    device.inject('garbage', duration=0.5, value=20)
    wait_level(watch, WARN)
    wait_level(watch, OK, timeout=6.0)
    assert process.poll() is None


def test_level_at_rest_gravity_is_up_and_covariances_follow_parameters(
        imu_setup, spin, wait_level):
    _, emulator, _, imu, status = imu_setup
    assert spin(lambda: emulator.rate_hz == 100), 'the driver sets the output rate to rate_hz'
    assert spin(lambda: len(imu) >= 20)
    check_level_at_rest(imu)
    assert list(imu.last.orientation_covariance) == pytest.approx(
        [4e-4, 0, 0, 0, 4e-4, 0, 0, 0, 4e-4])
    assert list(imu.last.angular_velocity_covariance) == pytest.approx(
        [4e-6, 0, 0, 0, 4e-6, 0, 0, 0, 4e-6])
    assert list(imu.last.linear_acceleration_covariance) == pytest.approx(
        [2.5e-3, 0, 0, 0, 2.5e-3, 0, 0, 0, 2.5e-3])
    stamps = [(m.header.stamp.sec, m.header.stamp.nanosec) for m in imu.messages]   # exact
    assert all(later > earlier for earlier, later in zip(stamps, stamps[1:])), 'stamps increase'
    wait_level(status, OK)
    assert float(status.value('frame_rate_hz')) > 0.0, 'diagnostics report the frame rate'


def test_nose_down_pitch_is_positive_about_flu_y(imu_setup, spin):
    _, _, truth, imu, _ = imu_setup
    assert spin(lambda: len(imu) >= 3)
    truth.value = nose_down_truth()
    check_nose_down(after_the_change(imu, spin, 8))


def test_streaming_device_survives_garbage_and_unplug(imu_setup, spin, wait_level):
    device, _, _, imu, status = imu_setup
    assert spin(lambda: len(imu) >= 3)
    device.inject('garbage', duration=0.5, value=20)
    wait_level(status, WARN)
    assert int(status.value('errors_garbage_bytes')) > 0
    count = len(imu)
    assert spin(lambda: len(imu) > count + 5), 'sentences behind the garbage still arrive'
    device.unplug()
    wait_level(status, ERROR)
    count = len(imu)
    device.replug()
    assert spin(lambda: len(imu) > count, timeout=5.0), 'data flows again after the replug'
    wait_level(status, OK, timeout=6.0)
