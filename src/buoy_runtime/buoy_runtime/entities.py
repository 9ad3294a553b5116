"""
How every node of the stack creates its ROS entities, so that they cost little on either executor.

- :class:`LeanEntities`, a mixin placed before rclpy's ``Node`` or ``LifecycleNode``:
  publishers and subscriptions are created without rclpy's default QoS event callbacks
  (each is a waitable the SingleThreadedExecutor checks on every pass, for an
  incompatible-QoS log line that nothing else reads; destroying entities that have them is
  also what crashes the EventsExecutor, ros2/rclpy#1644); a caller that wants events passes
  its own ``event_callbacks``. A timer is cancelled before it is destroyed, so an
  EventsExecutor that still holds its handle does not run it again.
- :class:`PolledSubscription`: a subscription that no executor dispatches; its owner takes
  what arrived in a step of its own (a 50 Hz sensor read by a 20 Hz check costs no
  executor wake-up per message).
- :func:`with_message_info`: a subscription callback that takes the message and its
  ``MessageInfo`` on both executors. rclpy 7.1's EventsExecutor hands such a callback one
  argument, the ``(message, info)`` pair, where the SingleThreadedExecutor hands two.
"""
import inspect

from rclpy.event_handler import PublisherEventCallbacks, SubscriptionEventCallbacks
from rclpy.impl.implementation_singleton import rclpy_implementation
from rclpy.qos import QoSProfile
from rclpy.type_support import check_is_valid_msg_type

_TWO_ARGUMENTS = inspect.Signature([
    inspect.Parameter('message', inspect.Parameter.POSITIONAL_ONLY),
    inspect.Parameter('info', inspect.Parameter.POSITIONAL_ONLY)])


class LeanEntities:
    """Node mixin: entities without default event callbacks, timers cancelled on destroy."""

    def create_publisher(self, *args, event_callbacks=None, **kwargs):
        """As rclpy's, without the default event callbacks unless ``event_callbacks`` is given."""
        if event_callbacks is None:
            event_callbacks = PublisherEventCallbacks(use_default_callbacks=False)
        return super().create_publisher(*args, event_callbacks=event_callbacks, **kwargs)

    def create_subscription(self, *args, event_callbacks=None, **kwargs):
        """As rclpy's, without the default event callbacks unless ``event_callbacks`` is given."""
        if event_callbacks is None:
            event_callbacks = SubscriptionEventCallbacks(use_default_callbacks=False)
        return super().create_subscription(*args, event_callbacks=event_callbacks, **kwargs)

    def destroy_timer(self, timer) -> bool:
        """Cancel ``timer``, then destroy it (None: nothing to do)."""
        if timer is None:
            return False
        timer.cancel()
        return super().destroy_timer(timer)


def with_message_info(callback):
    """Return a subscription callback that calls ``callback(message, info)`` on any executor."""
    def deliver(*arguments):
        if len(arguments) == 1:             # the EventsExecutor's (message, info) pair
            arguments = arguments[0]
        callback(*arguments)
    deliver.__signature__ = _TWO_ARGUMENTS  # rclpy reads it: deliver the message info
    return deliver


class PolledSubscription:
    """
    A subscription of ``node`` that no executor dispatches: :meth:`take` returns what arrived.

    It is on the DDS graph like any other (``ros2 topic info`` lists it); ``depth`` bounds
    what it keeps between two takes (the oldest are dropped beyond it). With ``raw`` it
    returns the serialized CDR bytes, not messages.
    """

    def __init__(self, node, msg_type, topic: str, depth: int, raw: bool = False):
        check_is_valid_msg_type(msg_type)     # also loads its type support, as rclpy does
        self.msg_type = msg_type
        self.raw = raw
        with node.handle:
            self._handle = rclpy_implementation.Subscription(
                node.handle, msg_type, topic, QoSProfile(depth=depth).get_c_qos_profile())
        self.depth = depth

    def take(self) -> list:
        """Return the messages that arrived since the last take, oldest first."""
        taken = []
        with self._handle:
            while len(taken) < self.depth:
                pair = self._handle.take_message(self.msg_type, self.raw)
                if pair is None:
                    break
                taken.append(pair[0])
        return taken

    def get_publisher_count(self) -> int:
        """Return how many publishers of the topic this subscription has matched."""
        with self._handle:
            return self._handle.get_publisher_count()

    def destroy(self) -> None:
        """Leave the DDS graph."""
        self._handle.destroy_when_not_in_use()
