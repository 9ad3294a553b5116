"""Conversions between buoy_log QosProfile and rclpy's QoS and message classes (nodes only)."""
from dataclasses import dataclass
import importlib

from rclpy.duration import Duration
from rclpy.qos import (DurabilityPolicy, HistoryPolicy, LivelinessPolicy, QoSProfile,
                       ReliabilityPolicy)

from .interfaces import canonical_type_name, split_type_name, UnknownTypeError
from .qos import INFINITE_NS, QosProfile

POLICIES = {'history': HistoryPolicy, 'reliability': ReliabilityPolicy,
            'durability': DurabilityPolicy, 'liveliness': LivelinessPolicy}


def from_rclpy(profile):
    """Return the QosProfile of an rclpy QoSProfile (e.g. TopicEndpointInfo.qos_profile)."""
    values = {name: getattr(profile, name).name.lower() for name in POLICIES}
    for name in ('deadline', 'lifespan', 'liveliness_lease_duration'):
        values[name] = min(max(getattr(profile, name).nanoseconds, 0), INFINITE_NS)
    return QosProfile(depth=profile.depth,
                      avoid_ros_namespace_conventions=profile.avoid_ros_namespace_conventions,
                      **values)


def to_rclpy(profile):
    """
    Return the rclpy QoSProfile of a QosProfile.

    Unknown policies become the system default and an infinite time the unspecified one
    (which DDS treats as infinite).
    """
    kwargs = {}
    for name, policy in POLICIES.items():
        value = getattr(profile, name)
        kwargs[name] = policy.SYSTEM_DEFAULT if value in ('unknown',) else policy[value.upper()]
    for name in ('deadline', 'lifespan', 'liveliness_lease_duration'):
        value = getattr(profile, name)
        if 0 < value < INFINITE_NS:
            kwargs[name] = Duration(nanoseconds=value)
    return QoSProfile(depth=max(profile.depth, 1),
                      avoid_ros_namespace_conventions=profile.avoid_ros_namespace_conventions,
                      **kwargs)


def message_class(type_name):
    """Return the Python class of 'pkg/msg/Name'; UnknownTypeError if it is not installed."""
    package, name = split_type_name(type_name)
    try:
        return getattr(importlib.import_module(f'{package}.msg'), name)
    except (ImportError, AttributeError) as error:
        raise UnknownTypeError(f"message type '{type_name}' is not installed here ({error})") \
            from error


@dataclass(frozen=True)
class DiscoveredTopic:
    """A topic seen on the graph, ready to subscribe to raw: its type and the QoS offered."""

    name: str
    type_name: str           # canonical 'pkg/msg/Name'
    definition: object       # interfaces.MessageDefinition
    message_type: type
    offered: list            # QosProfile of each publisher


def discovered_topic(node, store, name, types, publishers, purpose):
    """
    Return the DiscoveredTopic of ``name`` (its first type), or None if that type is unknown.

    ``purpose`` ('recording', 'serving') names what is done with it in the warning about
    several types and in the error about an unknown one, both logged on ``node``.
    """
    if len(types) > 1:
        node.get_logger().warning(f'{name} has several types {types}; {purpose} {types[0]}')
    try:
        type_name = canonical_type_name(types[0])
        return DiscoveredTopic(name, type_name, store.definition(type_name),
                               message_class(type_name),
                               [from_rclpy(p.qos_profile) for p in publishers])
    except UnknownTypeError as error:
        node.get_logger().error(f'not {purpose} {name}: {error}')
        return None
