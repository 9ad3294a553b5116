"""Fault injection shared by the device emulators (names as in buoy_msgs/srv/InjectFault)."""
import math

FAULT_CLEAR = 'clear'
FAULT_GARBAGE = 'garbage'                    # random bytes before every frame sent
FAULT_CORRUPT_CHECKSUM = 'corrupt_checksum'  # every frame sent has a wrong checksum
FAULT_TRUNCATE = 'truncate'                  # every frame sent is cut short
FAULT_SILENCE = 'silence'                    # the device neither answers nor streams
FAULT_UNPLUG = 'unplug'                      # silence, and the pty bridge removes the port
FAULT_OVERLOAD = 'overload'                  # wing servo: overload hardware error
FAULT_STALL = 'stall'                        # ballast pump: motor runs, no flow
FAULT_LEAK = 'leak'                          # hull: leak contact wet
FAULT_FREEZE = 'freeze'                      # imu: repeats its last sample, noise and all
FAULT_FLOOD = 'flood'                        # plant: the buoy takes on value kg of water

LINE_FAULTS = frozenset(
    {FAULT_GARBAGE, FAULT_CORRUPT_CHECKSUM, FAULT_TRUNCATE, FAULT_SILENCE, FAULT_UNPLUG}
)
DEFAULT_GARBAGE_BYTES = 8


class FaultState:
    """Which faults are active, until when, with which magnitude."""

    def __init__(self, device: str, allowed: frozenset):
        self.device = device
        self.allowed = allowed
        self._until = {}
        self._value = {}

    def inject(self, fault: str, duration: float, value: float, now: float) -> None:
        """Activate a fault for duration seconds (0 = until cleared); 'clear' ends all."""
        if fault == FAULT_CLEAR:
            self._until.clear()
            self._value.clear()
            return
        if fault not in self.allowed:
            raise ValueError(f'{self.device} does not support fault {fault!r}; '
                             f'supported: {", ".join(sorted(self.allowed | {FAULT_CLEAR}))}')
        if not math.isfinite(duration) or duration < 0:
            raise ValueError(f'fault duration must be >= 0 s (0 = until cleared), got {duration}')
        if not math.isfinite(value) or value < 0:
            raise ValueError(f'fault value must be >= 0 (0 = default), got {value}')
        self._until[fault] = now + duration if duration > 0 else math.inf
        self._value[fault] = value

    def expire(self, now: float) -> None:
        """End the faults whose duration is over at ``now`` (s)."""
        for fault in [f for f, until in self._until.items() if until <= now]:
            del self._until[fault]
            del self._value[fault]

    def next_end(self):
        """Return when the first fault with a duration ends (s), or None if none has one."""
        ends = [until for until in self._until.values() if until != math.inf]
        return min(ends) if ends else None

    def active(self, fault: str) -> bool:
        """Whether ``fault`` is active."""
        return fault in self._until

    def value(self, fault: str, default: float) -> float:
        """Return ``fault``'s value, or ``default`` if it was given none (0)."""
        return self._value.get(fault) or default

    @property
    def names(self) -> tuple:
        """Return the active faults, sorted."""
        return tuple(sorted(self._until))
