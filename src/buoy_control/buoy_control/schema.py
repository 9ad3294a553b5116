"""
The mission file schema: every key, its type, unit, range and default (no ROS imports).

A mission file is YAML in the vocabulary of floats and gliders: metres, seconds, kilograms
of net buoyancy, millilitres of ballast and degrees in the file; :mod:`buoy_control.mission`
converts them to SI units and radians. The package README documents the same table.
"""
from dataclasses import dataclass
import math

REQUIRED = object()     # marker: the key has no default
DEGREE = math.pi / 180.0
MILLILITRE = 1e-6


@dataclass(frozen=True)
class Number:
    """A real number in [low, high] (file units); ``scale`` converts to SI."""

    unit: str
    low: float
    high: float
    default: object = REQUIRED
    scale: float = 1.0
    doc: str = ''


@dataclass(frozen=True)
class Integer:
    """A whole number in [low, high]."""

    low: int
    high: int
    default: object = REQUIRED
    doc: str = ''


@dataclass(frozen=True)
class Text:
    """A non-empty string."""

    default: object = REQUIRED
    doc: str = ''


@dataclass(frozen=True)
class Pair:
    """Two numbers [low, high] with low < high, each in [low_bound, high_bound] (file units)."""

    unit: str
    low_bound: float
    high_bound: float
    default: object = REQUIRED
    scale: float = 1.0
    doc: str = ''


@dataclass(frozen=True)
class Section:
    """A mapping of named fields; optional sections take every default when absent."""

    fields: dict
    required: bool = False
    doc: str = ''


TIMEOUT = {'unit': 's', 'low': 1.0, 'high': 1e6}

VEHICLE = Section({
    'pump_rate': Number('mL/s', 0.1, 1000.0, 10.0, MILLILITRE, 'ballast pump flow'),
    'ballast_range': Pair('mL', -10000.0, 10000.0, (-500.0, 500.0), MILLILITRE,
                          'ballast volume limits relative to neutral trim (light, heavy)'),
    'wing_rate': Number('deg/s', 1.0, 360.0, 57.3, DEGREE, 'wing slew rate commanded'),
    'argo_wing_angle': Number('deg', 80.0, 90.0, 90.0, DEGREE, 'wing angle of Argo mode'),
    'water_density': Number('kg/m^3', 950.0, 1100.0, 1025.0, 1.0, 'converts kg to m^3'),
}, doc='what the mission assumes of the vehicle')

LIMITS = Section({
    'max_depth': Number('m', 0.1, 12000.0, doc='over-depth abort threshold'),
    'mission_timeout': Number('s', 1.0, 1e7, doc='mission overtime abort'),
    'stale_after': Section({
        'depth': Number('s', 0.05, 600.0, 1.0),
        'imu': Number('s', 0.05, 600.0, 1.0),
        'hull': Number('s', 0.05, 600.0, 5.0),
        'wing': Number('s', 0.05, 600.0, 1.0),
        'ballast': Number('s', 0.05, 600.0, 2.0),
    }, doc='age after which a sensor is stale (abort)'),
    'imu_frozen_after': Number('s', 0.05, 600.0, 1.0,
                               doc='one IMU reading repeated exactly this long: frozen (abort)'),
    'hull_pressure': Pair('Pa', 1e3, 1e6, (80000.0, 110000.0), 1.0,
                          'allowed internal hull pressure'),
    'stuck': Section({
        'window': Number('s', 1.0, 1e5, 60.0),
        'min_motion': Number('m', 0.001, 100.0, 0.05),
    }, doc='stuck: depth moves less than min_motion over window in a moving phase'),
    'stall': Section({
        'window': Number('s', 1.0, 1e5, 20.0),
        'min_speed': Number('m/s', 0.0001, 1.0, 0.005),
        'min_buoyancy': Number('kg', 0.001, 10.0, 0.03),
    }, doc='stalled: |net buoyancy| >= min_buoyancy but |vertical speed| < min_speed'),
    'heartbeat_timeout': Number('s', 0.1, 600.0, 3.0, doc='mission node silence -> abort'),
    'self_test_timeout': Number(default=20.0, doc='pre-dive self-test', **TIMEOUT),
    'mode_switch_timeout': Number(default=10.0, doc='wing rotation of a mode switch', **TIMEOUT),
    'inflection_timeout': Number(default=60.0, doc='a glider inflection', **TIMEOUT),
    'recovery_timeout': Number(default=120.0, doc='rising off the bottom', **TIMEOUT),
    'bottom_margin': Number('m', 0.0, 100.0, 0.3, doc='this close to water_depth is the bottom'),
    'grounded_rise': Number('m', 0.1, 1000.0, 0.5, doc='rise after a grounding, then hold'),
    'surface_depth': Number('m', 0.0, 10.0, 0.5, doc='shallower than this is the surface'),
}, required=True)

ARGO_PROFILE = Section({
    'park_depth': Number('m', 0.1, 12000.0),
    'park_time': Number('s', 0.0, 1e7),
    'park_dead_band': Number('m', 0.02, 100.0, 0.3),
    'profile_depth': Number('m', 0.1, 12000.0),
    'descent_buoyancy': Number('kg', 0.005, 10.0, 0.1, doc='net buoyancy (heavy) descending'),
    'ascent_rate': Number('m/s', 0.005, 2.0, 0.1, doc='ascent speed; sets the buoyancy'),
    'surface_time': Number('s', 0.0, 1e6, 0.0),
    'cycles': Integer(1, 10000, 1),
    'timeouts': Section({
        'descent': Number(default=None, **TIMEOUT),
        'park': Number(default=None, **TIMEOUT),
        'profile_descent': Number(default=None, **TIMEOUT),
        'ascent': Number(default=None, **TIMEOUT),
        'surface': Number(default=None, **TIMEOUT),
    }, doc='per phase; absent: 2 x the model time + 30 s'),
})

GLIDE = Section({
    'yos': Integer(1, 10000),
    'top': Number('m', 0.0, 12000.0),
    'bottom': Number('m', 0.1, 12000.0),
    'wing_angle': Number('deg', 5.0, 75.0, scale=DEGREE, doc='|alpha_w|: + diving, - climbing'),
    'dive_buoyancy': Number('kg', 0.005, 10.0, doc='net buoyancy (heavy) on the dive'),
    'climb_buoyancy': Number('kg', 0.005, 10.0, doc='net buoyancy (light) on the climb'),
    'yo_timeout': Number(default=None, **TIMEOUT),
})

ASCENT = Section({
    'buoyancy': Number('kg', 0.005, 10.0, None, doc='light; absent: the most the tank gives'),
    'surface_time': Number('s', 0.0, 1e6, 0.0),
    'timeout': Number(default=None, **TIMEOUT),
})

HOLD = Section({
    'depth': Number('m', 0.1, 12000.0),
    'duration': Number('s', 0.0, 1e7),
    'dead_band': Number('m', 0.02, 100.0, 0.3),
    'transit_buoyancy': Number('kg', 0.005, 10.0, 0.1, doc='to get there'),
    'timeout': Number(default=None, **TIMEOUT),
})

SEGMENTS = {'argo_profile': ARGO_PROFILE, 'glide': GLIDE, 'ascent': ASCENT, 'hold': HOLD}

MISSION = Section({
    'name': Text(),
    'water_depth': Number('m', 0.5, 12000.0, doc='depth of the water (the tank: 10 m)'),
    'vehicle': VEHICLE,
    'limits': LIMITS,
    'segments': None,           # a list of one-key mappings, read by the loader
}, required=True)
