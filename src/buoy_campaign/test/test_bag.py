"""A run's bag: the truth resampled, or with the run's readings the sensors as they read."""
from buoy_campaign.bag import write_run_bag
from buoy_campaign.engine import RunSpec
from buoy_log.decode import Decoders
from buoy_log.reader import BagReader
import numpy as np
import pytest


@pytest.fixture(scope='module')
def held(example, flown):
    """Fly a minute of hold_at_depth.yaml, keeping its trajectory and readings."""
    return flown(RunSpec(example('hold_at_depth.yaml'), seed=2, time_limit=60.0,
                         keep_trajectory=True, keep_readings=True))


def decoded(path, topic):
    """Return [(log time s, header stamp s, message)] of one topic of a bag."""
    reader = BagReader(path)
    topics, _, definitions = reader.topics()
    decoders = Decoders(definitions)
    out = []
    for message in reader.messages():
        if message.topic == topic:
            value = decoders.decode(topics[topic].type, message.data)
            out.append((message.log_time * 1e-9,
                        value.header.stamp.sec + value.header.stamp.nanosec * 1e-9, value))
    return out


def test_the_readings_are_kept_at_the_drivers_rates(held):
    devices = [device for _, device, _ in held.readings]
    assert {'depth', 'imu', 'wing', 'ballast', 'hull'} <= set(devices)
    depth_times = np.array([t for t, device, _ in held.readings if device == 'depth'])
    assert np.allclose(np.diff(depth_times), 0.1, atol=0.011)      # 10 Hz, on plant steps
    imu_times = [t for t, device, _ in held.readings if device == 'imu']
    assert len(imu_times) == len(set(imu_times))


def test_with_the_readings_the_measured_topics_carry_them_up_to_the_cut(held, tmp_path):
    bag = tmp_path / 'bag'
    write_run_bag(bag, held.trajectory, held.events, 'hold', readings=held.readings,
                  until=30.0)
    kept = [(t, values) for t, device, values in held.readings if device == 'depth'
            and t <= 30.0]
    depth = decoded(bag, '/depth')
    assert [round(stamp, 6) for _, stamp, _ in depth] == [round(t, 6) for t, _ in kept]
    assert [m.depth for _, _, m in depth] == [values[0] for _, values in kept]
    imu = [(t, values) for t, device, values in held.readings if device == 'imu' and t <= 30.0]
    rates = [m.angular_velocity.y for _, _, m in decoded(bag, '/imu/data')]
    assert rates == pytest.approx([values[1] for _, values in imu], abs=1e-12)
    ballast = decoded(bag, '/ballast/state')
    assert all(np.isfinite(m.target_volume) for _, _, m in ballast)
    everything = BagReader(bag)
    assert max(m.log_time for m in everything.messages()) <= 30e9


def test_without_readings_the_measured_topics_are_the_truth_resampled(held, tmp_path):
    bag = tmp_path / 'bag'
    write_run_bag(bag, held.trajectory, held.events, 'hold')
    depth = decoded(bag, '/depth')
    trajectory = held.trajectory
    times = np.array([t for t, _, _ in depth])
    assert np.allclose([m.depth for _, _, m in depth],
                       np.interp(times, trajectory['time'], trajectory['depth']))
    plant = decoded(bag, '/plant/state')
    assert np.isfinite([m.w for _, _, m in plant]).all()
