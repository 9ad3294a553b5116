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
    Holds a depth (m, + down) with ballast nudges inside a dead band (m).

    The command is trim - HOLD_GAIN x error - HOLD_DAMPING x velocity, rounded to NUDGE
    then clamped LIMIT_MARGIN inside the tank. Inside the dead band while slower than
    STILL_SPEED, and whenever the rounded command would not change, the last command
    stands: no chatter, and a command at a limit is never repeated against it.
    """

    target: float
    dead_band: float
    volume_range: tuple          # (light, heavy) m^3
    trim: float = 0.0            # m^3, the volume believed neutral
    command: float = None        # m^3, last commanded

    def update(self, depth, velocity):
        """Return the ballast volume (m^3) for the measured depth (m) and velocity (m/s)."""
        error = depth - self.target
        if self.command is not None and abs(error) <= self.dead_band and (
                abs(velocity) < STILL_SPEED):
            return self.command
        wanted = self.trim - HOLD_GAIN * error - HOLD_DAMPING * velocity
        low, high = self.volume_range
        wanted = min(max(round(wanted / NUDGE) * NUDGE, low + LIMIT_MARGIN), high - LIMIT_MARGIN)
        if self.command is None or abs(wanted - self.command) >= NUDGE / 2:
            self.command = wanted
        return self.command
