"""
What one /clock message costs a Python node: the fixed price of simulation time per node.

Every node of the ``sim`` graph runs on ``use_sim_time``, so each takes every /clock message
the plant publishes (up to the plant's ``clock_rate``, 100 per wall second at 1x with its
100 Hz step), whatever else it does. This benchmark starts a bare rclpy node (no parameter
services) in a child process on ``use_sim_time`` and publishes RATE /clock messages a second
to it for WINDOW seconds; the child counts the clock updates (a jump callback) and the CPU
time of its executor thread and of the whole process.

Reference, same run, same child: the same messages (rosgraph_msgs/Clock, same QoS) on a
plain subscription whose callback only counts them: the executor's own cost per message.
A ratio near 1 says the price is the Python executor's wake-up, not the TimeSource.

Second figure: the whole process's CPU per /clock message when the same node spins on
rclpy's C++ ``rclpy.experimental.EventsExecutor`` instead, beside the SingleThreadedExecutor
trial: what that executor saves every node of the graph. It is the stack's executor
(``BUOY_EXECUTOR``, buoy_runtime README), with the workarounds of ``buoy_runtime.entities``.
"""
import json
import subprocess
import sys
import time

import rclpy
from rclpy.qos import QoSProfile, ReliabilityPolicy
from report import LOWER, report
from rosgraph_msgs.msg import Clock

RATE = 100.0            # /clock messages per wall second (the sim graph at 1x)
WINDOW = 6.0            # wall s of messages per trial
STEP_NS = 10_000_000    # simulation time per message
QOS = QoSProfile(depth=1, reliability=ReliabilityPolicy.BEST_EFFORT)   # rclpy's /clock QoS
MATCH_TIMEOUT = 30.0    # s for the child's subscription to match
PLAIN_TOPIC = 'plain_clock'


def child(kind: str) -> None:
    """Run the subscriber process: count the messages until they stop for 1 s, print the costs."""
    from rclpy.clock import JumpThreshold
    from rclpy.duration import Duration
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.experimental import EventsExecutor
    from rclpy.parameter import Parameter
    rclpy.init()
    on_clock = kind in ('clock', 'events')
    overrides = [Parameter('use_sim_time', value=True)] if on_clock else []
    node = rclpy.create_node(f'clock_cost_{kind}', parameter_overrides=overrides,
                             start_parameter_services=False)
    seen = {'count': 0, 'first': None}

    def on_message(*_):
        if seen['first'] is None:
            seen['first'] = (time.thread_time(), time.process_time(), time.monotonic())
        seen['count'] += 1
    if on_clock:
        threshold = JumpThreshold(min_forward=Duration(nanoseconds=1), min_backward=None,
                                  on_clock_change=False)
        handle = node.get_clock().create_jump_callback(threshold, post_callback=on_message)
    else:
        node.create_subscription(Clock, PLAIN_TOPIC, on_message, QOS)
    executor = EventsExecutor() if kind == 'events' else SingleThreadedExecutor()
    executor.add_node(node)
    deadline = time.monotonic() + MATCH_TIMEOUT + 2 * WINDOW
    quiet_since = time.monotonic()
    while time.monotonic() < deadline:
        before = seen['count']
        executor.spin_once(timeout_sec=0.1)
        if seen['count'] != before:
            quiet_since = time.monotonic()
        elif seen['count'] and time.monotonic() - quiet_since > 1.0:
            break                                  # the publisher is done
    thread, process, wall = seen['first'] or (time.thread_time(), time.process_time(),
                                              time.monotonic())
    wall = time.monotonic() - 1.0 - wall           # less the quiet second that ended the wait
    print(json.dumps({'count': seen['count'],
                      'executor_cpu': time.thread_time() - thread,
                      'process_cpu': time.process_time() - process, 'wall': wall}), flush=True)
    if on_clock:
        handle.unregister()
    executor.shutdown()
    node.destroy_node()
    rclpy.try_shutdown()


def trial(node, kind: str) -> dict:
    """Publish WINDOW s of messages at RATE to a fresh ``kind`` child; return its counts."""
    topic = PLAIN_TOPIC if kind == 'plain' else '/clock'
    publisher = node.create_publisher(Clock, topic, QOS)
    process = subprocess.Popen([sys.executable, __file__, kind], stdout=subprocess.PIPE,
                               text=True)
    try:
        deadline = time.monotonic() + MATCH_TIMEOUT
        while not publisher.get_subscription_count() and time.monotonic() < deadline:
            time.sleep(0.05)
        if not publisher.get_subscription_count():
            raise RuntimeError(f'the {kind} subscriber did not match within {MATCH_TIMEOUT:g} s')
        stamp, period = 0, 1.0 / RATE
        next_time = time.monotonic()
        for _ in range(int(RATE * WINDOW)):
            stamp += STEP_NS
            message = Clock()
            message.clock.sec, message.clock.nanosec = divmod(stamp, 1_000_000_000)
            publisher.publish(message)
            next_time += period
            time.sleep(max(0.0, next_time - time.monotonic()))
        output, _ = process.communicate(timeout=MATCH_TIMEOUT + 2 * WINDOW)
    finally:
        if process.poll() is None:
            process.kill()
            process.wait()
        node.destroy_publisher(publisher)
    result = json.loads(output.strip().splitlines()[-1])
    if result['count'] < 0.5 * RATE * WINDOW:
        raise RuntimeError(f'the {kind} subscriber took only {result["count"]} of '
                           f'{int(RATE * WINDOW)} messages')
    return result


def main() -> int:
    """Measure both trials; report the cost per /clock message beside the plain one."""
    rclpy.init()
    node = rclpy.create_node('bench_clock_cost', start_parameter_services=False)
    try:
        clock, plain, events = (trial(node, kind) for kind in ('clock', 'plain', 'events'))
    finally:
        node.destroy_node()
        rclpy.try_shutdown()

    def per_message_ms(result, key):
        return 1e3 * result[key] / result['count']
    note = (f'{RATE:g} messages/s for {WINDOW:g} s; {clock["count"]} and {plain["count"]} taken; '
            f'whole process: {per_message_ms(clock, "process_cpu"):.2f} and '
            f'{per_message_ms(plain, "process_cpu"):.2f} ms per message; at this rate each '
            f'node of the sim graph spends {clock["process_cpu"] / clock["wall"]:.2f} core '
            'on simulation time alone')
    report('clock_cost', 'CPU of one /clock message, bare rclpy node on use_sim_time '
           '(executor thread)', per_message_ms(clock, 'executor_cpu'), 'ms',
           'plain subscription, same messages', per_message_ms(plain, 'executor_cpu'), LOWER,
           note=note)
    report('clock_cost', 'CPU of one /clock message, same node on rclpy.experimental.'
           'EventsExecutor (whole process)', per_message_ms(events, 'process_cpu'), 'ms',
           'SingleThreadedExecutor, same messages (whole process)',
           per_message_ms(clock, 'process_cpu'), LOWER,
           note=f'{events["count"]} taken; not used by the stack (see the docstring)')
    return 0


if __name__ == '__main__':
    if len(sys.argv) > 1:
        child(sys.argv[1])
    else:
        sys.exit(main())
