"""
Actuator dynamics the servo and pump emulators use unless a plant provides its own.

A plant that owns the dynamics passes an object with the same attributes and methods
(``step(now)`` is called before every read of the state).
"""
import math


def limited_move(error: float, max_rate: float, dt: float) -> float:
    """Return the move toward ``error`` that a rate limit ``max_rate`` allows in ``dt`` s."""
    return math.copysign(min(abs(error), max_rate * dt), error)


class SteppedModel:
    """A model stepped to absolute times, s: time never runs backwards."""

    def __init__(self):
        self._time = None

    def _elapsed(self, now: float):
        """Return the s since the last step (0 at the first), or None if ``now`` is before it."""
        if self._time is not None and now < self._time:
            return None
        dt = 0.0 if self._time is None else now - self._time
        self._time = now
        return dt


class ServoModel(SteppedModel):
    """Position servo: slews toward the goal at a rate limit while torque is on."""

    def __init__(self, angle: float = 0.0, max_rate: float = 4.8):
        super().__init__()
        self.angle = angle          # rad
        self.goal = angle           # rad
        self.rate = max_rate        # rad/s, current slew limit
        self.max_rate = max_rate    # rad/s, the motor's no-load speed
        self.velocity = 0.0         # rad/s
        self.torque_enabled = False

    def set_goal(self, goal: float, rate: float) -> None:
        """Move to goal (rad) at rate (rad/s; 0 or above max_rate = max_rate)."""
        self.goal = goal
        self.rate = self.max_rate if rate <= 0 else min(rate, self.max_rate)

    def set_torque(self, enabled: bool) -> None:
        """Enable or disable the torque (off: the servo stands)."""
        self.torque_enabled = enabled

    def step(self, now: float) -> None:
        """Advance to time ``now`` (s); a time not after the last one changes nothing."""
        dt = self._elapsed(now)
        if dt is None:
            return
        if not self.torque_enabled:
            self.velocity = 0.0
            return
        if dt == 0.0:
            return
        move = limited_move(self.goal - self.angle, self.rate, dt)
        self.angle += move
        self.velocity = move / dt


class PumpModel(SteppedModel):
    """Ballast pump: drives the volume toward the target at a fixed flow, within limits."""

    def __init__(self, min_volume: float = -500e-6, max_volume: float = 500e-6,
                 max_flow_rate: float = 10e-6, volume: float = 0.0):
        super().__init__()
        if not min_volume < max_volume or max_flow_rate <= 0:
            raise ValueError('pump needs min_volume < max_volume and max_flow_rate > 0')
        self.min_volume = min_volume
        self.max_volume = max_volume
        self.max_flow_rate = max_flow_rate
        self.volume = volume        # m^3
        self.target = volume        # m^3
        self.flow_rate = 0.0        # m^3/s
        self.jammed = False         # motor runs but nothing flows

    def set_target(self, target: float) -> None:
        """Drive toward ``target`` m^3 (the volume stays within the limits)."""
        self.target = target

    def step(self, now: float) -> None:
        """Advance to time ``now`` (s); a time not after the last one changes nothing."""
        dt = self._elapsed(now)
        if dt is None:
            return
        error = self.target - self.volume
        if self.jammed or error == 0.0:
            self.flow_rate = 0.0
            return
        if dt == 0.0:
            return
        move = limited_move(error, self.max_flow_rate, dt)
        self.volume = min(self.max_volume, max(self.min_volume, self.volume + move))
        self.flow_rate = move / dt

    @property
    def commanded(self) -> bool:
        """Return True while the motor is asked to move water."""
        return abs(self.target - self.volume) > 1e-9
