"""Playback timing without rclpy: when each recorded message is due, at a rate, from a start."""
from dataclasses import dataclass
import time


class PlaybackError(ValueError):
    """Playback options that cannot be used."""


@dataclass
class PlaybackOptions:
    """rate: speed factor; start / duration: seconds from the bag's first message (None: all)."""

    rate: float = 1.0
    start: float = 0.0
    duration: float = None
    topics: tuple = None
    loop: bool = False
    clock_hz: float = 0.0          # 0: no /clock

    def __post_init__(self):
        if not self.rate > 0:
            raise PlaybackError(f'--rate must be positive, got {self.rate}')
        if self.start < 0:
            raise PlaybackError(f'--start must not be negative, got {self.start}')
        if self.duration is not None and not self.duration > 0:
            raise PlaybackError(f'--duration must be positive, got {self.duration}')
        if self.clock_hz < 0:
            raise PlaybackError(f'--clock rate must be positive, got {self.clock_hz}')

    def window(self, bag_start):
        """[begin, end) in bag time (ns) of the messages to play; end None: to the end."""
        begin = bag_start + int(self.start * 1e9)
        end = None if self.duration is None else begin + int(self.duration * 1e9)
        return begin, end


class PlaybackClock:
    """Maps bag time to the monotonic wall clock: bag time `origin` plays at wall `started`."""

    def __init__(self, origin, rate, now=time.monotonic):
        self.origin = origin
        self.rate = rate
        self.now = now
        self.started = now()

    def due(self, log_time):
        """Wall time (monotonic s) at which a message of bag time `log_time` (ns) is due."""
        return self.started + (log_time - self.origin) * 1e-9 / self.rate

    def bag_time(self):
        """Return the bag time (ns) that corresponds to now."""
        return self.origin + int((self.now() - self.started) * self.rate * 1e9)


class Ticker:
    """Calls action() every `period` seconds when polled (publishes /clock between messages)."""

    def __init__(self, period, action, now=time.monotonic):
        self.period = period
        self.action = action
        self.next = now()

    def poll(self, current):
        """Run the action if ``current`` (s) is due; return the next due time."""
        if current >= self.next:
            self.action()
            self.next = current + self.period
        return self.next


def wait_until(deadline, ticker=None, now=time.monotonic, sleep=time.sleep, stopped=bool):
    """Sleep until `deadline` (monotonic s) or until `stopped()`, polling the ticker meanwhile."""
    while True:
        current = now()
        wake = deadline if ticker is None else min(deadline, ticker.poll(current))
        if current >= deadline or stopped():
            return
        sleep(max(0.0, wake - current))
