"""
The sensors as the drivers deliver them: rate, noise, quantisation and latency (no ROS).

Every figure comes from the code the ROS graph runs, never from a copy of it:

- rates: the drivers' ``rate_hz`` (``buoy_drivers/config/drivers.yaml``);
- noise: the emulators' own defaults (a default-built ``KellerEmulator``, ``Vn100Emulator``,
  ``HullEmulator``, ``DynamixelEmulator``, ``BallastEmulator`` is asked for them);
- quantisation: the Keller's resolution (0.002 % of full scale), the servo's position
  ticks, the decimals the line protocols print (ballast 0.1 mL, hull 1 Pa);
- latency: the serial transfer time of one reading's frames (request and reply for the
  polled Keller and servo, the streamed line otherwise), encoded by the protocol codecs and
  timed at the driver's ``baudrate`` (10 bits a byte).

The depth is converted as the depth driver converts it (its atmospheric pressure, water
density and gravity), so the small mismatch with the plant's own density and gravity that
the graph has, the engine has too.
"""
from dataclasses import dataclass
import math

from buoy_drivers.conversions import depth_from_pressure
from buoy_drivers.protocols import ballast, dynamixel, hull, keller, vn100
from buoy_sim.emulators.ballast_emulator import BallastEmulator
from buoy_sim.emulators.dynamixel_emulator import DynamixelEmulator
from buoy_sim.emulators.hull_emulator import HullEmulator
from buoy_sim.emulators.keller_emulator import KellerEmulator
from buoy_sim.emulators.values import HullTruth
from buoy_sim.emulators.vn100_emulator import Vn100Emulator

BITS_PER_BYTE = 10          # 8N1 serial framing
# The wing driver's poll: one read of the control table from Torque Enable to Present Position.
WING_BLOCK = (dynamixel.TORQUE_ENABLE[0],
              dynamixel.PRESENT_POSITION[0] + dynamixel.PRESENT_POSITION[1]
              - dynamixel.TORQUE_ENABLE[0])
TICK = 2.0 * math.pi / dynamixel.TICKS_PER_REVOLUTION
DRIVERS = {'depth': 'depth_driver', 'imu': 'imu_driver', 'hull': 'hull_driver',
           'wing': 'wing_driver', 'ballast': 'ballast_driver'}


def _frames(name):
    """Return the bytes on the wire for one reading of sensor ``name``."""
    if name == 'depth':
        return (keller.encode(keller.ReadChannelRequest(1, keller.CHANNEL_P1))
                + keller.encode(keller.ReadChannelResponse(1, 1.0, 0)))
    if name == 'imu':
        return vn100.encode(vn100.YmrMeasurement(0.0, 0.0, 0.0, (0.0,) * 3, (0.0,) * 3,
                                                 (0.0,) * 3))
    if name == 'hull':
        truth = HullTruth()
        return hull.encode(hull.HullReading(truth.internal_pressure, truth.temperature,
                                            truth.relative_humidity, False))
    if name == 'wing':
        return (dynamixel.encode(dynamixel.read(1, (WING_BLOCK[0], 1), WING_BLOCK[1]))
                + dynamixel.encode(dynamixel.StatusPacket(1, 0, bytes(WING_BLOCK[1]))))
    return ballast.encode(ballast.BallastReading(0.0, 0.0, 0.0, 0))


@dataclass(frozen=True)
class SensorModel:
    """One sensor: period (s), latency (s) and its noise and quantisation (SI units)."""

    name: str
    period: float
    latency: float
    noise: tuple
    quantum: float


def _decimal_quantum(number, scale):
    """Return the step (SI) of a protocol field printed with ``number.decimals`` digits."""
    decimals = number.decimals[1] if isinstance(number.decimals, tuple) else number.decimals
    return 10.0 ** -decimals * scale


def sensor_models(drivers):
    """{sensor: SensorModel} from the drivers' parameters and the emulators' figures."""
    keller_device = KellerEmulator()
    imu_device = Vn100Emulator()
    hull_device = HullEmulator()
    wing_device = DynamixelEmulator()
    ballast_device = BallastEmulator()
    noise = {
        'depth': (keller_device.noise,),
        'imu': (imu_device.noise[0], imu_device.noise[2]),     # attitude rad, gyro rad/s
        'hull': (hull_device.noise[0],),
        'wing': (wing_device.position_noise_ticks * TICK,),
        'ballast': (ballast_device.volume_noise,),
    }
    quantum = {'depth': keller_device.resolution, 'imu': 0.0,
               'hull': _decimal_quantum(hull.PRESSURE, 1.0), 'wing': TICK,
               'ballast': _decimal_quantum(ballast.VOLUME, 1e-6)}
    models = {}
    for name, node in DRIVERS.items():
        values = drivers[node]
        latency = len(_frames(name)) * BITS_PER_BYTE / values['baudrate']
        models[name] = SensorModel(name, 1.0 / values['rate_hz'], latency, noise[name],
                                   quantum[name])
    return models


def quantised(value, quantum):
    """``value`` rounded to a multiple of ``quantum`` (0: not quantised)."""
    return round(value / quantum) * quantum if quantum else value


class DepthReading:
    """The Keller's pressure, measured and quantised, converted as the depth driver does."""

    def __init__(self, model, driver):
        self.model = model
        self.atmosphere = driver['atmospheric_pressure']
        self.density = driver['water_density']
        self.gravity = driver['gravity']
        self.offset = driver['pressure_offset']

    def __call__(self, pressure, normal):
        """(depth m, pressure Pa) the driver publishes for a true port pressure and one N(0, 1)."""
        measured = quantised(pressure + self.model.noise[0] * normal, self.model.quantum)
        measured += self.offset
        return (depth_from_pressure(measured, self.atmosphere, self.density, self.gravity),
                measured)
