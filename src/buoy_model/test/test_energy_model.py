"""The power model: its arithmetic, the shipped parameters, a bad file's errors."""
import math

from buoy_model import ParameterError
from buoy_model.energy import JOULES_PER_WH, load_energy_parameters, PowerModel
import pytest


def test_each_device_draws_what_the_model_says_and_phases_add_up():
    values = load_energy_parameters()
    power = PowerModel(values)
    power.add(2.0, 1e-4, 5e4, 0.5, True, 4.0, 'ascent')
    power.add(0.0, 0.0, 0.0, 0.0, False, 6.0, 'surface')
    pump = values['pump.running_power'] * 2.0 + 5e4 * 1e-4 / values['pump.efficiency']
    servo = values['servo.moving_power'] * 0.5 + values['servo.holding_power'] * 3.5
    m = power.measures(2, phases=('descent', 'ascent'))
    assert m['energy_pump_J'] == pytest.approx(pump)
    assert m['energy_servo_J'] == pytest.approx(servo)
    assert m['energy_hotel_J'] == pytest.approx(values['hotel.power'] * 10.0)
    assert m['energy_descent_J'] == 0.0
    assert m['energy_ascent_J'] + m['energy_surface_J'] == pytest.approx(m['energy_J'])
    assert m['energy_per_cycle_J'] == pytest.approx(m['energy_J'] / 2)
    assert m['endurance_cycles'] == pytest.approx(
        values['battery.capacity'] * JOULES_PER_WH / m['energy_per_cycle_J'])
    assert math.isnan(power.measures(0)['energy_per_cycle_J'])


def test_a_bad_energy_file_names_the_key(tmp_path):
    path = tmp_path / 'energy.yaml'
    path.write_text('pump: {efficency: 0.5}\n')
    with pytest.raises(ParameterError, match='unknown key pump.efficency'):
        load_energy_parameters(str(path))
    path.write_text('pump: {efficiency: 0.0}\n')
    with pytest.raises(ParameterError, match='pump.efficiency'):
        load_energy_parameters(str(path))
    path.write_text('[1, 2]\n')
    with pytest.raises(ParameterError, match='expected sections pump'):
        load_energy_parameters(str(path))
