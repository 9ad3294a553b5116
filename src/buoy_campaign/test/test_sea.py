"""Perturbations as model overrides, and what the sea does to a flown mission."""
from buoy_campaign.engine import RunSpec
from buoy_campaign.sea import perturbation_overrides
from buoy_model import Dynamics, load_parameters
import pytest


def test_each_perturbation_moves_the_model_the_documented_way():
    nominal = load_parameters()
    assert perturbation_overrides({}) == {}
    drag = perturbation_overrides({'drag': 0.3})
    assert drag['hydrodynamics.sphere_drag_factor'] == pytest.approx(
        1.3 * nominal['hydrodynamics.sphere_drag_factor'])
    trimmed = load_parameters(overrides=perturbation_overrides({'trim': 20e-6}))
    heavier = trimmed['vehicle.mass'] - trimmed.buoyant_mass   # kg of net weight
    assert heavier == pytest.approx(20e-6 * nominal.reference_density)
    mass = load_parameters(overrides=perturbation_overrides({'mass': 0.1}))
    assert mass['vehicle.mass'] - mass.buoyant_mass == pytest.approx(0.1)
    lighter = load_parameters(overrides=perturbation_overrides({'volume': 0.01}))
    assert lighter.buoyant_mass > nominal.buoyant_mass
    weak = Dynamics(load_parameters(overrides=perturbation_overrides({'lift': -0.5})))
    assert weak.table[0].max() == pytest.approx(0.5 * Dynamics(nominal).table[0].max())
    with pytest.raises(ValueError, match="unknown perturbation 'drift'"):
        perturbation_overrides({'drift': 1.0})


def test_a_current_carries_the_buoy_and_a_profile_only_where_it_flows(example, flown):
    path = example('argo_cycle.yaml')
    still = flown(RunSpec(path))
    uniform = flown(RunSpec(path, plant_overrides={'environment.current': 0.05}))
    deep = flown(RunSpec(path, plant_overrides={
        'environment.current_profile': [0.0, 0.0, 3.0, 0.0, 4.0, 0.05]}))
    assert abs(still.measures['distance']) < 1.0
    assert uniform.measures['distance'] == pytest.approx(0.05 * uniform.measures['duration'],
                                                         rel=0.05)
    assert 1.0 < deep.measures['distance'] < 0.5 * uniform.measures['distance']
