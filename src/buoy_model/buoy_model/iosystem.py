"""
The buoy's dynamics as a python-control input/output system (``control.nlsys``).

With it, equilibria (``control.find_eqpt``), linearisations (``system.linearize``) and
controller gains (``control.lqr`` on the linearisation, ...) are computed from the model
the simulator flies, not guessed. Frames as in :mod:`buoy_model.kernel`: inertial
X forward, Z down from the free surface; body x forward, z down; theta, q and the wing
angle positive nose-down.

Signals (name: unit, meaning):

- states ``x``: ``X`` m, ``Z`` m (depth of the geometric centre), ``theta`` rad (pitch),
  ``u`` m/s, ``w`` m/s (body-frame velocity through the water), ``q`` rad/s (pitch rate)
- inputs ``u``: ``wing_angle`` rad (alpha_w, relative to the hull), ``ballast_volume`` m^3
  (water taken in; positive makes the buoy heavier). The wing is taken as moving slowly
  (its rate, which enters the added-mass terms, is zero).
- outputs ``y``: ``depth`` m (= Z), ``pitch`` rad (= theta), ``forward_speed`` m/s
  (dX/dt, over ground: with the current), ``sink_rate`` m/s (dZ/dt, positive down)

Example, the glide at 30 degrees of wing and 0.1 kg heavy, and its linearisation::

    system = buoy_system(Dynamics().with_parameters(water_depth=1e9))
    x, u = control.find_eqpt(system, [0, 20, 0, 0.1, 0.1, 0], [0.52, 9.76e-5],
                             y0=[20, 0, 0, 0], iu=[0, 1], ix=[0], iy=[0], idx=[2, 3, 4, 5])
    linear = system.linearize(x, u)        # control.StateSpace, same signal names
"""
import control
import numpy as np

from .model import Dynamics

STATE_UNITS = {'X': 'm', 'Z': 'm', 'theta': 'rad', 'u': 'm/s', 'w': 'm/s', 'q': 'rad/s'}
INPUT_UNITS = {'wing_angle': 'rad', 'ballast_volume': 'm^3'}
OUTPUT_UNITS = {'depth': 'm', 'pitch': 'rad', 'forward_speed': 'm/s', 'sink_rate': 'm/s'}
X_INDEX, Z_INDEX, THETA_INDEX = 0, 1, 2


def buoy_system(dynamics=None, name='buoy') -> control.NonlinearIOSystem:
    """
    Return the continuous-time ``nlsys`` of ``dynamics`` (default: ``Dynamics()``).

    Signals as above.

    The update is :meth:`Dynamics.derivatives` with the wing rate zero; give deep water
    (``Dynamics().with_parameters(water_depth=1e9)``) when looking for glide equilibria
    so that the bottom is out of reach.
    """
    dynamics = dynamics if dynamics is not None else Dynamics()

    def update(t, x, u, params):
        """dx/dt (units of the states per s) at state ``x`` and inputs ``u``."""
        return dynamics.derivatives(x, u[0], u[1])

    def output(t, x, u, params):
        """(depth m, pitch rad, forward speed m/s, sink rate m/s)."""
        rates = dynamics.derivatives(x, u[0], u[1])
        return np.array([x[Z_INDEX], x[THETA_INDEX], rates[X_INDEX], rates[Z_INDEX]])

    return control.nlsys(update, output, states=list(STATE_UNITS), inputs=list(INPUT_UNITS),
                         outputs=list(OUTPUT_UNITS), name=name)
