"""Physical checks of the equations of motion (the list in the model's design notes)."""
import math

from buoy_model import Dynamics, kernel, load_parameters, QuasiSteadyWing, TableWing
import numpy as np
import pytest

DEG = math.pi / 180.0


@pytest.fixture(scope='module')
def deep():
    """Return default parameters in open water (no bottom within reach)."""
    return Dynamics().with_parameters(water_depth=1e6)


@pytest.fixture(scope='module')
def ideal():
    return Dynamics(hydrodynamics_on=False).with_parameters(water_depth=1e6)


def test_neutral_buoy_at_rest_stays_exactly_at_rest(deep):
    start = np.array([0.0, 3.0, 0.0, 0.0, 0.0, 0.0])
    history = deep.integrate_fixed(start, 30 * DEG, 0.0, 0.01, 2000)
    assert np.array_equal(history[-1], start)


def test_ideal_fluid_conserves_mechanical_energy(ideal):
    start = np.array([0.0, 50.0, 0.3, 0.25, -0.1, 0.4])
    volume = ideal.ballast_volume_for(0.3)
    history = ideal.integrate_fixed(start, 30 * DEG, volume, 0.005, 4000, record_every=100)
    energy = np.array([ideal.mechanical_energy(s, 30 * DEG, volume) for s in history])
    kinetic_scale = 0.5 * 30.0 * 0.3 ** 2
    assert np.ptp(energy) < 1e-7 * kinetic_scale * 100
    # The motion is not trivial: kinetic and potential energy are exchanged.
    assert np.ptp(history[:, 1]) > 1.0


def test_ideal_fluid_energy_check_detects_a_missing_munk_moment(ideal):
    """The same check fails if the added-mass coupling is broken (wing mass rotated)."""
    start = np.array([0.0, 50.0, 0.3, 0.25, -0.1, 0.4])
    broken = ideal.with_parameters(wing_added_mass=0.0)
    history = broken.integrate_fixed(start, 30 * DEG, 0.0, 0.005, 4000, record_every=100)
    energy = np.array([ideal.mechanical_energy(s, 30 * DEG, 0.0) for s in history])
    assert np.ptp(energy) > 1e-3


def test_viscous_energy_never_increases_when_neutral(deep):
    start = np.array([0.0, 50.0, 0.4, 0.3, -0.2, 0.5])
    history = deep.integrate_fixed(start, 25 * DEG, 0.0, 0.01, 6000, record_every=10)
    energy = np.array([deep.mechanical_energy(s, 25 * DEG, 0.0) for s in history])
    assert np.all(np.diff(energy) <= 1e-12)
    assert energy[-1] < 0.2 * energy[0]


def test_sphere_alone_reaches_the_terminal_velocity():
    params = load_parameters(overrides={'wing.added_mass_coefficient': 0.0})
    angles = np.radians([0.0, 90.0, 180.0])
    no_wing = TableWing(np.degrees(angles), np.zeros(3), np.zeros(3), np.zeros(3))
    dynamics = Dynamics(params, wing=no_wing)
    m0, rho, d = 0.3, 1025.0, 0.35
    area = math.pi * d ** 2 / 4
    speed = 0.3
    for _ in range(50):  # fixed point of v = sqrt(2 m0 g / (rho C_D(Re) A))
        reynolds = speed * d / 1.05e-6
        drag_coefficient = 1.3 * (24 / reynolds + 6 / (1 + math.sqrt(reynolds)) + 0.4)
        speed = math.sqrt(2 * m0 * 9.81 / (rho * drag_coefficient * area))
    glide = dynamics.steady_glide(90 * DEG, m0)
    assert glide.speed == pytest.approx(speed, rel=1e-6)
    assert glide.forward == pytest.approx(0.0, abs=1e-9)


@pytest.mark.parametrize('alpha_deg, m0', [(30.0, 0.3), (10.0, 0.1), (50.0, 0.5)])
def test_mirror_dive_and_climb(deep, alpha_deg, m0):
    dive = deep.steady_glide(alpha_deg * DEG, m0)
    climb = deep.steady_glide(-alpha_deg * DEG, -m0)
    assert climb.forward == pytest.approx(dive.forward, rel=1e-8)
    assert climb.heave == pytest.approx(-dive.heave, rel=1e-8)
    assert climb.theta == pytest.approx(-dive.theta, abs=1e-10)
    assert dive.heave > 0 and dive.forward > 0


def test_argo_mode_has_no_forward_motion_and_no_pitch(deep):
    start = np.array([0.0, 0.175, 0.0, 0.0, 0.0, 0.0])
    history = deep.integrate_fixed(start, 90 * DEG, deep.ballast_volume_for(0.3), 0.01, 10000)
    assert np.max(np.abs(history[:, 0])) < 1e-9
    assert np.max(np.abs(history[:, 2])) < 1e-9
    assert history[-1, 1] > 20.0


@pytest.mark.parametrize('model', [
    QuasiSteadyWing(10.5),
    QuasiSteadyWing(4.0, stall_angle=8 * DEG, stall_width=2 * DEG),
])
def test_wing_coefficients_continuous_odd_even(model):
    alpha = np.linspace(-math.pi, math.pi, 20001)
    cl, cd, cm = model.coefficients(alpha)
    cl_neg, cd_neg, cm_neg = model.coefficients(-alpha)
    assert np.allclose(cl, -cl_neg, atol=1e-12)
    assert np.allclose(cd, cd_neg, atol=1e-12)
    assert np.allclose(cm, -cm_neg, atol=1e-12)
    step = alpha[1] - alpha[0]
    assert np.max(np.abs(np.diff(cl))) < 10 * step   # no jumps (slope about 5 /rad)
    assert np.max(np.abs(np.diff(cd))) < 10 * step
    assert np.max(np.abs(np.diff(cm))) < 10 * step
    assert np.all(cd > 0)
    cl90 = model.coefficients(np.array([math.pi / 2, -math.pi / 2]))[0]
    assert np.allclose(cl90, 0.0, atol=1e-12)
    # Attached slope near zero, separated drag near the flat-plate value at 90 deg.
    small = model.coefficients(np.array([0.5 * DEG]))[0][0] / (0.5 * DEG)
    assert small == pytest.approx(model.lift_slope, rel=0.1)
    assert model.coefficients(np.array([math.pi / 2]))[1][0] == pytest.approx(
        model.normal_force_90, rel=1e-6)


@pytest.mark.parametrize('alpha_deg', [10.0, 20.0, 30.0, 40.0, 50.0, 80.0])
def test_every_steady_glide_satisfies_tan_gamma_equals_d_over_l(deep, alpha_deg):
    glide = deep.steady_glide(alpha_deg * DEG, 0.3)
    assert glide.stable
    assert math.tan(glide.glide_angle) == pytest.approx(glide.drag / glide.lift, rel=1e-6)


@pytest.mark.parametrize('alpha_deg, m0', [(30.0, 0.3), (10.0, 0.3), (50.0, 0.1), (-20.0, -0.4)])
def test_solver_steady_state_is_where_the_integrator_settles(deep, alpha_deg, m0):
    glide = deep.steady_glide(alpha_deg * DEG, m0)
    start = np.array([0.0, 300.0, 0.0, 0.0, 0.0, 0.0])
    final = deep.integrate_fixed(start, alpha_deg * DEG, deep.ballast_volume_for(m0),
                                 0.02, 30000, record_every=30000)[-1]
    assert final[3:] == pytest.approx([glide.u, glide.w, 0.0], abs=2e-6)
    assert final[2] == pytest.approx(glide.theta, abs=2e-5)


def test_small_angle_pitch_period(ideal):
    p = ideal.packed
    alpha_w = 30 * DEG
    translation = (
        p[kernel.MASS]
        + p[kernel.SPHERE_ADDED_MASS]
        + p[kernel.WING_ADDED_MASS] * math.sin(alpha_w) ** 2
    )
    inertia = (p[kernel.INERTIA] + p[kernel.WING_ADDED_INERTIA]
               - p[kernel.PENDULUM_STATIC] ** 2 / translation)
    expected = 2 * math.pi * math.sqrt(inertia / (p[kernel.PENDULUM_STATIC] * 9.81))
    assert 4.3 < expected < 4.6    # the notes' "about 4.5 s"
    dt = 0.002
    history = ideal.integrate_fixed([0.0, 50.0, 0.01, 0.0, 0.0, 0.0], alpha_w, 0.0, dt, 15000)
    theta = history[:, 2]
    crossings = np.nonzero((theta[:-1] > 0) & (theta[1:] <= 0))[0]
    # Interpolated downward zero crossings, averaged over several periods.
    times = [(k + theta[k] / (theta[k] - theta[k + 1])) * dt for k in crossings]
    period = (times[-1] - times[0]) / (len(times) - 1)
    assert period == pytest.approx(expected, rel=2e-3)


def test_results_converge_as_the_step_shrinks(deep):
    # Starts below the surface: the waterline's kink would limit the order.
    start = np.array([0.0, 1.0, 0.0, 0.0, 0.0, 0.0])
    volume = deep.ballast_volume_for(0.4)

    def final(dt):
        return deep.integrate_fixed(start, 20 * DEG, volume, dt, int(round(20.0 / dt)),
                                    record_every=int(round(20.0 / dt)))[-1]
    reference = final(0.0025)
    errors = [np.max(np.abs(final(dt) - reference)) for dt in (0.2, 0.1, 0.05)]
    assert errors[0] > errors[1] > errors[2]
    # Fourth order while the step error dominates; the piecewise-linear coefficient table
    # (0.25 deg steps) sets a floor near 1e-7.
    assert errors[0] / errors[1] > 12
    assert errors[0] / errors[2] > 30
    assert errors[2] < 1e-6


def test_uniform_current_only_translates_the_path():
    still = Dynamics().with_parameters(water_depth=1e6)
    moving = Dynamics(load_parameters(overrides={'environment.current': 0.2})).with_parameters(
        water_depth=1e6)
    start = np.array([0.0, 0.175, 0.0, 0.0, 0.0, 0.0])
    volume = still.ballast_volume_for(0.3)
    a = still.integrate_fixed(start, 30 * DEG, volume, 0.01, 3000, record_every=100)
    b = moving.integrate_fixed(start, 30 * DEG, volume, 0.01, 3000, record_every=100)
    times = np.arange(len(a)) * 1.0
    assert np.allclose(b[:, 0] - a[:, 0], 0.2 * times, atol=1e-9)
    assert np.allclose(b[:, 1:], a[:, 1:], atol=1e-12)
