"""
Reduced-order dynamics of the winged mobile buoy (no ROS imports).

Vertical-plane multibody model (surge, heave, pitch) with added mass, quasi-steady
or tabulated wing hydrodynamics, actuators and environment; see the package README.
"""
from .hydrodynamics import CoefficientTableError, QuasiSteadyWing, TableWing, wing_model
from .model import Dynamics, Loads, SteadyGlide
from .params import load_parameters, ParameterError, PlantParameters
from .plant import Plant, PlantState, SensorTruth

__all__ = [
    'CoefficientTableError', 'Dynamics', 'Loads', 'ParameterError', 'Plant',
    'PlantParameters', 'PlantState', 'QuasiSteadyWing', 'SensorTruth', 'SteadyGlide',
    'TableWing', 'load_parameters', 'wing_model',
]
