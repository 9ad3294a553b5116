"""
Plant parameters: the default ROS parameters file, key-by-key overrides, validation, packing.

The model's parameters live in ``config/model.yaml``, a standard ROS 2 parameters file whose
node ``/**`` holds them as nested sections (``vehicle.mass``, ``wing.chord``, ...); a user
file (for example the plant node's) names them under ``/**`` or ``plant``. They keep a form
a ROS parameter can hold: a value that is derived unless given (``vehicle.hull_volume``,
``hydrodynamics.normal_force_90``) is 0 for "derived", and ``environment.density_profile``
is a flat list ``[depth, density, ...]``.
"""
from dataclasses import dataclass
import math
import os
from pathlib import Path

import numpy as np
import yaml

from . import kernel


class ParameterError(ValueError):
    """A parameter is unknown, malformed or out of its allowed range."""


@dataclass(frozen=True)
class Spec:
    """Allowed values of one parameter: a closed numeric range or a set of choices."""

    low: float = -math.inf
    high: float = math.inf
    unit: str = ''
    nullable: bool = False
    choices: tuple = ()
    kind: str = 'number'   # number | choice | path | profile


HALF_PI = math.pi / 2
NODE_NAME = 'plant'
ROS_PARAMETERS = 'ros__parameters'
SCHEMA = {
    'vehicle': {
        'mass': Spec(0.1, 1000.0, 'kg'),
        'pitch_inertia': Spec(1e-3, 1000.0, 'kg m^2'),
        'span': Spec(0.01, 20.0, 'm'),
        'hull_diameter': Spec(0.01, 10.0, 'm'),
        'pendulum_mass': Spec(0.0, 1000.0, 'kg'),
        'pendulum_offset': Spec(0.0, 5.0, 'm'),
        'hull_volume': Spec(1e-5, 100.0, 'm^3', nullable=True),
        'sphere_added_mass_coefficient': Spec(0.0, 2.0),
    },
    'wing': {
        'chord': Spec(0.005, 2.0, 'm'),
        'hinge': Spec(0.0, 1.0, 'of chord'),
        'added_mass_coefficient': Spec(0.0, 2.0),
    },
    'hydrodynamics': {
        'model': Spec(kind='choice', choices=('quasi_steady', 'table')),
        'table_file': Spec(kind='path'),
        'zero_lift_drag': Spec(0.0, 1.0),
        'oswald_efficiency': Spec(0.1, 1.0),
        'stall_angle': Spec(0.01, 0.7, 'rad'),
        'stall_width': Spec(0.001, 0.5, 'rad'),
        'normal_force_90': Spec(0.1, 3.0, nullable=True),
        'sphere_drag_factor': Spec(0.1, 5.0),
        'lift_factor': Spec(0.1, 5.0),
        'wing_drag_factor': Spec(0.1, 5.0),
        'pitch_damping': Spec(0.0, 10.0, 'N m s^2'),
    },
    'environment': {
        'water_depth': Spec(0.5, 12000.0, 'm'),
        'density': Spec(950.0, 1100.0, 'kg/m^3'),
        'density_profile': Spec(950.0, 1100.0, 'kg/m^3', kind='profile'),
        'current': Spec(-5.0, 5.0, 'm/s'),
        'current_profile': Spec(-5.0, 5.0, 'm/s', kind='profile'),
        'gravity': Spec(9.7, 9.9, 'm/s^2'),
        'kinematic_viscosity': Spec(1e-7, 1e-4, 'm^2/s'),
        'atmospheric_pressure': Spec(5e4, 1.2e5, 'Pa'),
        'surface_damping_ratio': Spec(0.0, 2.0),
        'bottom_stiffness': Spec(1e2, 1e6, 'N/m'),
        'bottom_damping_ratio': Spec(0.0, 5.0),
        'bottom_friction': Spec(0.0, 2.0),
        'bottom_friction_speed': Spec(1e-4, 1.0, 'm/s'),
    },
    'actuators': {
        'wing_max_rate': Spec(0.01, 20.0, 'rad/s'),
        'wing_min_angle': Spec(-HALF_PI, 0.0, 'rad'),
        'wing_max_angle': Spec(0.0, HALF_PI, 'rad'),
        'wing_deadband': Spec(0.0, 0.2, 'rad'),
        'ballast_flow_rate': Spec(1e-7, 1e-2, 'm^3/s'),
        'ballast_min_volume': Spec(-0.1, 0.0, 'm^3'),
        'ballast_max_volume': Spec(0.0, 0.1, 'm^3'),
    },
    'sensors': {
        'pressure_port_x': Spec(-5.0, 5.0, 'm'),
        'pressure_port_z': Spec(-5.0, 5.0, 'm'),
    },
}


def default_parameter_file():
    """Return the model.yaml shipped with buoy_model (source tree or installed share directory)."""
    source = Path(__file__).resolve().parents[1] / 'config' / 'model.yaml'
    if source.is_file():
        return source
    try:
        from ament_index_python.packages import get_package_share_directory
    except ImportError as error:
        raise FileNotFoundError(
            'buoy_model config/model.yaml not found next to the sources and '
            'ament_index_python is not available') from error
    return Path(get_package_share_directory('buoy_model')) / 'config' / 'model.yaml'


def read_mapping(path, expected):
    """Return the YAML mapping in ``path`` ({} if empty); a ParameterError names the file."""
    try:
        with open(path, encoding='utf-8') as stream:
            data = yaml.safe_load(stream) or {}
    except OSError as error:
        raise ParameterError(f'{path}: cannot read: {error.strerror}') from error
    except yaml.YAMLError as error:
        raise ParameterError(f'{path}: not valid YAML: {error}') from error
    if not isinstance(data, dict):
        raise ParameterError(f'{path}: {expected}')
    return data


def _read_yaml(path):
    """
    Return the model sections of a ROS parameters file (node ``/**`` then ``plant``.

    In that order).

    Entries of ``ros__parameters`` that are mappings are model sections; the others are the
    plant node's own parameters (speed, step_rate, ...) and are left to the node.
    """
    try:
        with open(path, encoding='utf-8') as stream:
            data = yaml.safe_load(stream)
    except yaml.YAMLError as error:
        raise ParameterError(f'{path}: not valid YAML: {error}') from error
    except OSError as error:
        raise ParameterError(f'{path}: cannot read: {error.strerror}') from error
    if data is None:
        return {}
    nodes = (
        [data.get(name) for name in ('/**', NODE_NAME, '/' + NODE_NAME)]
        if isinstance(data, dict)
        else []
    )
    blocks = [node.get(ROS_PARAMETERS) for node in nodes if isinstance(node, dict)]
    if not any(isinstance(block, dict) for block in blocks):
        raise ParameterError(
            f'{path}: not a ROS 2 parameters file for the plant: '
            f'expected "{NODE_NAME}:" (or "/**:") '
            f'with "{ROS_PARAMETERS}:" holding the sections {", ".join(SCHEMA)}'
        )
    sections = {}
    for block in blocks:
        for name, entries in (block or {}).items():
            if isinstance(entries, dict):
                sections.setdefault(name, {}).update(entries)
    return sections


def _merge(base, override, origin):
    """Overlay ``override`` (nested dict) on ``base``; unknown sections or keys are errors."""
    for section, entries in override.items():
        if section not in SCHEMA:
            raise ParameterError(
                f'{origin}: unknown section {section!r}; known: {", ".join(SCHEMA)}')
        if not isinstance(entries, dict):
            raise ParameterError(f'{origin}: section {section!r} must be a mapping')
        for key, value in entries.items():
            if key not in SCHEMA[section]:
                raise ParameterError(
                    f'{origin}: unknown key {section}.{key}; known keys of {section}: '
                    f'{", ".join(SCHEMA[section])}')
            base[section][key] = value


def _check_number(name, value, spec):
    if spec.nullable and (value is None or (value == 0 and not isinstance(value, bool))):
        return None         # derived (0 in a parameters file, None from Python)
    if value is None:
        raise ParameterError(f'{name} must be a number in [{spec.low:g}, {spec.high:g}] '
                             f'{spec.unit}, got null')
    if isinstance(value, str):
        # PyYAML reads exponents without a dot or sign (2.5e4) as strings.
        try:
            value = float(value)
        except ValueError:
            pass
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ParameterError(f'{name} must be a number in [{spec.low:g}, {spec.high:g}] '
                             f'{spec.unit}, got {value!r}')
    value = float(value)
    if not (spec.low <= value <= spec.high):
        derived = ', or 0 for derived' if spec.nullable else ''
        raise ParameterError(f'{name} = {value:g} is out of range: allowed '
                             f'[{spec.low:g}, {spec.high:g}] {spec.unit}'.rstrip() + derived)
    return value


def _check_profile(name, value, spec):
    """
    Return a flat list [depth_m, value, ...] -> [(depth, value), ...].

    Depths increasing; the values in ``spec``'s range and unit.
    """
    what = name.rpartition('.')[2].replace('_profile', '')
    if not isinstance(value, (list, tuple)) or len(value) % 2:
        raise ParameterError(f'{name} must be a flat list of depth_m, {what}_{spec.unit} pairs '
                             f'(an even count of numbers), got {value!r}')
    rows = []
    for index in range(0, len(value), 2):
        row = index // 2
        depth = _check_number(f'{name}[{row}] depth', value[index], Spec(0.0, 12000.0, 'm'))
        number = _check_number(f'{name}[{row}] {what}', value[index + 1], spec)
        if rows and depth <= rows[-1][0]:
            raise ParameterError(f'{name}: depths must increase strictly (row {row})')
        rows.append((depth, number))
    return rows


def ros_value(spec, value):
    """
    Return a validated value in the form a ROS parameter holds (None -> 0.0, profile rows.

    Flat).
    """
    if spec.kind == 'profile':
        return [float(number) for row in value for number in row]
    if spec.kind == 'number':
        return 0.0 if value is None else float(value)
    return value


class PlantParameters:
    """Validated plant parameters; ``params['wing.chord']`` reads one value."""

    def __init__(self, values, base_dir):
        self._values = values
        self.base_dir = Path(base_dir)

    def __getitem__(self, dotted):
        section, key = dotted.split('.')
        return self._values[section][key]

    def as_dict(self):
        """Nested copy of all values (for logging or writing back to YAML)."""
        return {section: dict(entries) for section, entries in self._values.items()}

    def ros_values(self):
        """``{'section.key': value}`` in ROS parameter form (see :func:`ros_value`)."""
        return {f'{section}.{key}': ros_value(SCHEMA[section][key], value)
                for section, entries in self._values.items() for key, value in entries.items()}

    @property
    def aspect_ratio(self):
        """Exposed wing span over chord (the wings start at the hull surface)."""
        return self.wing_span / self['wing.chord']

    @property
    def wing_span(self):
        """Exposed span of the two wings together, W - d."""
        return self['vehicle.span'] - self['vehicle.hull_diameter']

    @property
    def sphere_volume(self):
        """Volume of the spherical hull, m^3."""
        return math.pi / 6.0 * self['vehicle.hull_diameter'] ** 3

    @property
    def buoyant_mass(self):
        """Water mass the hull displaces at the reference density (kg); neutral by default."""
        given = self['vehicle.hull_volume']
        return given * self.reference_density if given is not None else self['vehicle.mass']

    @property
    def reference_density(self):
        """Density at the surface: that of the profile's first row, else the constant."""
        profile = self['environment.density_profile']
        return profile[0][1] if profile else self['environment.density']

    def profile_array(self):
        """
        (3, K) array of depths, densities and profile currents for the kernel.

        One column per depth of either profile (K = 1 when neither is given): both are
        linear between their depths and clamped beyond them, so sampling each at the union
        of the depths gives the same functions.
        """
        density = self['environment.density_profile'] or [(0.0, self['environment.density'])]
        current = self['environment.current_profile'] or [(0.0, 0.0)]
        depths = sorted({depth for depth, _ in density} | {depth for depth, _ in current})

        def sample(rows, depth):
            return float(np.interp(depth, [d for d, _ in rows], [v for _, v in rows]))

        return np.ascontiguousarray(np.array(
            [depths, [sample(density, d) for d in depths], [sample(current, d) for d in depths]],
            dtype=float))

    def table_path(self):
        """Absolute path of the coefficient table (relative names are from the YAML's folder)."""
        name = self['hydrodynamics.table_file']
        path = Path(os.path.expanduser(name))
        return path if path.is_absolute() else self.base_dir / path

    def pack(self, hydrodynamics_on=True):
        """Return the flat float vector the kernel reads (indices in kernel.py)."""
        p = np.zeros(kernel.N_PARAMETERS)
        mass = self['vehicle.mass']
        radius = self['vehicle.hull_diameter'] / 2.0
        chord = self['wing.chord']
        rho = self.reference_density
        p[kernel.MASS] = mass
        p[kernel.INERTIA] = self['vehicle.pitch_inertia']
        p[kernel.PENDULUM_STATIC] = self['vehicle.pendulum_mass'] * self['vehicle.pendulum_offset']
        p[kernel.GRAVITY] = self['environment.gravity']
        p[kernel.RADIUS] = radius
        p[kernel.SPHERE_AREA] = math.pi * radius ** 2
        p[kernel.BUOYANT_MASS] = self.buoyant_mass
        p[kernel.REFERENCE_DENSITY] = rho
        p[kernel.SPHERE_ADDED_MASS] = (self['vehicle.sphere_added_mass_coefficient']
                                       * rho * self.sphere_volume)
        wing_added_mass = (self['wing.added_mass_coefficient']
                           * rho * math.pi * chord ** 2 * self.wing_span / 4.0)
        p[kernel.WING_ADDED_MASS] = wing_added_mass
        # Flat plate about its mid-chord (pi rho c^4 b / 128) moved to the hinge.
        offset = (0.5 - self['wing.hinge']) * chord
        p[kernel.WING_ADDED_INERTIA] = (self['wing.added_mass_coefficient'] * rho * math.pi
                                        * chord ** 4 * self.wing_span / 128.0
                                        + wing_added_mass * offset ** 2)
        p[kernel.WING_AREA] = chord * self.wing_span
        p[kernel.CHORD] = chord
        p[kernel.HINGE] = self['wing.hinge']
        p[kernel.VISCOSITY] = self['environment.kinematic_viscosity']
        p[kernel.SPHERE_DRAG_FACTOR] = self['hydrodynamics.sphere_drag_factor']
        p[kernel.PITCH_DAMPING] = self['hydrodynamics.pitch_damping']
        p[kernel.WATER_DEPTH] = self['environment.water_depth']
        p[kernel.CURRENT] = self['environment.current']
        p[kernel.SURFACE_DAMPING_RATIO] = self['environment.surface_damping_ratio']
        stiffness = self['environment.bottom_stiffness']
        p[kernel.BOTTOM_STIFFNESS] = stiffness
        p[kernel.BOTTOM_DAMPING] = (2.0 * self['environment.bottom_damping_ratio']
                                    * math.sqrt(stiffness * (mass + p[kernel.SPHERE_ADDED_MASS])))
        p[kernel.BOTTOM_FRICTION] = self['environment.bottom_friction']
        p[kernel.FRICTION_SPEED] = self['environment.bottom_friction_speed']
        p[kernel.HYDRODYNAMICS_ON] = 1.0 if hydrodynamics_on else 0.0
        return p


def _validate(values):
    checked = {}
    for section, specs in SCHEMA.items():
        checked[section] = {}
        for key, spec in specs.items():
            name = f'{section}.{key}'
            if key not in values[section] and spec.kind != 'profile':   # a profile may be unset
                raise ParameterError(f'{name} is missing from the parameter files')
            value = values[section].get(key, [])
            if spec.kind == 'choice':
                if value not in spec.choices:
                    raise ParameterError(f'{name} = {value!r}: allowed values are '
                                         f'{", ".join(spec.choices)}')
            elif spec.kind == 'path':
                if not isinstance(value, str):
                    raise ParameterError(f'{name} must be a file name (string), got {value!r}')
            elif spec.kind == 'profile':
                value = _check_profile(name, value, spec)
            else:
                value = _check_number(name, value, spec)
            checked[section][key] = value
    _check_relations(checked)
    return checked


def _check_relations(v):
    """Constraints between parameters, each error naming both keys."""
    vehicle, wing = v['vehicle'], v['wing']
    radius = vehicle['hull_diameter'] / 2.0
    exposed = vehicle['span'] - vehicle['hull_diameter']
    if exposed <= 0.0:
        raise ParameterError(f'vehicle.span = {vehicle["span"]:g} m must exceed '
                             f'vehicle.hull_diameter = {vehicle["hull_diameter"]:g} m')
    if wing['chord'] >= vehicle['span']:
        raise ParameterError(f'wing.chord = {wing["chord"]:g} m must be smaller than '
                             f'vehicle.span = {vehicle["span"]:g} m')
    if wing['chord'] > exposed:
        raise ParameterError(f'wing.chord = {wing["chord"]:g} m must not exceed the exposed '
                             f'span vehicle.span - vehicle.hull_diameter = {exposed:g} m')
    if vehicle['pendulum_mass'] > vehicle['mass']:
        raise ParameterError(f'vehicle.pendulum_mass = {vehicle["pendulum_mass"]:g} kg must '
                             f'not exceed vehicle.mass = {vehicle["mass"]:g} kg')
    if vehicle['pendulum_offset'] >= radius:
        raise ParameterError(f'vehicle.pendulum_offset = {vehicle["pendulum_offset"]:g} m '
                             f'must lie inside the hull (< hull_diameter / 2 = {radius:g} m)')
    if v['environment']['water_depth'] <= vehicle['hull_diameter']:
        raise ParameterError(f'environment.water_depth = {v["environment"]["water_depth"]:g} m '
                             f'must exceed vehicle.hull_diameter')
    act = v['actuators']
    if v['hydrodynamics']['model'] == 'table' and not v['hydrodynamics']['table_file']:
        raise ParameterError('hydrodynamics.model = table needs hydrodynamics.table_file')
    if act['wing_min_angle'] >= act['wing_max_angle']:
        raise ParameterError('actuators.wing_min_angle must be below actuators.wing_max_angle')
    if act['ballast_min_volume'] >= act['ballast_max_volume']:
        raise ParameterError(
            'actuators.ballast_min_volume must be below actuators.ballast_max_volume')


def load_parameters(path=None, overrides=None):
    """
    Defaults from model.yaml, then a user parameters file ``path``, then a dict ``overrides``.

    ``path`` is a ROS 2 parameters file like model.yaml (only the keys to change).
    ``overrides`` uses dotted keys, e.g. ``{'wing.chord': 0.12}``. Relative table file
    names are resolved from the folder of the file that set them last (from the working
    directory when an override sets them).
    """
    default = default_parameter_file()
    values = {section: {} for section in SCHEMA}
    _merge(values, _read_yaml(default), str(default))
    base_dir = default.parent
    if path is not None:
        user = _read_yaml(path)
        _merge(values, user, str(path))
        if 'table_file' in user.get('hydrodynamics', {}):
            base_dir = Path(path).resolve().parent
    for dotted, value in (overrides or {}).items():
        section, _, key = dotted.partition('.')
        _merge(values, {section: {key: value}}, 'override')
        if dotted == 'hydrodynamics.table_file':
            base_dir = Path.cwd()
    return PlantParameters(_validate(values), base_dir)
