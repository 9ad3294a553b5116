"""The real-time plant: actuators, free surface, bottom, density profile and sensors."""
import math

from buoy_model import Dynamics, load_parameters, Plant
import numpy as np
import pytest

DT = 0.01


def run(plant, seconds):
    for _ in range(int(round(seconds / DT))):
        plant.step(DT)


def test_wing_servo_slews_with_limits_and_deadband():
    plant = Plant(initial_state=[0, 2.0, 0, 0, 0, 0])
    plant.command_wing(0.5)
    run(plant, 0.2)
    assert plant.wing_angle == pytest.approx(0.2)     # 1 rad/s slew
    assert plant.wing_velocity == pytest.approx(1.0)
    run(plant, 1.0)
    assert plant.wing_angle == pytest.approx(0.5)
    plant.command_wing(0.5 + 0.002)                   # inside the 0.0035 rad deadband
    run(plant, 0.1)
    assert plant.wing_angle == pytest.approx(0.5)
    plant.command_wing(3.0)                           # clipped to +pi/2
    run(plant, 2.0)
    assert plant.wing_target == math.pi / 2
    assert math.pi / 2 - 0.0035 <= plant.wing_angle <= math.pi / 2
    before = plant.wing_angle
    plant.command_wing(0.0, max_rate=0.1)
    run(plant, 1.0)
    assert plant.wing_angle == pytest.approx(before - 0.1)
    with pytest.raises(ValueError, match='wing angle must be finite'):
        plant.command_wing(float('nan'))


def test_ballast_pump_flow_limits_and_net_buoyancy():
    plant = Plant(initial_state=[0, 2.0, 0, 0, 0, 0])
    plant.command_ballast(1.0)                        # clipped to 6e-4 m^3
    run(plant, 4.0)
    assert plant.ballast_volume == pytest.approx(2e-4)  # 50 mL/s
    run(plant, 20.0)
    assert plant.ballast_volume == pytest.approx(6e-4)
    assert plant.state.net_buoyancy_mass == pytest.approx(1025.0 * 6e-4)
    assert plant.state.z > 2.5                        # heavy: it sinks


def test_floating_at_the_surface_is_calm_and_partly_emerged():
    plant = Plant(initial_state=[0, 3.0, 0.2, 0, 0, 0], ballast_volume=-4e-4)
    tops, pitches, fractions = [], [], []
    for _ in range(12000):
        plant.step(DT)
        z, theta = plant.state_vector[1:3]
        tops.append(z - 0.175)
        pitches.append(theta)
        h = z + 0.175
        fractions.append(h * h * (3 * 0.175 - h) / (4 * 0.175 ** 3))
    s = plant.state
    assert s.at_surface and not s.on_bottom
    assert min(tops) > -0.35                          # never leaves the water
    assert max(abs(t) for t in pitches) < 0.3         # no flip, no spin-up
    assert max(abs(t) for t in pitches[-4000:]) < 0.2  # the wobble decays
    assert abs(s.w) < 2e-3 and abs(s.u) < 1e-2
    # Archimedes: the wet fraction of the sphere carries the lightened buoy.
    assert np.mean(fractions[-4000:]) == pytest.approx((14.7 - 1025.0 * 4e-4) / 14.7, rel=1e-3)


def test_resting_on_the_bottom_without_bounce():
    plant = Plant(initial_state=[0, 9.0, 0, 0, 0, 0], wing_angle=math.pi / 2,
                  ballast_volume=5e-4)
    touched, left_again = False, False
    for _ in range(6000):
        plant.step(DT)
        touched = touched or plant.state.on_bottom
        left_again = left_again or (touched and not plant.state.on_bottom)
    s = plant.state
    assert touched and not left_again
    assert s.on_bottom
    penetration = s.z + 0.175 - 10.0
    weight = 1025.0 * 5e-4 * 9.81
    assert penetration == pytest.approx(weight / 25000.0, rel=1e-3)   # spring carries the weight
    assert abs(s.w) < 1e-6 and abs(s.u) < 1e-6


def test_density_profile_sets_a_neutral_depth():
    params = load_parameters(
        overrides={'environment.density_profile': [0.0, 1020.0, 20.0, 1030.0]}
    )
    plant = Plant(params, initial_state=[0, 1.0, 0, 0, 0, 0], ballast_volume=2e-5)
    run(plant, 300.0)
    # Neutral where rho(z) V_hull = m_t + rho(z) V_b with V_hull = m_t / 1020.
    v_hull = 14.7 / 1020.0
    rho = 14.7 / (v_hull - 2e-5)
    expected = (rho - 1020.0) / 10.0 * 20.0
    assert plant.state.z == pytest.approx(expected, abs=0.05)
    assert plant.state.net_buoyancy_mass == pytest.approx(0.0, abs=5e-4)


def test_sensors_at_rest_read_pressure_and_gravity():
    plant = Plant(initial_state=[0, 5.0, 0, 0, 0, 0])
    truth = plant.sensors()
    assert truth.port_depth == pytest.approx(5.175)
    assert truth.pressure == pytest.approx(101325.0 + 1025.0 * 9.81 * 5.175)
    assert truth.specific_force_flu == pytest.approx((0.0, 0.0, 9.81), abs=1e-12)
    assert truth.angular_velocity_flu == (0.0, 0.0, 0.0)


def test_accelerometer_matches_the_differentiated_trajectory():
    """Specific force = inertial acceleration - gravity, rotated into FLU, while pitching."""
    plant = Plant(initial_state=[0, 5.0, 0.0, 0, 0, 0], wing_angle=0.5, ballast_volume=3e-4)
    run(plant, 3.0)
    h = 1e-4

    def inertial_velocity(p):
        x, z, theta, u, w, _ = p.state_vector
        return np.array([u * math.cos(theta) - w * math.sin(theta),
                         u * math.sin(theta) + w * math.cos(theta)])
    truth = plant.sensors()
    v0 = inertial_velocity(plant)
    theta = plant.state.theta
    assert abs(plant.state.q) > 1e-3                 # pitching, so rotation terms matter
    plant.step(h)
    accel = (inertial_velocity(plant) - v0) / h     # inertial X, Z (down)
    specific = accel - np.array([0.0, 9.81])
    body_x = specific[0] * math.cos(theta) + specific[1] * math.sin(theta)
    body_z = -specific[0] * math.sin(theta) + specific[1] * math.cos(theta)
    assert truth.specific_force_flu[0] == pytest.approx(body_x, abs=1e-4)
    assert truth.specific_force_flu[2] == pytest.approx(-body_z, abs=1e-4)
    assert truth.angular_velocity_flu[1] == pytest.approx(truth.pitch_rate)


def test_sensors_see_the_dive_acceleration():
    plant = Plant(initial_state=[0, 5.0, 0, 0, 0, 0], wing_angle=math.pi / 2,
                  ballast_volume=3e-4)
    f = plant.sensors().specific_force_flu
    m0 = 1025.0 * 3e-4
    # Wing edge-on (normal horizontal): only the sphere's added mass resists heave.
    accel = m0 * 9.81 / (14.7 + 0.5 * 1025.0 * math.pi / 6 * 0.35 ** 3)
    assert f[2] == pytest.approx(9.81 - accel, rel=1e-9)   # light in free fall from rest
    run(plant, 120.0)
    assert plant.sensors().specific_force_flu[2] == pytest.approx(9.81, abs=1e-6)


def test_step_rejects_bad_dt():
    with pytest.raises(ValueError, match='dt must be a positive'):
        Plant().step(0.0)


def test_integrating_sampled_inputs_is_the_plant_flown_through_them():
    """Dynamics.integrate_inputs gives the trajectory of Plant.step_to over the same samples."""
    dt, n = 0.05, 400
    t = np.arange(n) * dt
    wings = 0.5 * np.sin(0.3 * t)
    volumes = 2e-4 * np.cos(0.2 * t)
    plant = Plant(initial_state=[0.0, 3.0, 0.0, 0.0, 0.0, 0.0], wing_angle=wings[0],
                  ballast_volume=volumes[0])
    expected = [plant.state_vector]
    for wing, volume in zip(wings[1:], volumes[1:]):
        plant.step_to(dt, wing, volume)
        expected.append(plant.state_vector)
    history = plant.dynamics.integrate_inputs([0.0, 3.0, 0.0, 0.0, 0.0, 0.0], wings, volumes, dt)
    assert np.allclose(history, expected, rtol=0, atol=1e-12)


def test_lift_and_wing_drag_factors_scale_the_wing_coefficients():
    base = Dynamics()
    scaled = Dynamics(load_parameters(overrides={'hydrodynamics.lift_factor': 0.8,
                                                 'hydrodynamics.wing_drag_factor': 1.5}))
    assert np.allclose(scaled.table[0], 0.8 * base.table[0])
    assert np.allclose(scaled.table[1], 1.5 * base.table[1])
    assert np.array_equal(scaled.table[2], base.table[2])
