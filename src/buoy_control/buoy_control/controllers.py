"""
Depth holding and the look-ahead of transits and inflections (no ROS imports).

The pump is slow (about 10 mL/s), so every controller here works with the time the pump
needs: a depth hold nudges the ballast in steps and waits for the buoy to answer; a transit
hands over to the next phase one pump-travel early (``lead_distance``).
"""
from dataclasses import dataclass

NUDGE = 5e-6            # m^3 (5 mL): the smallest ballast change the depth hold sends
HOLD_GAIN = 60e-6       # m^3 per m of depth error
HOLD_DAMPING = 400e-6   # m^3 per m/s of vertical velocity
STILL_SPEED = 0.003     # m/s: inside the dead band and slower than this, nothing changes
TRIM_GAIN = 2e-6        # m^3 per m s: integral action, the trim learnt (README, Controllers)
TRIM_WITHIN = 1.0       # m: the trim is learnt only this close to the target (no wind-up)
LIMIT_MARGIN = 5e-6     # m^3 kept from each tank limit, so the pump never pushes a limit
LEAD_FACTOR = 0.8       # of speed x pump time: the look-ahead of a vertical transit
GLIDE_LEAD_FACTOR = 0.45  # of speed x pump time: the look-ahead of a glide inflection


def lead_distance(speed, volume_change, pump_rate, factor=LEAD_FACTOR):
    """
    Depth (m) covered while the pump moves ``volume_change`` (m^3) at ``pump_rate`` (m^3/s).

    The buoy slows from ``speed`` (m/s) while its net buoyancy passes through zero, and
    covers ``factor`` x speed x pump time meanwhile. The factors are measured against the
    plant (README, Controllers): 0.8 on a vertical transit; 0.45 on a glide inflection,
    where the wings keep turning sink into forward flight and the buoy stops sooner.
    """
    return factor * abs(speed) * abs(volume_change) / pump_rate


@dataclass
class DepthHold:
    """
    Holds a depth (m, + down) with ballast nudges inside a dead band (m), learning the trim.

    The command is trim - HOLD_GAIN x error - HOLD_DAMPING x velocity, rounded to NUDGE
    then clamped LIMIT_MARGIN inside the tank. The trim (the volume believed neutral) starts
    from what it is given and learns by integral action, d(trim)/dt = -trim_gain x error,
    while the depth is within TRIM_WITHIN of the target, clamped to the tank. Inside the dead
    band while slower than STILL_SPEED the last command stands, moved only by what the trim
    has learnt since it was sent; and whenever the rounded command would not change, nothing
    is sent: no chatter, and a command at a limit is never repeated against it.
    """

    target: float
    dead_band: float
    volume_range: tuple          # (light, heavy) m^3
    trim: float = 0.0            # m^3, the volume believed neutral (learnt)
    trim_gain: float = TRIM_GAIN  # m^3 per m s; 0: the trim stays as given
    command: float = None        # m^3, last commanded
    last_time: float = None      # s, of the last update
    commanded_trim: float = 0.0  # m^3, the trim when the last command was sent

    def update(self, depth, velocity, now):
        """Return the ballast volume (m^3) for the depth (m) and velocity (m/s) at ``now`` (s)."""
        error = depth - self.target
        low, high = self.volume_range
        if self.last_time is not None and abs(error) <= TRIM_WITHIN:
            learnt = self.trim - self.trim_gain * error * max(0.0, now - self.last_time)
            self.trim = min(max(learnt, low), high)
        self.last_time = now
        if self.command is not None and abs(error) <= self.dead_band and (
                abs(velocity) < STILL_SPEED):
            wanted = self.command + self.trim - self.commanded_trim
        else:
            wanted = self.trim - HOLD_GAIN * error - HOLD_DAMPING * velocity
        wanted = min(max(round(wanted / NUDGE) * NUDGE, low + LIMIT_MARGIN), high - LIMIT_MARGIN)
        if self.command is None or abs(wanted - self.command) >= NUDGE / 2:
            self.command = wanted
            self.commanded_trim = self.trim
        return self.command
