"""
The sea and the vehicle's uncertainties as dynamics-model overrides (no ROS).

:func:`perturbation_overrides` maps named perturbations, as a campaign draws them, to the
``plant_overrides`` of a :class:`~buoy_campaign.engine.RunSpec` (``buoy_model`` dotted keys),
taken relative to the nominal parameters (model.yaml, then ``params_file``):

=========== ========= ==================================================================
name        unit      overrides
=========== ========= ==================================================================
drag        fraction  ``hydrodynamics.sphere_drag_factor`` and ``zero_lift_drag`` x (1 + v)
lift        fraction  ``hydrodynamics.lift_factor`` x (1 + v): the wing's C_L
mass        kg        ``vehicle.mass`` + v with the displaced volume kept: v kg heavier
trim        m^3       ``vehicle.hull_volume`` - v: v m^3 of mis-trim, + heavy
volume      fraction  ``vehicle.hull_volume`` x (1 + v): + light
current     m/s       ``environment.current`` + v (uniform, along X)
=========== ========= ==================================================================

A sea current over depth and water density by depth are model parameters of their own
(``environment.current_profile``, ``environment.density_profile``): give them in
``plant_overrides`` directly. Perturbations add up where two touch one key.
"""
from buoy_model import load_parameters

PERTURBATIONS = ('drag', 'lift', 'mass', 'trim', 'volume', 'current')


def perturbation_overrides(perturbations, params_file=None):
    """
    Return the plant_overrides (dotted keys) of ``{name: value}`` perturbations.

    ValueError names an unknown perturbation. The displaced volume is made explicit
    (``vehicle.hull_volume``) whenever the mass, trim or volume is perturbed, so that a
    heavier vehicle does not get the larger hull of the neutral default.
    """
    unknown = sorted(set(perturbations) - set(PERTURBATIONS))
    if unknown:
        raise ValueError(f'unknown perturbation {", ".join(map(repr, unknown))}; known: '
                         f'{", ".join(PERTURBATIONS)}')
    nominal = load_parameters(params_file)
    p = dict(perturbations)
    overrides = {}
    if 'drag' in p:
        factor = 1.0 + p['drag']
        overrides['hydrodynamics.sphere_drag_factor'] = (
            nominal['hydrodynamics.sphere_drag_factor'] * factor)
        overrides['hydrodynamics.zero_lift_drag'] = (nominal['hydrodynamics.zero_lift_drag']
                                                     * factor)
    if 'lift' in p:
        overrides['hydrodynamics.lift_factor'] = (nominal['hydrodynamics.lift_factor']
                                                  * (1.0 + p['lift']))
    if {'mass', 'trim', 'volume'} & set(p):
        volume = nominal.buoyant_mass / nominal.reference_density
        volume = volume * (1.0 + p.get('volume', 0.0)) - p.get('trim', 0.0)
        overrides['vehicle.hull_volume'] = volume
        overrides['vehicle.mass'] = nominal['vehicle.mass'] + p.get('mass', 0.0)
    if 'current' in p:
        overrides['environment.current'] = nominal['environment.current'] + p['current']
    return overrides
