"""Parameter files and coefficient tables: overrides, and clear errors for bad input."""
import math

from buoy_model import (CoefficientTableError, Dynamics, load_parameters, ParameterError,
                        QuasiSteadyWing, TableWing)
import numpy as np
import pytest


def test_defaults_are_the_papers_table_1():
    p = load_parameters()
    assert (p['vehicle.mass'], p['vehicle.pitch_inertia'], p['vehicle.span'],
            p['vehicle.hull_diameter'], p['vehicle.pendulum_mass'],
            p['vehicle.pendulum_offset'], p['environment.density'],
            p['environment.water_depth']) == (14.7, 2.1, 1.4, 0.35, 3.0, 0.14, 1025.0, 10.0)
    assert p.aspect_ratio == pytest.approx(10.5)


def test_user_file_overrides_key_by_key(tmp_path):
    user = tmp_path / 'mine.yaml'
    user.write_text('plant:\n  ros__parameters:\n    wing:\n      chord: 0.12\n'
                    '    environment:\n      current: 0.1\n')
    p = load_parameters(user)
    assert p['wing.chord'] == 0.12 and p['environment.current'] == 0.1
    assert p['wing.hinge'] == 0.25 and p['vehicle.mass'] == 14.7


@pytest.mark.parametrize('overrides, words', [
    ({'vehicle.mass': -1.0}, ['vehicle.mass', '-1', '[0.1, 1000]', 'kg']),
    ({'wing.chord': 1.5}, ['wing.chord', 'vehicle.span']),
    ({'wing.chord': 1.2}, ['wing.chord', 'exposed span']),
    ({'vehicle.pendulum_offset': 0.2}, ['vehicle.pendulum_offset', 'inside the hull']),
    ({'hydrodynamics.model': 'cfd'}, ['hydrodynamics.model', 'quasi_steady, table']),
    ({'hydrodynamics.model': 'table'}, ['hydrodynamics.table_file']),
    ({'environment.density': 'salty'}, ['environment.density', "'salty'"]),
    ({'environment.density_profile': [0, 1020, 0, 1025]}, ['increase strictly']),
    ({'environment.density_profile': [0, 1020, 5]}, ['environment.density_profile', 'even count']),
    ({'vehicle.hull_volume': 1e-6}, ['vehicle.hull_volume', '[1e-05, 100] m^3', '0 for derived']),
    ({'actuators.ballast_min_volume': 0.0, 'actuators.ballast_max_volume': 0.0},
     ['ballast_min_volume']),
])
def test_bad_parameters_name_the_key_and_the_range(overrides, words):
    with pytest.raises(ParameterError) as error:
        load_parameters(overrides=overrides)
    for word in words:
        assert word in str(error.value)


def test_derived_values_are_zero_in_the_file_and_none_in_python():
    p = load_parameters()
    assert p['vehicle.hull_volume'] is None and p['hydrodynamics.normal_force_90'] is None
    assert p.ros_values()['vehicle.hull_volume'] == 0.0
    assert (
        load_parameters(overrides={'vehicle.hull_volume': 0.015})['vehicle.hull_volume'] == 0.015
    )


def test_unknown_keys_and_sections_are_errors(tmp_path):
    user = tmp_path / 'typo.yaml'
    user.write_text('plant:\n  ros__parameters:\n    wing:\n      cord: 0.12\n')
    with pytest.raises(ParameterError, match=r'unknown key wing\.cord.*chord'):
        load_parameters(user)
    user.write_text('/**:\n  ros__parameters:\n    wings:\n      chord: 0.12\n')
    with pytest.raises(ParameterError, match="unknown section 'wings'"):
        load_parameters(user)
    user.write_text('wing: [1, 2\n')
    with pytest.raises(ParameterError, match='not valid YAML'):
        load_parameters(user)
    user.write_text('wing:\n  chord: 0.12\n')
    with pytest.raises(ParameterError, match='not a ROS 2 parameters file'):
        load_parameters(user)


def write_table(path, alpha_deg, model):
    cl, cd, cm = model.coefficients(np.radians(alpha_deg))
    lines = ['alpha_deg,CL,CD,CM'] + [f'{a:.6f},{l:.10f},{d:.10f},{m:.10f}'
                                      for a, l, d, m in zip(alpha_deg, cl, cd, cm)]
    path.write_text('\n'.join(lines) + '\n')


def test_table_model_swapped_in_from_yaml_reproduces_the_built_in(tmp_path):
    built_in = Dynamics().with_parameters(water_depth=1e6)
    write_table(tmp_path / 'wing.csv', np.arange(0.0, 90.25, 0.25),
                QuasiSteadyWing.from_parameters(built_in.params))
    user = tmp_path / 'plant.yaml'
    user.write_text('plant:\n  ros__parameters:\n    hydrodynamics:\n'
                    '      model: table\n      table_file: wing.csv\n')
    table = Dynamics(load_parameters(user)).with_parameters(water_depth=1e6)
    assert isinstance(table.wing, TableWing)
    for alpha_deg in (10.0, 30.0, 50.0, -30.0):
        a = built_in.steady_glide(math.radians(alpha_deg), math.copysign(0.3, alpha_deg))
        b = table.steady_glide(math.radians(alpha_deg), math.copysign(0.3, alpha_deg))
        assert b.speed == pytest.approx(a.speed, rel=1e-4)
        assert b.glide_angle == pytest.approx(a.glide_angle, abs=1e-4)


def test_a_different_table_changes_the_glide(tmp_path):
    base = QuasiSteadyWing(10.5)

    class DoubleLift:
        def coefficients(self, alpha):
            cl, cd, cm = base.coefficients(alpha)
            return 2 * cl, cd, 2 * cm
    write_table(tmp_path / 'strong.csv', np.arange(0.0, 181.0, 1.0), DoubleLift())
    strong = Dynamics(wing=TableWing.from_csv(tmp_path / 'strong.csv'))
    glide_strong = strong.steady_glide(math.radians(30), 0.3)
    glide_default = Dynamics().steady_glide(math.radians(30), 0.3)
    assert glide_strong.glide_angle < glide_default.glide_angle - math.radians(5)


@pytest.mark.parametrize('content, message', [
    ('alpha,CL,CD,CM\n0,0,0.02,0\n90,0,1.2,0\n', 'header must be alpha_deg,CL,CD,CM'),
    ('alpha_deg,CL,CD,CM\n0,0,0.02,0\n90,zero,1.2,0\n', ':3: not a number'),
    ('alpha_deg,CL,CD,CM\n0,0,0.02\n90,0,1.2,0\n', ':2: expected 4 columns'),
    ('alpha_deg,CL,CD,CM\n0,0,0.02,0\n45,1,0.5,0\n', 'must cover'),
    ('alpha_deg,CL,CD,CM\n0,0,0.02,0\n60,1,0.5,0\n50,1,0.5,0\n90,0,1,0\n', 'increase strictly'),
    ('alpha_deg,CL,CD,CM\n0,0,-0.02,0\n90,0,1.2,0\n', 'CD must not be negative'),
    ('alpha_deg,CL,CD,CM\n0,0,nan,0\n90,0,1.2,0\n', 'non-finite'),
    ('', 'empty file'),
])
def test_malformed_tables_give_clear_errors(tmp_path, content, message):
    path = tmp_path / 'bad.csv'
    path.write_text(content)
    with pytest.raises(CoefficientTableError) as error:
        TableWing.from_csv(path)
    assert message in str(error.value) and 'bad.csv' in str(error.value)


def test_missing_table_is_named(tmp_path):
    with pytest.raises(CoefficientTableError, match='not found'):
        TableWing.from_csv(tmp_path / 'nowhere.csv')


def test_half_table_is_extended_by_symmetry(tmp_path):
    path = tmp_path / 'half.csv'
    write_table(path, np.arange(0.0, 91.0, 1.0), QuasiSteadyWing(10.5))
    wing = TableWing.from_csv(path)
    cl, cd, _ = wing.coefficients(np.radians([-20.0, 20.0, 10.0, 170.0, 80.0, 100.0, -100.0]))
    assert cl[1] == pytest.approx(-cl[0]) and cd[1] == pytest.approx(cd[0])
    # Reversed flow: C_L(180 - a) = -C_L(a), C_D(180 - a) = C_D(a).
    assert cl[3] == pytest.approx(-cl[2]) and cd[3] == pytest.approx(cd[2])
    assert cl[5] == pytest.approx(-cl[4]) and cd[5] == pytest.approx(cd[4])
    assert cl[6] == pytest.approx(cl[4]) and cl[4] > 0.1
