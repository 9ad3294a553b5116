"""
The power model: pump, servo and hotel load, integrated over a run (no ROS).

Power at each plant step:

- pump, while it moves water: ``running_power``, plus, when it pushes water out (the
  ballast getting lighter), the hydraulic power ``p_gauge * |flow| / efficiency`` with
  ``p_gauge`` the sea's pressure at the pressure port above the atmosphere;
- servo: ``moving_power`` while the wing turns, ``holding_power`` while it stands with
  torque on, nothing with torque off;
- hotel: ``power``, always.

The parameters live in ``config/energy.yaml`` (each with its source); a user file overrides
them key by key. Energy is reported per run, per phase and per cycle (an Argo cycle or a
glide yo), and the battery's ``capacity`` gives the endurance in cycles.
"""
import math

from buoy_control.phases import Phase, phase_name

from .configuration import ConfigurationError, read_mapping, share_file
from .stepper import PUMP_RUNNING, PUMPED_OUT, SERVO_MOVING

JOULES_PER_WH = 3600.0
SCHEMA = {'pump': ('efficiency', 'running_power'),
          'servo': ('moving_power', 'holding_power'),
          'hotel': ('power',),
          'battery': ('capacity',)}
EXPECTED = f'expected sections {", ".join(SCHEMA)}'


def load_energy_parameters(path=None):
    """{section.key: value} of energy.yaml, then of ``path``; errors name the file and key."""
    values = {}
    sources = [share_file('buoy_campaign', 'config', 'energy.yaml')]
    if path is not None:
        sources.append(path)
    for source in sources:
        for section, entries in read_mapping(source, EXPECTED).items():
            if section not in SCHEMA or not isinstance(entries, dict):
                raise ConfigurationError(f'{source}: unknown section {section!r}; known: '
                                         f'{", ".join(SCHEMA)}')
            for key, value in entries.items():
                if key not in SCHEMA[section]:
                    raise ConfigurationError(f'{source}: unknown key {section}.{key}; known: '
                                             f'{", ".join(SCHEMA[section])}')
                if isinstance(value, bool) or not isinstance(value, (int, float)) or not (
                        math.isfinite(value) and value >= 0):
                    raise ConfigurationError(f'{source}: {section}.{key} must be a number '
                                             f'>= 0, got {value!r}')
                values[f'{section}.{key}'] = float(value)
    if not 0.0 < values['pump.efficiency'] <= 1.0:
        raise ConfigurationError(f'pump.efficiency must be in (0, 1], got '
                                 f'{values["pump.efficiency"]}')
    return values


class PowerModel:
    """Integrates the power of each device, per phase."""

    def __init__(self, values):
        self.values = values
        self.efficiency = values['pump.efficiency']
        self.running = values['pump.running_power']
        self.moving = values['servo.moving_power']
        self.holding = values['servo.holding_power']
        self.hotel = values['hotel.power']
        self.energy = {'pump': 0.0, 'servo': 0.0, 'hotel': 0.0}
        self.by_phase = {}
        self.last_power = 0.0

    @classmethod
    def load(cls, path=None):
        """Make a PowerModel of energy.yaml overlaid by ``path``."""
        return cls(load_energy_parameters(path))

    def add(self, totals, gauge_pressure, torque_enabled, duration, phase):
        """
        Integrate ``duration`` s in ``phase`` from the actuators' totals over it.

        ``totals``: what :func:`buoy_campaign.stepper.actuator_steps` added (volume pushed
        out, pump running time, wing moving time); ``gauge_pressure`` (Pa) at the port.
        """
        pump = (self.running * totals[PUMP_RUNNING]
                + gauge_pressure * totals[PUMPED_OUT] / self.efficiency)
        moving = totals[SERVO_MOVING]
        servo = (self.moving * moving + self.holding * (duration - moving)
                 if torque_enabled else 0.0)
        hotel = self.hotel * duration
        self.energy['pump'] += pump
        self.energy['servo'] += servo
        self.energy['hotel'] += hotel
        self.by_phase[phase] = self.by_phase.get(phase, 0.0) + pump + servo + hotel
        self.last_power = (pump + servo + hotel) / duration

    def measures(self, cycles):
        """Energy measures of the run (J), per phase and per cycle, and the endurance."""
        total = sum(self.energy.values())
        found = {'energy_J': total}
        for device, value in self.energy.items():
            found[f'energy_{device}_J'] = value
        for phase in Phase:
            found[f'energy_{phase_name(phase)}_J'] = self.by_phase.get(phase, 0.0)
        per_cycle = total / cycles if cycles else math.nan
        found['cycles'] = float(cycles)
        found['energy_per_cycle_J'] = per_cycle
        capacity = self.values['battery.capacity'] * JOULES_PER_WH
        found['endurance_cycles'] = capacity / per_cycle if cycles else math.nan
        return found
