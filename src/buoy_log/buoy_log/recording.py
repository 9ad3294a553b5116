"""Recorder decisions without rclpy: which topics to record, what they were offered, counts."""
from dataclasses import dataclass
import re


class SelectionError(ValueError):
    """A topic list or regular expression that cannot be used."""


class TopicSelector:
    """All topics, or those named in a list or matching a regular expression; minus exclusions."""

    def __init__(self, names=(), pattern='', exclude=''):
        self.names = {n if n.startswith('/') else '/' + n for n in names if n}
        try:
            self.pattern = re.compile(pattern) if pattern else None
            self.exclude = re.compile(exclude) if exclude else None
        except re.error as error:
            raise SelectionError(f"bad regular expression '{error.pattern}': {error}") from error

    @property
    def records_all(self):
        """Whether every topic is recorded (no names, no pattern)."""
        return not self.names and self.pattern is None

    def wants(self, topic):
        """Whether ``topic`` is recorded (exclude wins over everything)."""
        if self.exclude is not None and self.exclude.search(topic):
            return False
        if self.records_all:
            return True
        return topic in self.names or (self.pattern is not None and
                                       self.pattern.search(topic) is not None)


@dataclass
class TopicCounts:
    """Messages received from DDS and written to the bag, for one topic."""

    type: str  # noqa: A003  - noqa: A003 - rosbag2's field name
    received: int = 0
    written: int = 0


def format_counts(counts):
    """Return the end-of-recording table: one line per topic."""
    width = max((len(t) for t in counts), default=5)
    lines = [f"{'topic':<{width}}  {'received':>9}  {'written':>9}  type"]
    for topic in sorted(counts):
        c = counts[topic]
        lines.append(f'{topic:<{width}}  {c.received:>9}  {c.written:>9}  {c.type}')
    total_received = sum(c.received for c in counts.values())
    total_written = sum(c.written for c in counts.values())
    lines.append(f"{'total':<{width}}  {total_received:>9}  {total_written:>9}")
    return '\n'.join(lines)


def subscription_qos(offered):
    """
    Return (reliability, durability) to request so every offering publisher matches.

    rosbag2's adaptation: reliable / transient_local only if every publisher offers it.
    """
    reliable = bool(offered) and all(p.reliability == 'reliable' for p in offered)
    transient = bool(offered) and all(p.durability == 'transient_local' for p in offered)
    return ('reliable' if reliable else 'best_effort',
            'transient_local' if transient else 'volatile')
