"""
QoS profiles as rosbag2 (metadata version 9) stores them: policy names as strings.

Times as sec/nsec.
"""

from dataclasses import asdict, dataclass

import yaml

INFINITE_NS = 9223372036854775807   # RMW_DURATION_INFINITE: {9223372036 s, 854775807 ns}

HISTORY = ('system_default', 'keep_last', 'keep_all', 'unknown')
RELIABILITY = ('system_default', 'reliable', 'best_effort', 'unknown', 'best_available')
DURABILITY = ('system_default', 'transient_local', 'volatile', 'unknown', 'best_available')
LIVELINESS = ('system_default', 'automatic', 'manual_by_topic', 'unknown', 'best_available')
POLICY_NAMES = {'history': HISTORY, 'reliability': RELIABILITY, 'durability': DURABILITY,
                'liveliness': LIVELINESS}
# rosbag2 metadata versions up to 8 stored the rmw enum values as integers.
LEGACY_LIVELINESS = ('system_default', 'automatic', 'deprecated', 'manual_by_topic', 'unknown',
                     'best_available')
TIME_FIELDS = ('deadline', 'lifespan', 'liveliness_lease_duration')


class QosError(ValueError):
    """A QoS description that cannot be understood."""


@dataclass(frozen=True)
class QosProfile:
    """One offered QoS profile of a publisher. Durations in nanoseconds."""

    history: str = 'keep_last'
    depth: int = 10
    reliability: str = 'reliable'
    durability: str = 'volatile'
    deadline: int = INFINITE_NS
    lifespan: int = INFINITE_NS
    liveliness: str = 'automatic'
    liveliness_lease_duration: int = INFINITE_NS
    avoid_ros_namespace_conventions: bool = False

    def __post_init__(self):
        for field, allowed in POLICY_NAMES.items():
            if getattr(self, field) not in allowed:
                raise QosError(f"QoS {field} '{getattr(self, field)}' is not one of {allowed}")
        for field in ('depth',) + TIME_FIELDS:
            if getattr(self, field) < 0:
                raise QosError(f'QoS {field} must not be negative, got {getattr(self, field)}')

    def to_dict(self):
        """Return the rosbag2 version-9 mapping of this profile."""
        out = asdict(self)
        for field in TIME_FIELDS:
            out[field] = {'sec': self.__dict__[field] // 1_000_000_000,
                          'nsec': self.__dict__[field] % 1_000_000_000}
        order = ('history', 'depth', 'reliability', 'durability', 'deadline', 'lifespan',
                 'liveliness', 'liveliness_lease_duration', 'avoid_ros_namespace_conventions')
        return {key: out[key] for key in order}

    @classmethod
    def from_dict(cls, node):
        """Parse one profile of metadata version 9 (names) or older (integers)."""
        if not isinstance(node, dict):
            raise QosError(f'a QoS profile must be a mapping, got {node!r}')
        try:
            values = {}
            for field, allowed in POLICY_NAMES.items():
                value = node[field]
                if isinstance(value, int) and not isinstance(value, bool):
                    names = LEGACY_LIVELINESS if field == 'liveliness' else allowed
                    value = names[value]
                values[field] = value
            for field in TIME_FIELDS:
                values[field] = int(node[field]['sec']) * 1_000_000_000 + int(node[field]['nsec'])
            values['depth'] = int(node['depth'])
            values['avoid_ros_namespace_conventions'] = bool(
                node.get('avoid_ros_namespace_conventions', False))
        except (KeyError, IndexError, TypeError, ValueError) as error:
            raise QosError(f'malformed QoS profile {node!r}: {error!r}') from error
        return cls(**{k: min(v, INFINITE_NS) if k in TIME_FIELDS else v
                      for k, v in values.items()})


def dump_profiles(profiles):
    """Return the channel-metadata string rosbag2 writes: a YAML sequence of profiles."""
    return yaml.safe_dump([p.to_dict() for p in profiles], sort_keys=False,
                          default_flow_style=False).rstrip('\n')


def load_profiles(value):
    """Profiles from a YAML string (channel metadata, old metadata.yaml) or a parsed list."""
    if isinstance(value, str):
        if not value.strip():
            return []
        try:
            value = yaml.safe_load(value)
        except yaml.YAMLError as error:
            raise QosError(f'offered_qos_profiles is not YAML: {error}') from error
    if value is None:
        return []
    if not isinstance(value, list):
        raise QosError(f'offered_qos_profiles must be a list, got {type(value).__name__}')
    return [QosProfile.from_dict(node) for node in value]


def playback_profile(offered):
    """
    One profile to publish a recorded topic with (what all its publishers had in common).

    reliable / transient_local only when every recorded publisher offered it, as rosbag2's
    recorder adapts; an unknown history (DDS does not announce it) becomes keep_last 100.
    """
    if not offered:
        return QosProfile(depth=100)
    reliable = all(p.reliability == 'reliable' for p in offered)
    transient = all(p.durability == 'transient_local' for p in offered)
    first = offered[0]
    history = first.history if first.history in ('keep_last', 'keep_all') else 'keep_last'
    depth = first.depth if first.depth > 0 else 100
    return QosProfile(
        history=history,
        depth=depth,
        reliability='reliable' if reliable else 'best_effort',
        durability='transient_local' if transient else 'volatile',
        deadline=first.deadline,
        lifespan=first.lifespan,
        liveliness=first.liveliness if first.liveliness != 'unknown' else 'automatic',
        liveliness_lease_duration=first.liveliness_lease_duration,
    )
