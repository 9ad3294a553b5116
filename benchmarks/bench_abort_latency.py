"""
Abort latency: a triggering sensor message to the emergency command on ``ballast/command``.

Measured path: the installed safety node (buoy_control), on wall time, armed by a mission
plan (``mission/plan``: buoy_control's ``hold_at_depth.yaml``) and heartbeat (``mission/state``
in the hold phase) that this process publishes with every sensor topic at SENSOR_HZ, so no
cause holds. Then one triggering message:

- ``depth`` below max_depth: the supervisor checks at once, on the depth reading;
- ``hull/status`` with the leak contact wet: the supervisor checks at once, on the hull
  reading (before, a leak waited for the next periodic check, half of 50 ms on average).

Latency: from the monotonic time just before the triggering message is published to the
arrival of the first ``ballast/command`` here (nothing else commands the pump in this
bench, so any command is the emergency ascent). Then the heartbeat says abort, as the mission
node's does, the cause clears, ``safety/reset`` (asked again until the supervisor has heard
the clear) disarms, the next hold heartbeat re-arms, and the next sample starts.

Reference, measured in the same run: one raw DDS hop between two processes (the closed-loop
benchmark's). The abort path is one hop in, one hop out, and the supervisor between.
"""
import math
import pathlib
import random
import sys
import time

from ament_index_python.packages import get_package_share_directory

from bench_closed_loop import raw_hop, start, stop
from buoy_control.ros_io import PLAN_QOS
from buoy_msgs.msg import (BallastCommand, BallastState, Depth, HullStatus, MissionState,
                           SafetyStatus, WingState)
import rclpy
from rclpy.executors import SingleThreadedExecutor
from report import LOWER, median_p99, report
from sensor_msgs.msg import Imu
from std_msgs.msg import String
from std_srvs.srv import Trigger

SAMPLES = 80            # aborts measured per cause
SENSOR_HZ = 10.0        # healthy readings and heartbeats per second
MAX_DEPTH = 9.0         # m, the max_depth of hold_at_depth.yaml
HEALTHY_DEPTH = 2.0     # m
HULL_PRESSURE = 100000.0  # Pa, inside the default 80..110 kPa
READY_TIMEOUT = 60.0    # s for the safety node to come up and arm
SAMPLE_TIMEOUT = 10.0   # s for one abort, its reset and the re-arm
CHECK_RATE = 20.0       # Hz, the safety node's default check_rate


class Bench:
    """The sensors and heartbeat the supervisor hears, and the commands and status it sends."""

    def __init__(self, node):
        self.node = node
        self.depth, self.leak = HEALTHY_DEPTH, False
        self.commands, self.status = [], None
        self.readings = 0
        self.phase = MissionState.PHASE_HOLD
        self.publishers = {name: node.create_publisher(kind, name, 10) for name, kind in (
            ('depth', Depth), ('imu/data', Imu), ('hull/status', HullStatus),
            ('wing/state', WingState), ('ballast/state', BallastState),
            ('mission/state', MissionState))}
        node.create_subscription(BallastCommand, 'ballast/command', self.on_command, 10)
        node.create_subscription(SafetyStatus, 'safety/status', self.on_status, 10)
        self.reset_client = node.create_client(Trigger, 'safety/reset')
        node.create_timer(1.0 / SENSOR_HZ, self.publish_healthy)
        self.started = time.monotonic()
        mission = pathlib.Path(get_package_share_directory('buoy_control'), 'missions',
                               'hold_at_depth.yaml')
        self.plan_publisher = node.create_publisher(String, 'mission/plan', PLAN_QOS)
        self.plan_publisher.publish(String(data=mission.read_text()))

    def on_command(self, _message):
        self.commands.append(time.monotonic())

    def on_status(self, message):
        self.status = message

    def publish_depth(self):
        self.publishers['depth'].publish(Depth(depth=self.depth))

    def publish_hull(self):
        self.publishers['hull/status'].publish(HullStatus(internal_pressure=HULL_PRESSURE,
                                                          leak=self.leak))

    def publish_healthy(self):
        """Every sensor reading and a hold-phase heartbeat (the trigger's values persist)."""
        self.publish_depth()
        self.publish_hull()
        imu = Imu()         # a live sensor's noise: never one reading twice (else: frozen)
        imu.orientation.w = 1.0
        imu.angular_velocity.z = 1e-6 * (self.readings % 1000)
        self.readings += 1
        self.publishers['imu/data'].publish(imu)
        self.publishers['wing/state'].publish(WingState(angle=math.pi / 2, target=math.pi / 2,
                                                        torque_enabled=True))
        self.publishers['ballast/state'].publish(BallastState())
        elapsed = time.monotonic() - self.started
        self.publishers['mission/state'].publish(MissionState(
            phase=self.phase, phase_elapsed=elapsed, mission_elapsed=elapsed))

    def armed(self):
        return self.status is not None and self.status.armed and not self.status.latched


def spin_until(executor, condition, timeout):
    """Spin until ``condition()`` holds; return whether it did within ``timeout`` s."""
    deadline = time.monotonic() + timeout
    while not condition():
        if time.monotonic() > deadline:
            return False
        executor.spin_once(timeout_sec=0.005)
    return True


def measure(executor, bench, trigger, clear) -> list:
    """Latencies (s) of SAMPLES aborts set off by ``trigger()``, each followed by a reset."""
    latencies = []
    for _ in range(SAMPLES):
        if not spin_until(executor, bench.armed, SAMPLE_TIMEOUT):
            print(f'not armed: {bench.status}', file=sys.stderr)
            break
        # The status that says armed comes just after a check (both timers started together):
        # strike at a random phase of the check period, as a real fault does.
        strike = time.monotonic() + random.uniform(0.0, 2.0 / CHECK_RATE)
        spin_until(executor, lambda: time.monotonic() >= strike, SAMPLE_TIMEOUT)
        count = len(bench.commands)
        sent = time.monotonic()
        trigger()
        if not spin_until(executor, lambda: len(bench.commands) > count, SAMPLE_TIMEOUT):
            print(f'no emergency command: {bench.status}', file=sys.stderr)
            break
        latencies.append(bench.commands[count] - sent)
        bench.phase = MissionState.PHASE_ABORT      # the mission takes the abort
        clear()
        if not spin_until(executor, lambda: reset_safety(executor, bench), SAMPLE_TIMEOUT):
            print(f'not reset: {bench.status}', file=sys.stderr)
            break
        bench.phase = MissionState.PHASE_HOLD
        bench.status = None         # armed again only by a status sent after the reset
    return latencies


def reset_safety(executor, bench) -> bool:
    """Call the safety/reset service once; whether it reset (refused until the clear is heard)."""
    future = bench.reset_client.call_async(Trigger.Request())
    return spin_until(executor, future.done, SAMPLE_TIMEOUT) and future.result().success


def abort_latencies() -> dict:
    """Latencies (s) per cause: {'over_depth': [...], 'leak': [...]}."""
    rclpy.init()
    node = rclpy.create_node('bench_abort')
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    bench = Bench(node)
    safety = start('-m', 'buoy_bringup.executables', 'buoy_control', 'safety')
    try:
        if not spin_until(executor, bench.armed, READY_TIMEOUT):
            return {}

        def over_depth():
            bench.depth = MAX_DEPTH + 1.0
            bench.publish_depth()

        def over_depth_clear():
            bench.depth = HEALTHY_DEPTH
            bench.publish_depth()

        def leak():
            bench.leak = True
            bench.publish_hull()

        def leak_clear():
            bench.leak = False
            bench.publish_hull()

        return {'over_depth': measure(executor, bench, over_depth, over_depth_clear),
                'leak': measure(executor, bench, leak, leak_clear)}
    finally:
        stop([safety])
        executor.shutdown()
        node.destroy_node()
        rclpy.try_shutdown()


def main() -> int:
    """Report each cause's median and p99 beside one raw DDS hop's."""
    print(f'abort latency: triggering message -> ballast/command, {SAMPLES} aborts per cause',
          flush=True)
    aborts = abort_latencies()
    hop = raw_hop()
    short = {cause: len(values) for cause, values in aborts.items() if len(values) < SAMPLES}
    if not aborts or short or len(hop) < 10:
        print(f'too few samples: aborts {short or "none (the safety node never armed)"}, '
              f'raw hop {len(hop)}', file=sys.stderr)
        return 1
    checked = {'over_depth': 'checked on the depth reading',
               'leak': 'checked on the hull reading'}
    for cause, values in aborts.items():
        for label, value, reference in zip(('median', 'p99'), median_p99(values),
                                           median_p99(hop)):
            report('abort_latency', f'{cause} message -> emergency ballast command, {label}',
                   value * 1e3, 'ms', f'raw DDS hop between two processes, {label}',
                   reference * 1e3, LOWER,
                   note=f'{checked[cause]}; {len(values)} aborts, {len(hop)} hops')
    return 0


if __name__ == '__main__':
    sys.exit(main())
