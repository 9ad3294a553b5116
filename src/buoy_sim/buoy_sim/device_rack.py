"""
The five emulated serial devices of the buoy behind ptys, and a scripted value source (no ROS).

:class:`DeviceRack` starts a Keller depth transmitter, a VN-100 IMU, the hull board, the
wing servo and the ballast pump, each behind a :class:`~buoy_sim.emulators.pty_bridge.PtyBridge`
whose stable symlink is ``<device_dir>/<name>`` (depth, imu, hull, wing, ballast), and maps
InjectFault requests onto the emulators' fault API. What the sensors measure comes from a
*value source*: any object with ``pressure(t)``, ``imu(t)`` and ``hull(t)`` returning the
emulators' truth dataclasses (``t`` in seconds since the rack started):
:class:`buoy_sim.plant_source.PlantSource` (the dynamics plant, which in turn flies the
servo's and pump's actual positions, see :meth:`DeviceRack.actuators`) or the scripted
:class:`DiveProfile`.
"""
from dataclasses import dataclass
import math
import os
import time

from buoy_drivers.conversions import STANDARD_GRAVITY
from buoy_sim.emulators.ballast_emulator import BallastEmulator
from buoy_sim.emulators.dynamixel_emulator import DynamixelEmulator
from buoy_sim.emulators.hull_emulator import HullEmulator
from buoy_sim.emulators.keller_emulator import KellerEmulator
from buoy_sim.emulators.pty_bridge import PtyBridge
from buoy_sim.emulators.values import HullTruth, ImuTruth, PressureTruth
from buoy_sim.emulators.vn100_emulator import Vn100Emulator

DEVICES = ('depth', 'imu', 'hull', 'wing', 'ballast')


@dataclass(frozen=True)
class DiveProfile:
    """
    A slow, repeating dive and climb: scripted motion for the drivers' tests (no plant).

    Depth follows ``max_depth * (1 - cos(2 pi t / period)) / 2``: 0 m at t = 0, ``max_depth``
    at half a period, back at the surface after one. The buoy pitches nose-down by
    ``pitch_amplitude`` while diving and nose-up while climbing (pitch proportional to the
    vertical velocity), turns slowly at ``yaw_rate``, and the specific force is gravity
    seen in the pitched body frame. Pressure = p_atm + rho g depth; hull air is constant.
    """

    max_depth: float = 5.0                   # m
    period: float = 120.0                    # s for one dive and climb
    pitch_amplitude: float = math.radians(10.0)
    yaw_rate: float = math.radians(1.0)      # rad/s
    atmospheric_pressure: float = 101325.0   # Pa
    water_density: float = 1025.0            # kg/m^3
    water_temperature: float = 15.0          # degC

    def __post_init__(self):
        if self.max_depth < 0 or self.period <= 0:
            raise ValueError(
                f'DiveProfile needs max_depth >= 0 and period > 0, '
                f'got {self.max_depth}, {self.period}'
            )

    def depth(self, t: float) -> float:
        """Return the depth at ``t`` s, m positive down: 0 to max_depth and back, a cosine."""
        return self.max_depth * (1.0 - math.cos(2.0 * math.pi * t / self.period)) / 2.0

    def pressure(self, t: float) -> PressureTruth:
        """Return the truth at ``t`` s: absolute pressure, Pa, and the water temperature."""
        return PressureTruth(
            self.atmospheric_pressure + self.water_density * STANDARD_GRAVITY * self.depth(t),
            self.water_temperature,
        )

    def imu(self, t: float) -> ImuTruth:
        """Return the VN-100 truth at ``t`` s (NED/FRD): nose-down while diving, yawing."""
        phase = 2.0 * math.pi * t / self.period
        pitch = -self.pitch_amplitude * math.sin(phase)          # NED pitch: nose-up positive
        pitch_rate = -self.pitch_amplitude * math.cos(phase) * 2.0 * math.pi / self.period
        yaw = math.remainder(self.yaw_rate * t, 2.0 * math.pi)
        g = STANDARD_GRAVITY
        specific_force = (g * math.sin(pitch), 0.0, -g * math.cos(pitch))   # body FRD, no roll
        return ImuTruth(
            yaw=yaw,
            pitch=pitch,
            roll=0.0,
            angular_rate=(0.0, pitch_rate, self.yaw_rate),
            specific_force=specific_force,
        )

    def hull(self, t: float) -> HullTruth:
        """Return the hull truth: constant, dry."""
        return HullTruth()


class DeviceRack:
    """
    Run the emulators on ptys in ``device_dir``; ``stop()`` removes every pty link.

    ``clock`` (s) is the devices' time: the monotonic clock, or the plant's simulation clock
    running ``speed`` times faster than the wall clock. ``devices`` picks which of the five
    appear (all by default; hardware in the loop leaves the servo and pump to the bench).
    """

    def __init__(self, device_dir: str, values=None, clock=time.monotonic, seed: int = 0,
                 speed: float = 1.0, devices=DEVICES):
        unknown = sorted(set(devices) - set(DEVICES))
        if unknown:
            raise ValueError(f"unknown device '{unknown[0]}'; devices: {', '.join(DEVICES)}")
        self.device_dir = os.path.abspath(device_dir)
        self.values = values or DiveProfile()
        self.clock = clock
        self.speed = speed
        self.devices = tuple(device for device in DEVICES if device in devices)
        self._start = clock()
        elapsed = self.elapsed
        self.emulators = {
            'depth': KellerEmulator(
                values=lambda now: self.values.pressure(elapsed(now)), seed=seed
            ),
            'imu': Vn100Emulator(values=lambda now: self.values.imu(elapsed(now)), seed=seed + 1),
            'hull': HullEmulator(values=lambda now: self.values.hull(elapsed(now)), seed=seed + 2),
            'wing': DynamixelEmulator(seed=seed + 3),
            'ballast': BallastEmulator(seed=seed + 4),
        }
        self.bridges = {}

    def elapsed(self, now: float) -> float:
        """Return the seconds of ``clock`` since the rack was made."""
        return now - self._start

    def path(self, device: str) -> str:
        """Return the path of ``device``'s pty link."""
        return os.path.join(self.device_dir, device)

    def start(self) -> 'DeviceRack':
        """Start every emulator behind its pty link; FileExistsError if a path is not a link."""
        os.makedirs(self.device_dir, exist_ok=True)
        for device in self.devices:
            if os.path.lexists(self.path(device)) and not os.path.islink(self.path(device)):
                self.stop()
                raise FileExistsError(
                    f'{self.path(device)} exists and is not a device link: remove it'
                )
            try:
                self.bridges[device] = PtyBridge(self.emulators[device], self.path(device),
                                                 self.clock, self.speed).start()
            except OSError:
                self.stop()
                raise
        return self

    def stop(self) -> None:
        """Stop the emulators and remove their pty links."""
        for bridge in self.bridges.values():
            bridge.stop()
        self.bridges.clear()

    def actuators(self, now: float) -> tuple:
        """
        Return (wing angle rad, ballast volume m^3) of the servo and pump at clock time ``now``.

        The emulators own the actuator dynamics (slew, flow, limits, overload, stall); this
        advances their models to ``now`` and reads them, for a plant driven by them.
        """
        def servo_angle(emulator):
            emulator.servo.step(now)
            return emulator.servo.angle

        def pump_volume(emulator):
            emulator.pump.step(now)
            return emulator.pump.volume

        return self._call('wing', servo_angle), self._call('ballast', pump_volume)

    def _call(self, device: str, function):
        bridge = self.bridges.get(device)
        return bridge.call(function) if bridge is not None else function(self.emulators[device])

    def inject(self, device: str, fault: str, duration: float = 0.0, value: float = 0.0) -> str:
        """
        Inject ``fault`` into ``device``; return what was done.

        ValueError naming a bad argument.
        """
        if device not in self.bridges:
            raise ValueError(f"unknown device '{device}'; devices: {', '.join(self.devices)}")
        self.bridges[device].inject(fault, duration, value)
        lasting = f'for {duration:g} s' if duration > 0 else 'until cleared'
        return (
            f'{device}: cleared all faults' if fault == 'clear' else f'{device}: {fault} {lasting}'
        )

    def __enter__(self):
        return self.start()

    def __exit__(self, *exc):
        self.stop()
