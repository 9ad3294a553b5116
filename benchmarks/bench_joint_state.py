"""
What ``joint_states`` adds to each wing reading in the wing driver.

The wing driver publishes each servo reading as ``wing/state`` and, by default, again as
sensor_msgs/JointState on ``joint_states`` from one message it refills. Measured here, per
reading (median of READINGS, one matched subscriber each, in this process, not spun): the
refilled JointState's publish, beside the WingState's build and publish (the reading's cost
without joint_states), and a JointState built anew for each reading (what the refill saves).
"""
import statistics
import time

from builtin_interfaces.msg import Time
from buoy_msgs.msg import WingState
import rclpy
from report import LOWER, report
from sensor_msgs.msg import JointState

READINGS = 5000


def median_cost(publish) -> float:
    """Median s of ``publish(index)`` over READINGS calls."""
    costs = []
    for index in range(READINGS):
        start = time.perf_counter()
        publish(index)
        costs.append(time.perf_counter() - start)
    return statistics.median(costs)


def main():
    rclpy.init()
    node = rclpy.create_node('bench_joint_state')
    listener = rclpy.create_node('bench_joint_state_listener')
    wing = node.create_publisher(WingState, 'wing/state', 10)
    joints = node.create_publisher(JointState, 'joint_states', 10)
    listener.create_subscription(WingState, 'wing/state', lambda _: None, 10)
    listener.create_subscription(JointState, 'joint_states', lambda _: None, 10)
    deadline = time.monotonic() + 10.0
    while (wing.get_subscription_count() == 0 or joints.get_subscription_count() == 0):
        if time.monotonic() > deadline:
            raise RuntimeError('the subscriptions never matched')
        time.sleep(0.01)

    def wing_state(index):
        state = WingState()
        state.header.stamp = Time(sec=index, nanosec=0)
        state.header.frame_id = 'wing_link'
        state.angle, state.target, state.velocity = 0.5, 0.6, 0.1
        state.moving, state.torque_enabled = True, True
        state.min_angle, state.max_angle = -1.57, 1.57
        wing.publish(state)

    refilled = JointState(name=['wing_joint'], position=[0.0], velocity=[0.0])

    def refilled_joint_state(index):
        refilled.header.stamp = Time(sec=index, nanosec=0)
        refilled.position[0], refilled.velocity[0] = 0.5, 0.1
        joints.publish(refilled)

    def new_joint_state(index):
        joints.publish(JointState(header=refilled.header, name=['wing_joint'], position=[0.5],
                                  velocity=[0.1]))

    try:
        baseline = median_cost(wing_state)
        refill = median_cost(refilled_joint_state)
        fresh = median_cost(new_joint_state)
    finally:
        listener.destroy_node()
        node.destroy_node()
        rclpy.try_shutdown()
    note = f'median of {READINGS}, one matched subscriber'
    report('joint_state', 'joint_states publish per wing reading (refilled message)',
           refill * 1e6, 'us', 'wing/state build and publish', baseline * 1e6, LOWER,
           note=note)
    report('joint_state', 'joint_states publish per wing reading (message built anew)',
           fresh * 1e6, 'us', 'the refilled message', refill * 1e6, LOWER, note=note)


if __name__ == '__main__':
    main()
