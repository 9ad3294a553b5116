"""
The power model: pump, servo and hotel load, integrated over a flight (no ROS).

Power over an interval:

- pump, while it moves water: ``running_power``, plus, when it pushes water out (the
  ballast getting lighter), the hydraulic power ``p_gauge * |flow| / efficiency`` with
  ``p_gauge`` the sea's pressure at the pressure port above the atmosphere;
- servo: ``moving_power`` while the wing turns, ``holding_power`` while it stands with
  torque on, nothing with torque off;
- hotel: ``power``, always.

The parameters live in ``config/energy.yaml`` (each with its source); a user file overrides
them key by key. One model for every user: the campaign engine integrates it over its plant
steps, the demo's summary (``buoy_log.summary``) over a bag's actuator states. Energy is
reported per flight, per phase and per cycle (an Argo cycle or a glide yo), and the
battery's ``capacity`` gives the endurance in cycles.
"""
import math
from pathlib import Path

from .params import ParameterError, read_mapping

JOULES_PER_WH = 3600.0
SCHEMA = {'pump': ('efficiency', 'running_power'),
          'servo': ('moving_power', 'holding_power'),
          'hotel': ('power',),
          'battery': ('capacity',)}
DEVICES = ('pump', 'servo', 'hotel')
EXPECTED = f'expected sections {", ".join(SCHEMA)}'


def default_energy_file():
    """Return the energy.yaml shipped with buoy_model (source tree or installed share)."""
    source = Path(__file__).resolve().parents[1] / 'config' / 'energy.yaml'
    if source.is_file():
        return source
    from ament_index_python.packages import get_package_share_directory
    return Path(get_package_share_directory('buoy_model')) / 'config' / 'energy.yaml'


def load_energy_parameters(path=None):
    """{section.key: value} of energy.yaml, then of ``path``; a ParameterError names the key."""
    values = {}
    sources = [default_energy_file()] + ([path] if path is not None else [])
    for source in sources:
        for section, entries in read_mapping(source, EXPECTED).items():
            if section not in SCHEMA or not isinstance(entries, dict):
                raise ParameterError(f'{source}: unknown section {section!r}; known: '
                                     f'{", ".join(SCHEMA)}')
            for key, value in entries.items():
                if key not in SCHEMA[section]:
                    raise ParameterError(f'{source}: unknown key {section}.{key}; known: '
                                         f'{", ".join(SCHEMA[section])}')
                if isinstance(value, bool) or not isinstance(value, (int, float)) or not (
                        math.isfinite(value) and value >= 0):
                    raise ParameterError(f'{source}: {section}.{key} must be a number >= 0, '
                                         f'got {value!r}')
                values[f'{section}.{key}'] = float(value)
    if not 0.0 < values['pump.efficiency'] <= 1.0:
        raise ParameterError(f'pump.efficiency must be in (0, 1], got '
                             f'{values["pump.efficiency"]}')
    return values


class PowerModel:
    """Integrates the power of each device, per phase (phases named by their callers)."""

    def __init__(self, values):
        self.values = values
        self.efficiency = values['pump.efficiency']
        self.running = values['pump.running_power']
        self.moving = values['servo.moving_power']
        self.holding = values['servo.holding_power']
        self.hotel = values['hotel.power']
        self.energy = dict.fromkeys(DEVICES, 0.0)
        self.by_phase = {}
        self.last_power = 0.0

    @classmethod
    def load(cls, path=None):
        """Make a PowerModel of energy.yaml overlaid by ``path``."""
        return cls(load_energy_parameters(path))

    def add(self, pump_running, pumped_out, gauge_pressure, servo_moving, torque_enabled,
            duration, phase):
        """
        Integrate ``duration`` s in ``phase``.

        ``pump_running``: s the pump moved water; ``pumped_out``: m^3 it pushed out against
        ``gauge_pressure`` (Pa at the port); ``servo_moving``: s the wing turned.
        """
        pump = self.running * pump_running + gauge_pressure * pumped_out / self.efficiency
        servo = (self.moving * servo_moving + self.holding * (duration - servo_moving)
                 if torque_enabled else 0.0)
        hotel = self.hotel * duration
        self.energy['pump'] += pump
        self.energy['servo'] += servo
        self.energy['hotel'] += hotel
        self.by_phase[phase] = self.by_phase.get(phase, 0.0) + pump + servo + hotel
        self.last_power = (pump + servo + hotel) / duration

    def measures(self, cycles, phases=()):
        """
        Return the energy (J): the total, by device, by phase, per cycle; the endurance.

        ``energy_<phase>_J`` for each phase integrated and each of ``phases`` (0 if never in
        it); ``energy_per_cycle_J`` and ``endurance_cycles`` are NaN without a cycle.
        """
        total = sum(self.energy.values())
        found = {'energy_J': total}
        for device, value in self.energy.items():
            found[f'energy_{device}_J'] = value
        for phase in list(phases) + [p for p in self.by_phase if p not in phases]:
            found[f'energy_{phase}_J'] = self.by_phase.get(phase, 0.0)
        per_cycle = total / cycles if cycles else math.nan
        found['cycles'] = float(cycles)
        found['energy_per_cycle_J'] = per_cycle
        capacity = self.values['battery.capacity'] * JOULES_PER_WH
        found['endurance_cycles'] = capacity / per_cycle if cycles else math.nan
        return found
