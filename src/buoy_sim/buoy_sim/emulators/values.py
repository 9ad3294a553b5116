"""
Physical truth the sensor emulators measure, and a scripted source of it.

An emulator's value source is any callable ``source(now) -> truth``: the device rack passes
one method of its own value source per emulator (``DiveProfile.pressure``, or the plant's
``PlantSource.imu``, ...), tests pass a lambda or a ``ScriptedValues``.
"""
import bisect
from dataclasses import dataclass

from buoy_drivers.conversions import STANDARD_GRAVITY

EARTH_FIELD_NED = (20e-6, 0.0, 45e-6)   # T, the Earth's field (north, east, down), mid latitudes


@dataclass(frozen=True)
class PressureTruth:
    """What the depth transmitter measures."""

    pressure: float = 101325.0      # Pa, absolute, at the pressure port
    temperature: float = 15.0       # degrees Celsius


@dataclass(frozen=True)
class ImuTruth:
    """What the VN-100 measures (defaults: level, at rest, facing north)."""

    yaw: float = 0.0                # rad, 3-2-1 Euler angles of body FRD relative to NED
    pitch: float = 0.0
    roll: float = 0.0
    angular_rate: tuple = (0.0, 0.0, 0.0)          # rad/s, body FRD
    specific_force: tuple = (0.0, 0.0, -STANDARD_GRAVITY)   # m/s^2, body FRD
    magnetic_field: tuple = EARTH_FIELD_NED                 # T, body FRD


@dataclass(frozen=True)
class HullTruth:
    """What the hull board measures inside the hull."""

    internal_pressure: float = 101325.0   # Pa, absolute
    temperature: float = 20.0             # degrees Celsius
    relative_humidity: float = 0.4        # 0..1
    leak: bool = False


class ScriptedValues:
    """Step-wise script: the truth of the latest keyframe at or before now."""

    def __init__(self, keyframes):
        frames = sorted(keyframes, key=lambda frame: frame[0])
        if not frames:
            raise ValueError('a script needs at least one (time, truth) keyframe')
        self._times = [time for time, _ in frames]
        self._truths = [truth for _, truth in frames]

    def __call__(self, now: float):
        return self._truths[max(0, bisect.bisect_right(self._times, now) - 1)]
