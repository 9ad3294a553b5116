"""
The dynamics as a python-control nlsys.

Its equilibria and linearisation agree with the model.
"""

import math

from buoy_model import Dynamics
from buoy_model.iosystem import buoy_system, INPUT_UNITS, OUTPUT_UNITS, STATE_UNITS
import control
import numpy as np
import pytest

DEPTH = 20.0                       # m, well away from surface and bottom
DEEP = Dynamics().with_parameters(water_depth=1e9)
DOCUMENTED_PITCH_PERIOD = 4.5      # s, src/buoy_model/README.md: 2 pi sqrt(I_eff / (m_w g r_w))


def glide_equilibrium(system, wing_angle, ballast_volume, guess):
    """control.find_eqpt with X and the inputs fixed, depth held, theta/u/w/q steady."""
    return control.find_eqpt(system, guess, [wing_angle, ballast_volume], y0=[DEPTH, 0, 0, 0],
                             iu=[0, 1], ix=[0], iy=[0], idx=[2, 3, 4, 5])


def test_the_system_names_its_signals_with_units():
    system = buoy_system(DEEP)
    assert system.state_labels == ['X', 'Z', 'theta', 'u', 'w', 'q'] == list(STATE_UNITS)
    assert system.input_labels == list(INPUT_UNITS) == ['wing_angle', 'ballast_volume']
    assert system.output_labels == list(OUTPUT_UNITS)
    assert STATE_UNITS['theta'] == 'rad' and INPUT_UNITS['ballast_volume'] == 'm^3'


def test_the_update_is_the_models_derivatives():
    system = buoy_system(DEEP)
    state = np.array([1.0, 5.0, 0.2, 0.3, 0.1, -0.05])
    inputs = np.array([0.4, 1e-4])
    assert system.updfcn(0.0, state, inputs, {}) == pytest.approx(
        DEEP.derivatives(state, 0.4, 1e-4), abs=1e-15)
    depth, pitch, forward, sink = system.outfcn(0.0, state, inputs, {})
    assert (depth, pitch) == (5.0, 0.2)
    assert forward == pytest.approx(0.3 * math.cos(0.2) - 0.1 * math.sin(0.2))
    assert sink == pytest.approx(0.3 * math.sin(0.2) + 0.1 * math.cos(0.2))


@pytest.mark.parametrize('wing_deg, m0', [(30.0, 0.1), (60.0, -0.2), (15.0, 0.3)])
def test_find_eqpt_finds_the_newton_steady_glide(wing_deg, m0):
    wing_angle = math.radians(wing_deg)
    glide = Dynamics().steady_glide(wing_angle, m0)
    sign = math.copysign(1.0, m0)
    state, inputs = glide_equilibrium(buoy_system(DEEP), wing_angle, DEEP.ballast_volume_for(m0),
                                      [0.0, DEPTH, 0.0, 0.1, 0.1 * sign, 0.0])
    assert inputs == pytest.approx([wing_angle, DEEP.ballast_volume_for(m0)])
    assert state[1] == pytest.approx(DEPTH)
    assert state[2:] == pytest.approx([glide.theta, glide.u, glide.w, 0.0], abs=1e-7)


def test_the_pitch_mode_at_rest_has_the_documented_period():
    """Neutral and at rest, the linearisation's oscillatory pair is the pendulum mode."""
    linear = buoy_system(DEEP).linearize([0.0, DEPTH, 0.0, 0.0, 0.0, 0.0], [0.0, 0.0])
    oscillatory = [e for e in np.linalg.eigvals(linear.A) if abs(e.imag) > 1e-6]
    assert len(oscillatory) == 2, np.linalg.eigvals(linear.A)
    period = 2.0 * math.pi / abs(oscillatory[0].imag)
    assert period == pytest.approx(DOCUMENTED_PITCH_PERIOD, abs=0.05)
    assert abs(oscillatory[0].real) < 1e-3, 'undamped at rest (quadratic damping vanishes)'


def test_the_glide_linearisation_is_stable_and_the_pitch_mode_lightly_damped():
    wing_angle, m0 = math.radians(30.0), 0.1
    system = buoy_system(DEEP)
    state, inputs = glide_equilibrium(system, wing_angle, DEEP.ballast_volume_for(m0),
                                      [0.0, DEPTH, 0.0, 0.1, 0.1, 0.0])
    linear = system.linearize(state, inputs, copy_names=True)
    assert linear.input_labels == system.input_labels
    eigenvalues = np.linalg.eigvals(linear.A)
    moving = [e for e in eigenvalues if abs(e) > 1e-9]       # X and Z themselves are free
    assert len(moving) == 4 and all(e.real < 0.0 for e in moving), eigenvalues
    pitch = max(moving, key=lambda e: abs(e.imag))
    assert 2.0 * math.pi / abs(pitch.imag) == pytest.approx(DOCUMENTED_PITCH_PERIOD, abs=0.1)
    assert -pitch.real / abs(pitch) < 0.05, 'lightly damped'
