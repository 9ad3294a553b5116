"""The power model: physical bounds on a flown mission, the parameters file's errors."""
from buoy_campaign.configuration import ConfigurationError
from buoy_campaign.engine import fly, RunSpec
from buoy_model.energy import JOULES_PER_WH, load_energy_parameters
import numpy as np
import pytest


def test_pump_energy_is_at_least_the_work_against_the_sea_over_the_efficiency(example, flown):
    result = flown(RunSpec(example('argo_cycle.yaml'), keep_trajectory=True))
    values = load_energy_parameters()
    track = result.trajectory
    density, gravity = 1025.0, 9.81
    out = np.maximum(0.0, track['ballast'][:-1] - track['ballast'][1:])   # m^3 pushed out
    depth = np.minimum(track['depth'][:-1], track['depth'][1:])
    bound = float(np.sum(density * gravity * depth * out)) / values['pump.efficiency']
    assert bound > 10.0         # the ascent from 6 m pushes a few hundred mL out
    assert result.measures['energy_pump_J'] >= 0.99 * bound


def test_hotel_load_servo_and_endurance_add_up(example, flown):
    result = flown(RunSpec(example('argo_cycle.yaml')))
    m, values = result.measures, load_energy_parameters()
    assert m['energy_hotel_J'] == pytest.approx(values['hotel.power'] * m['duration'], rel=1e-6)
    assert m['energy_J'] == pytest.approx(m['energy_pump_J'] + m['energy_servo_J']
                                          + m['energy_hotel_J'])
    phases = sum(v for k, v in m.items() if k.startswith('energy_') and k not in (
        'energy_J', 'energy_pump_J', 'energy_servo_J', 'energy_hotel_J', 'energy_per_cycle_J'))
    assert phases == pytest.approx(m['energy_J'])
    assert m['cycles'] == 1.0 and m['energy_per_cycle_J'] == pytest.approx(m['energy_J'])
    assert m['endurance_cycles'] == pytest.approx(
        values['battery.capacity'] * JOULES_PER_WH / m['energy_J'])


def test_a_bad_energy_file_of_a_run_names_the_file_and_key(example, tmp_path):
    path = tmp_path / 'energy.yaml'
    path.write_text('pump: {efficency: 0.5}\n')
    with pytest.raises(ConfigurationError, match='energy.yaml: unknown key pump.efficency'):
        fly(RunSpec(example('hold_at_depth.yaml'), energy_params_file=str(path)))
