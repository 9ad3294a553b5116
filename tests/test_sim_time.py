"""Simulation time: the plant's /clock at a speed factor, timers and the recorder on it, replay."""
import math
import statistics
import time

from buoy_msgs.msg import PlantState
from diagnostic_msgs.msg import DiagnosticArray
import pytest
from rclpy.parameter import Parameter
from rosbags.highlevel import AnyReader
from rosgraph_msgs.msg import Clock
from std_msgs.msg import String

pytestmark = pytest.mark.slow
SPEED = 4.0
STEP = 0.01                  # s, the plant's dt at its default step_rate of 100 Hz
CLOCK_PERIOD = 0.02          # s of simulation time: ceil(SPEED * 100 Hz / clock_rate 200 Hz)
CLOCK_PERIOD_NS = 20_000_000
MAX_LAG = 0.1                # s of wall time, the plant's default max_lag
DELIVERY = 0.25              # wall s: a generous bound on DDS + executor delay on 2 loaded cores
TIMER_PERIOD = 0.5           # s of simulation time


def seconds(stamp):
    return stamp.sec + stamp.nanosec * 1e-9


def nanoseconds(stamp):
    return stamp.sec * 1_000_000_000 + stamp.nanosec


def start_plant(processes, python, devices, **parameters):
    args = [python, '-m', 'buoy_bringup.executables', 'buoy_sim', 'plant', '--ros-args',
            '-p', f'device_dir:={devices}', '-p', f'speed:={SPEED}']
    for name, value in parameters.items():
        args += ['-p', f'{name}:={value}']
    return processes.start(args, name='plant')


def test_clock_runs_at_the_speed_factor_and_sim_time_timers_follow_it(
        tmp_path, processes, python, ros_node, wait_until):
    plant = start_plant(processes, python, tmp_path / 'devices')
    ros_node.set_parameters([Parameter('use_sim_time', value=True)])
    ticks, timer_times, plant_status = [], [], []
    ros_node.create_subscription(
        Clock, '/clock', lambda m: ticks.append((time.monotonic(), nanoseconds(m.clock))), 100)
    ros_node.create_subscription(
        DiagnosticArray, '/diagnostics',
        lambda array: plant_status.extend(s for s in array.status if s.name == 'plant'), 10)
    assert wait_until(lambda: len(ticks) > 10 or plant.poll() is not None, timeout=30,
                      spin=ros_node), processes.output(plant)
    ros_node.create_timer(
        TIMER_PERIOD, lambda: timer_times.append(ros_node.get_clock().now().nanoseconds * 1e-9))
    first = len(ticks) - 1
    assert wait_until(lambda: ticks[-1][1] - ticks[first][1] > 24e9 and len(plant_status) > 2,
                      timeout=60, spin=ros_node), (ticks[-1], processes.output(plant)[-2000:])

    window = [(wall, sim * 1e-9) for wall, sim in ticks[first:]]
    times = [sim for _, sim in ticks[first:]]
    increments = [b - a for a, b in zip(times, times[1:])]
    # Never backwards, never a jump: every message is whole clock periods after the last
    # (more than one only if the test's reader dropped one), and almost all are one period.
    assert all(step > 0 and step % CLOCK_PERIOD_NS == 0 for step in increments)
    assert statistics.median(increments) == CLOCK_PERIOD_NS
    # The rate: the plant never runs ahead of speed x wall time and lags by at most max_lag
    # (plus the steps it reports as given up); receipt adds up to DELIVERY at either end.
    (wall_0, sim_0), (wall_1, sim_1) = window[0], window[-1]
    span = wall_1 - wall_0
    values = {kv.key: kv.value for kv in plant_status[-1].values}
    missed = int(values['missed_steps'])
    assert sim_1 - sim_0 <= SPEED * (span + DELIVERY)
    assert sim_1 - sim_0 >= SPEED * (span - DELIVERY - MAX_LAG) - missed * STEP
    # A timer on simulation time fires once every TIMER_PERIOD of it, not of wall time.
    covered = timer_times[-1] - timer_times[0]
    assert covered > 20.0 and abs((len(timer_times) - 1) - covered / TIMER_PERIOD) <= 1
    assert all(0.5 * TIMER_PERIOD < b - a < 1.5 * TIMER_PERIOD
               for a, b in zip(timer_times, timer_times[1:]))
    assert processes.stop(plant) == 0, processes.output(plant)


def test_recorder_on_sim_time_stamps_the_bag_on_the_clock_and_play_clock_replays_it(
        tmp_path, processes, python, ros_node, wait_until):
    plant = start_plant(processes, python, tmp_path / 'devices')
    bag = tmp_path / 'bag'
    recorder = processes.start(
        [python, '-m', 'buoy_bringup.executables', 'buoy_log', 'recorder', '--ros-args',
         '-p', 'use_sim_time:=true', '-p', f'output:={bag}', '-p', 'topics:=[/plant/state]'],
        name='recorder')
    states = []
    ros_node.create_subscription(PlantState, 'plant/state', states.append, 50)
    assert wait_until(lambda: states and seconds(states[-1].header.stamp) > 20.0, timeout=60,
                      spin=ros_node), processes.output(plant)[-2000:]
    assert processes.stop(recorder) == 0, processes.output(recorder)
    assert processes.stop(plant) == 0, processes.output(plant)

    with AnyReader([bag]) as reader:
        records = [(timestamp * 1e-9, reader.deserialize(raw, connection.msgtype))
                   for connection, timestamp, raw in reader.messages()]
    assert len(records) > 100
    log_times = [log_time for log_time, _ in records]
    assert log_times == sorted(log_times)
    # Log times are simulation time (seconds from the plant's start, not the wall clock's
    # epoch). The recorder's clock is the latest /clock it has processed, so a message is
    # logged within DELIVERY of wall time (in simulation seconds) of its stamp either way:
    # before it by one clock period plus the /clock messages still queued, after it by the
    # message's own delivery.
    for log_time, message in records:
        stamp = seconds(message.header.stamp)
        assert abs(log_time - stamp) <= CLOCK_PERIOD + SPEED * DELIVERY, (log_time, stamp)
    assert 20.0 - CLOCK_PERIOD <= log_times[-1] < 1e6      # the plant's 20 s, no wall-clock epoch

    player = processes.start([python, '-m', 'buoy_bringup.executables', 'buoy_log', 'player',
                              str(bag), '--clock', '--rate', '4', '--delay', '1'], name='player')
    played = []
    ros_node.create_subscription(Clock, '/clock', lambda m: played.append(seconds(m.clock)), 100)
    assert wait_until(lambda: player.poll() is not None, timeout=60, spin=ros_node), \
        processes.output(player)
    assert player.returncode == 0, processes.output(player)
    assert len(played) > 10 and played == sorted(played)
    assert all(log_times[0] - 1e-6 <= t <= log_times[-1] + 0.5 for t in played)
    assert not math.isclose(played[0], played[-1])


def test_the_recorder_on_sim_time_keeps_what_came_before_the_first_clock(
        tmp_path, processes, python, ros_node, wait_until):
    """Held, then logged at the clock's time: nothing lost, and no bag starting at 1970."""
    bag = tmp_path / 'bag'
    recorder = processes.start(
        [python, '-m', 'buoy_bringup.executables', 'buoy_log', 'recorder', '--ros-args',
         '-p', 'use_sim_time:=true', '-p', f'output:={bag}', '-p', 'discovery_period:=0.1',
         '-p', 'counts_period:=0.2', '-p', 'topics:=[/early, /plant/state]'], name='recorder')
    counts = {}

    def on_counts(array):
        for status in array.status:
            counts[status.name] = {kv.key: int(kv.value) for kv in status.values}
    ros_node.create_subscription(DiagnosticArray, 'recorder/counts', on_counts, 10)
    early = ros_node.create_publisher(String, 'early', 10)

    def received_early():
        if not counts.get('/early', {}).get('received'):
            early.publish(String(data='before the clock'))   # until the recorder subscribed
            return False
        return True
    assert wait_until(received_early, timeout=30, spin=ros_node), processes.output(recorder)
    assert counts['/early']['written'] == 0, 'held: no /clock yet'
    plant = start_plant(processes, python, tmp_path / 'devices')
    assert wait_until(lambda: counts.get('/plant/state', {}).get('written', 0) > 20,
                      timeout=60, spin=ros_node), processes.output(plant)[-2000:]
    assert counts['/early']['written'] == counts['/early']['received']
    assert processes.stop(recorder) == 0, processes.output(recorder)
    assert processes.stop(plant) == 0, processes.output(plant)

    with AnyReader([bag]) as reader:
        records = [(connection.topic, timestamp) for connection, timestamp, _ in reader.messages()]
    held = [log_time for topic, log_time in records if topic == '/early']
    states = [log_time for topic, log_time in records if topic == '/plant/state']
    assert len(held) == counts['/early']['received']
    assert 0 < min(held) and max(held) <= min(states) + CLOCK_PERIOD_NS, (held, states[:3])
    assert max(held) < 1e6 * 1e9, 'simulation time, not the wall clock'
