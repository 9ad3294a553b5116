"""
What an actuator driver checks before it moves, and what it does alone (no ROS here).

- :func:`clip`: a target outside the device's range is brought to the nearest limit,
  never refused (an emergency target wider than the tank must still reach the pump).
- :func:`foreign_publishers`: while the supervisor is armed, a command is executed only
  when every publisher on the command topic belongs to the supervisor's node.
- :class:`DeadMan`: while the last supervisor status said armed, silence on the command
  topic for ``timeout`` seconds sends the device to its safe state, and again every
  ``resend_period`` seconds until a command arrives.
- :class:`CommandGuard`: the three together with the counters a driver reports.

Times are seconds on any clock the caller chooses (the drivers use the node clock, so
the dead-man follows simulation time).
"""
import math

TRIP = 'trip'          # DeadMan.check: the timeout has just passed: go to the safe state
RESEND = 'resend'      # DeadMan.check: still tripped: send the safe state again
RESEND_PERIOD = 1.0    # s between safe-state re-sends while tripped
DEADMAN_CHECK_PERIOD = 0.1   # s of the node clock between a driver's dead-man checks


def clip(value: float, low: float, high: float) -> float:
    """Return ``value`` brought into [low, high]; ValueError if it is not finite."""
    if not math.isfinite(value):
        raise ValueError(f'{value} is not finite')
    if low > high:
        raise ValueError(f'empty range [{low}, {high}]')
    return min(high, max(low, value))


UNKNOWN_NODE_NAME = '_NODE_NAME_UNKNOWN_'    # rmw's name of a node not yet discovered
UNDISCOVERED = '<not yet discovered>'


def foreign_publishers(publisher_nodes, supervisor: str) -> list:
    """
    Return the sorted node names in ``publisher_nodes`` other than ``supervisor``.

    An empty ``publisher_nodes`` (no publisher known on the topic, so no way to say who
    sent the command) gives ``['<unknown>']``. A publisher whose node DDS has not named yet
    (rclpy's ``_NODE_NAME_UNKNOWN_``, as a just-respawned supervisor is for a moment) is
    ``'<not yet discovered>'``: it may be the supervisor, but that cannot be known yet.
    """
    names = list(publisher_nodes)
    if not names:
        return ['<unknown>']
    return sorted({UNDISCOVERED if name == UNKNOWN_NODE_NAME else name
                   for name in names if name != supervisor})


class DeadMan:
    """Silence on the command topic while the supervisor is armed, measured and acted on."""

    def __init__(self, timeout: float, resend_period: float = RESEND_PERIOD):
        self.timeout = self._checked(timeout)
        self.resend_period = resend_period
        self.armed = False
        self.tripped = False
        self.trips = 0
        self._since = None       # last command, or the arming if no command since
        self._last_safe = None   # when the safe state was last sent

    @staticmethod
    def _checked(timeout: float) -> float:
        if not timeout > 0:
            raise ValueError(f'dead-man timeout must be positive, got {timeout}')
        return float(timeout)

    def set_timeout(self, timeout: float) -> None:
        """Change the timeout (the silence so far still counts)."""
        self.timeout = self._checked(timeout)

    def status(self, armed: bool, now: float) -> bool:
        """Take the supervisor's armed flag; return whether it changed."""
        changed = armed != self.armed
        if armed and changed:
            self._since = now
        self.armed = armed
        return changed

    def command(self, now: float) -> None:
        """Take an executed command: the silence starts again and a trip ends."""
        self._since = now
        self.tripped = False

    def silence(self, now: float) -> float:
        """Return the seconds without a command while armed (0 while disarmed)."""
        if not self.armed or self._since is None:
            return 0.0
        return max(0.0, now - self._since)

    def check(self, now: float):
        """Return TRIP, RESEND or None: what the driver must do now."""
        if self.tripped:
            if now - self._last_safe >= self.resend_period or now < self._last_safe:
                self._last_safe = now
                return RESEND
            return None
        if self.armed and self.silence(now) >= self.timeout:
            self.tripped = True
            self.trips += 1
            self._last_safe = now
            return TRIP
        return None


class CommandGuard:
    """The dead-man, the supervisor check and the counters of one actuator driver."""

    def __init__(self, deadman_timeout: float, supervisor: str):
        self.dead_man = DeadMan(deadman_timeout)
        self.supervisor = supervisor
        self.clipped = 0
        self.foreign = 0
        self.last_foreign = ''

    def check_publishers(self, publisher_nodes) -> list:
        """
        Return the foreign publishers that make a command inadmissible ([] = execute it).

        Disarmed, every command is admitted; armed, only a command on a topic that the
        supervisor alone publishes on. A refused command is counted.
        """
        if not self.dead_man.armed:
            return []
        foreign = foreign_publishers(publisher_nodes, self.supervisor)
        if foreign:
            self.foreign += 1
            self.last_foreign = ', '.join(foreign)
        return foreign

    def values(self, now: float) -> list:
        """(key, value) pairs for the driver's /diagnostics status."""
        dead_man = self.dead_man
        if dead_man.tripped:
            state = 'tripped'
        elif dead_man.armed:
            state = f'watching ({dead_man.silence(now):.1f} s of {dead_man.timeout:g} s)'
        else:
            state = 'off (supervisor disarmed)'
        return [('supervisor', self.supervisor), ('supervisor_armed', dead_man.armed),
                ('deadman', state), ('deadman_trips', dead_man.trips),
                ('commands_clipped', self.clipped), ('commands_foreign', self.foreign),
                ('last_foreign_publisher', self.last_foreign or 'none')]
