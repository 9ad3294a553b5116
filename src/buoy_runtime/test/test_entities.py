"""buoy_runtime.entities: no default event handlers, message info on both executors, polling."""
from buoy_runtime.entities import LeanEntities, PolledSubscription, with_message_info
import pytest
import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.experimental import EventsExecutor
from rclpy.node import Node
from std_msgs.msg import Int64, String


class LeanNode(LeanEntities, Node):
    pass


@pytest.fixture
def context():
    context = rclpy.Context()
    rclpy.init(context=context)
    yield context
    rclpy.try_shutdown(context=context)


def test_publishers_and_subscriptions_have_no_default_event_handlers(context):
    lean, plain = LeanNode('lean', context=context), Node('plain', context=context)
    try:
        assert plain.create_publisher(String, 'a', 10).event_handlers      # rclpy's default
        assert plain.create_subscription(String, 'a', lambda m: None, 10).event_handlers
        assert not lean.create_publisher(String, 'a', 10).event_handlers
        assert not lean.create_subscription(String, 'a', lambda m: None, 10).event_handlers
    finally:
        lean.destroy_node()
        plain.destroy_node()


@pytest.mark.parametrize('executor_class', [EventsExecutor, SingleThreadedExecutor])
def test_a_message_info_callback_gets_the_message_and_its_info_on_either_executor(
        context, executor_class, wait_until):
    node = LeanNode('info', context=context)
    executor = executor_class(context=context)
    executor.add_node(node)
    received = []
    try:
        node.create_subscription(String, 'info_test', with_message_info(
            lambda message, info: received.append((message, info))), 10)
        publisher = node.create_publisher(String, 'info_test', 10)

        def delivered():
            publisher.publish(String(data='hello'))
            executor.spin_once(timeout_sec=0.05)
            return received
        assert wait_until(delivered, timeout=10)
        message, info = received[0]
        assert message.data == 'hello'
        assert info['source_timestamp'] > 0
    finally:
        executor.shutdown()
        node.destroy_node()


def test_a_polled_subscription_is_never_dispatched_and_takes_what_arrived(context, wait_until):
    node = LeanNode('polled', context=context)
    executor = EventsExecutor(context=context)
    executor.add_node(node)
    try:
        # A type nothing else here has used: its type support is loaded by the subscription.
        polled = PolledSubscription(node, Int64, 'polled_test', depth=5)
        assert polled.get_publisher_count() == 0
        publisher = node.create_publisher(Int64, 'polled_test', 10)
        assert wait_until(lambda: publisher.get_subscription_count() == 1, timeout=10)
        assert wait_until(lambda: polled.get_publisher_count() == 1, timeout=10)
        for number in range(8):
            publisher.publish(Int64(data=number))
        executor.spin_once(timeout_sec=0.1)          # nothing for the executor to run
        takes = []

        def took_the_last():
            takes.append(polled.take())
            return takes[-1] and takes[-1][-1].data == 7
        assert wait_until(took_the_last, timeout=10)
        numbers = [m.data for take in takes for m in take]
        assert numbers == sorted(set(numbers)) and all(len(take) <= 5 for take in takes)
        assert polled.take() == []
        polled.destroy()
    finally:
        executor.shutdown()
        node.destroy_node()
