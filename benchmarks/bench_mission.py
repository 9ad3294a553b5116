"""
Mission state machine and safety supervisor step time.

``MissionMachine.step`` and ``SafetySupervisor.step`` per call (median while holding a
depth), beside feeding the five sensor readings the node hands them each step. The
trigger-to-abort-command latency over DDS is ``bench_abort_latency.py``'s.
"""
import math
import statistics
import time

from buoy_control.machine import MissionMachine
from buoy_control.mission import load_mission
from buoy_control.plan import make_plan, Physics
from buoy_control.safety import Heartbeat, SafetyLimits, SafetySupervisor
from report import LOWER, report

STEPS = 5000
MISSION = """name: bench
water_depth: 10.0
limits: {max_depth: 9.0, mission_timeout: 100000}
segments:
  - hold: {depth: 4.0, duration: 50000, timeout: 60000}
"""


def feed(sensors, now, depth):
    sensors.on_depth(now, depth)
    sensors.on_imu(now)
    sensors.on_hull(now, 100000.0, False)
    sensors.on_wing(now, math.pi / 2, math.pi / 2, 0, True)
    sensors.on_ballast(now, 0.0, 0.0, 0, False)


def step_times():
    """Median s per call of machine.step, supervisor.step and of feeding the sensors."""
    physics = Physics()
    mission = load_mission(MISSION, 'bench', physics)
    machine = MissionMachine()
    supervisor = SafetySupervisor(SafetyLimits.from_mission(mission))
    machine.start(mission, make_plan(mission, physics))
    machine_times, supervisor_times, feed_times = [], [], []
    for index in range(STEPS):
        now = index * 0.1
        depth = 4.0 + 0.2 * math.sin(now / 10.0)
        start = time.perf_counter()
        feed(machine.sensors, now, depth)
        feed_times.append(time.perf_counter() - start)
        start = time.perf_counter()
        machine.step(now)
        machine_times.append(time.perf_counter() - start)
        status = machine.status(now)
        supervisor.on_heartbeat(Heartbeat(now, status.phase, status.phase_elapsed,
                                          status.phase_timeout, status.mission_elapsed))
        start = time.perf_counter()
        supervisor.step(now, machine.sensors)
        supervisor_times.append(time.perf_counter() - start)
    return (statistics.median(machine_times), statistics.median(supervisor_times),
            statistics.median(feed_times))


def main():
    machine, supervisor, fed = step_times()
    report('mission', 'MissionMachine.step (hold at depth)', machine * 1e6, 'us',
           'feeding the five sensor readings', fed * 1e6, LOWER, note=f'median of {STEPS}')
    report('mission', 'SafetySupervisor.step (armed, every cause)', supervisor * 1e6, 'us',
           'feeding the five sensor readings', fed * 1e6, LOWER, note=f'median of {STEPS}')


if __name__ == '__main__':
    main()
