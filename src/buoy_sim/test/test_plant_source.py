"""The plant as the emulators' value source, and the servo and pump emulators driving the plant."""
import math
import time

from buoy_drivers import conversions
from buoy_drivers.protocols import ballast as ballast_protocol
from buoy_drivers.protocols import dynamixel as dxl
from buoy_model import Plant
from buoy_sim.device_rack import DeviceRack
from buoy_sim.plant_source import (BenchActuators, clock_every, imu_truth, Pacer, PlantLoop,
                                   PlantSource, SimClock, YAW_OF_X_AXIS)
import pytest


def settle(plant, seconds, dt=0.01):
    for _ in range(round(seconds / dt)):
        plant.step_to(dt, plant.wing_angle, plant.ballast_volume)


def pitch_of_quaternion(w, x, y, z):
    """REP 103 pitch (about y) of an orientation quaternion."""
    return math.asin(max(-1.0, min(1.0, 2.0 * (w * y - z * x))))


def test_a_pitched_plant_gives_the_vn100_ned_pitch_minus_theta_and_the_driver_theta_back():
    theta = math.radians(12.0)
    plant = Plant(initial_state=[0.0, 3.0, theta, 0.0, 0.0, 0.0])
    truth = imu_truth(plant.sensors())
    assert truth.pitch == pytest.approx(-theta)
    assert truth.roll == 0.0
    assert truth.yaw == pytest.approx(YAW_OF_X_AXIS)
    # the imu_driver's NED/FRD -> ENU/FLU conversion: sensor_msgs/Imu pitch is the plant's theta,
    # and the body x axis points along ENU x (= the model's X, the odometry's x)
    w, x, y, z = conversions.enu_flu_from_ned_frd(truth.yaw, truth.pitch, truth.roll)
    assert pitch_of_quaternion(w, x, y, z) == pytest.approx(theta, abs=1e-9)
    assert 2.0 * (w * z + x * y) == pytest.approx(0.0, abs=1e-9)      # no yaw in ENU


def test_specific_force_at_rest_is_minus_gravity_in_frd_and_tilts_with_pitch():
    plant = Plant(initial_state=[0.0, 3.0, 0.0, 0.0, 0.0, 0.0])
    g = plant.dynamics.params['environment.gravity']
    level = imu_truth(plant.sensors())
    assert level.specific_force == pytest.approx((0.0, 0.0, -g), abs=1e-6)
    assert level.angular_rate == pytest.approx((0.0, 0.0, 0.0))
    theta = math.radians(20.0)  # nose down: the accelerometer sees gravity pull toward the nose
    pitched = Plant(initial_state=[0.0, 3.0, theta, 0.0, 0.0, 0.0])
    fx, fy, fz = imu_truth(pitched.sensors()).specific_force
    ned_pitch = -theta
    assert fx == pytest.approx(g * math.sin(ned_pitch), rel=0.05)
    assert fz == pytest.approx(-g * math.cos(ned_pitch), rel=0.05)
    assert fy == 0.0


def test_pitch_rate_is_negated_into_frd():
    plant = Plant(initial_state=[0.0, 3.0, 0.0, 0.0, 0.0, 0.3])     # nose going down
    assert imu_truth(plant.sensors()).angular_rate == pytest.approx((0.0, -0.3, 0.0))


def test_magnetic_field_turns_with_the_body():
    level = imu_truth(Plant(initial_state=[0.0, 3.0, 0.0, 0.0, 0.0, 0.0]).sensors())
    bx, by, bz = level.magnetic_field
    assert (bx, by, bz) == pytest.approx(
        (0.0, -20e-6, 45e-6), abs=1e-12
    )  # facing east: north is to port
    nose_down = imu_truth(Plant(initial_state=[0.0, 3.0, 0.5, 0.0, 0.0, 0.0]).sensors())
    assert math.dist(nose_down.magnetic_field, (0, 0, 0)) == pytest.approx(
        math.hypot(20e-6, 45e-6)
    )
    assert nose_down.magnetic_field[0] > 0.0  # nose down: the downward field has a forward part


def test_pressure_matches_the_depth_of_the_port():
    plant = Plant(initial_state=[0.0, 4.0, 0.0, 0.0, 0.0, 0.0])
    source = PlantSource(plant, water_temperature=12.5)
    p = plant.dynamics.params
    port_depth = 4.0 + p['sensors.pressure_port_z']
    expected = (p['environment.atmospheric_pressure']
                + p['environment.density'] * p['environment.gravity'] * port_depth)
    truth = source.pressure(0.0)
    assert truth.pressure == pytest.approx(expected, rel=1e-9)
    assert truth.temperature == 12.5
    assert source.hull(0.0).leak is False


def test_bad_water_temperature_is_refused_by_name():
    with pytest.raises(ValueError, match='water_temperature'):
        PlantSource(Plant(), water_temperature=float('nan'))


def test_step_to_flies_the_given_actuator_positions_and_refuses_non_finite_ones():
    plant = Plant()
    plant.step_to(0.01, 0.3, 100e-6)
    assert (plant.wing_angle, plant.ballast_volume) == (0.3, 100e-6)
    assert plant.wing_velocity == pytest.approx(30.0)                 # 0.3 rad in one 10 ms step
    assert plant.state.net_buoyancy_mass == pytest.approx(0.1025, rel=0.01)
    with pytest.raises(ValueError, match='wing angle'):
        plant.step_to(0.01, math.inf, 0.0)
    with pytest.raises(ValueError, match='dt'):
        plant.step_to(0.0, 0.0, 0.0)


def test_heavy_ballast_given_from_outside_makes_the_plant_sink():
    plant = Plant()
    start = plant.state.z
    plant.step_to(0.01, 0.0, 300e-6)
    settle(plant, 10.0)
    assert plant.state.z > start + 0.5
    assert plant.state.w > 0.05


def test_the_plant_flies_the_servo_and_pump_emulators_positions(tmp_path):
    """
    The emulators own the actuators: the wing and ballast the plant has are theirs.

    Moved at their rates.
    """
    clock_now = [100.0]
    rack = DeviceRack(str(tmp_path / 'devices'), clock=lambda: clock_now[0]).start()
    try:
        servo, pump = rack.emulators['wing'].servo, rack.emulators['ballast'].pump
        source = PlantSource(Plant())
        rack.actuators(clock_now[0])                     # the models' clocks start now
        servo.set_torque(True)
        servo.set_goal(math.radians(40.0), 0.5)          # 0.5 rad/s
        pump.set_target(200e-6)                          # at the pump's flow, 10 mL/s
        dt = 0.01
        for _ in range(100):                             # one second
            clock_now[0] += dt
            source.step_to(dt, *rack.actuators(clock_now[0]))
        state = source.state
        assert state.wing_angle == servo.angle
        assert state.wing_angle == pytest.approx(0.5, abs=1e-6)
        assert state.ballast_volume == pump.volume
        assert state.ballast_volume == pytest.approx(pump.max_flow_rate * 1.0, rel=1e-6)
        rack.inject('wing', 'overload')                  # torque off: the wing stops where it is
        held = servo.angle
        for _ in range(50):
            clock_now[0] += dt
            source.step_to(dt, *rack.actuators(clock_now[0]))
        assert source.state.wing_angle == held
        rack.inject('ballast', 'stall')                  # jammed pump: the ballast stops too
        volume = pump.volume
        clock_now[0] += 1.0
        source.step_to(dt, *rack.actuators(clock_now[0]))
        assert source.state.ballast_volume == volume
    finally:
        rack.stop()


def test_each_step_moves_simulation_time_by_dt_and_reads_the_actuators_at_its_end():
    source = PlantSource(Plant())
    asked, published = [], []

    def actuators(now):
        asked.append((now, loop.clock.now()))
        return 0.0, 50e-6

    loop = PlantLoop(source, actuators, step_rate=200.0, clock=SimClock(speed=10.0),
                     on_step=lambda steps, t: published.append((steps, t)))
    for _ in range(100):
        loop.step()
    assert loop.clock.now() == pytest.approx(0.5) and source.state.time == pytest.approx(0.5)
    assert source.state.ballast_volume == 50e-6
    # the clock is already at the step's end when the actuators are read there
    assert all(now == clock_now for now, clock_now in asked)
    assert all(b[0] - a[0] == pytest.approx(0.005) for a, b in zip(asked, asked[1:]))
    assert published == [(k, pytest.approx(k * 0.005)) for k in range(1, 101)]
    with pytest.raises(ValueError, match='backwards'):
        loop.clock.advance_to(0.1)


def test_the_pacer_keeps_the_schedule_catches_up_within_max_lag_and_gives_up_beyond():
    pacer = Pacer(period=0.125, max_lag=0.5, start=0.0)     # binary fractions: exact arithmetic
    assert pacer.wait(0.0625) == 0.0625                     # not due yet
    assert pacer.wait(0.125) == 0.0
    pacer.stepped()
    # 0.25 s late: within max_lag, so back-to-back steps, nothing given up
    stepped = 0
    while pacer.wait(0.5) == 0.0:
        pacer.stepped()
        stepped += 1
    assert stepped == 3 and pacer.missed_steps == 0 and pacer.worst_lag == 0.25
    # 1.375 s of nothing (the machine stalled): the late slots are given up and counted once
    assert pacer.wait(2.0) == 0.0
    assert pacer.slips == 1 and pacer.missed_steps == 11 and pacer.lag == 0.0
    with pytest.raises(ValueError, match='positive'):
        Pacer(period=0.0, max_lag=0.05, start=0.0)


def test_a_running_loop_follows_the_speed_factor_and_never_runs_ahead_of_its_schedule(wait_until):
    """
    Check the pacing's invariants at every step, whatever the machine's load.

    Simulation time is never ahead of speed x wall time, and lags behind it only by max_lag
    plus the steps the loop counted as given up.
    """
    source = PlantSource(Plant())
    speed, step_rate, max_lag = 20.0, 100.0, 0.05
    seen, broken = [], []

    def check(steps, sim_time):
        wall = time.monotonic() - started
        status = loop.status()
        seen.append(sim_time)
        given_up = status.missed_steps * loop.dt
        if not (sim_time <= speed * wall + loop.dt
                and sim_time + given_up >= speed * (wall - max_lag) - 2 * loop.dt):
            broken.append((sim_time, wall, status))

    loop = PlantLoop(source, lambda now: (0.0, 0.0), step_rate, clock=SimClock(speed),
                     max_lag=max_lag, on_step=check)
    started = time.monotonic()
    loop.start()
    try:
        assert wait_until(lambda: loop.steps >= 1000 or loop.error is not None, timeout=30.0)
    finally:
        loop.stop()
    assert loop.error is None and not broken, broken[:3]
    assert all(b - a == pytest.approx(loop.dt) for a, b in zip(seen, seen[1:]))   # never jumps


def test_a_step_error_stops_the_loop_and_is_kept(wait_until):
    source = PlantSource(Plant())
    broken = PlantLoop(source, lambda now: (math.nan, 0.0), step_rate=100.0).start()
    assert wait_until(lambda: not broken.running, timeout=5.0)
    assert isinstance(broken.error, ValueError) and 'wing angle' in str(broken.error)


def test_bad_rates_and_speeds_are_refused_by_name():
    with pytest.raises(ValueError, match='step_rate'):
        PlantLoop(PlantSource(Plant()), lambda now: (0.0, 0.0), step_rate=0.0)
    with pytest.raises(ValueError, match='speed'):
        SimClock(speed=0.0)


def test_reset_puts_the_body_back_at_rest_and_time_goes_on():
    source = PlantSource(Plant())
    for _ in range(300):
        source.step_to(0.01, 0.5, 2e-4)
    assert source.state.z > 0.3 and source.state.w > 0.0
    source.reset([0.0, 0.175, 0.0, 0.0, 0.0, 0.0])
    state = source.state
    assert (state.x, state.z, state.w, state.theta) == (0.0, 0.175, 0.0, 0.0)
    assert state.time == pytest.approx(3.0) and state.wing_angle == 0.5    # the actuators stay


def test_bench_actuators_hold_the_latest_report():
    bench = BenchActuators()
    assert bench(0.0) == (0.0, 0.0)
    bench.wing(0.4)
    bench.ballast(1e-4)
    bench.wing(math.nan)
    assert bench(5.0) == (0.4, 1e-4) and (bench.wing_reports, bench.ballast_reports) == (1, 1)


def test_same_commands_at_the_same_simulation_times_give_the_same_truth(tmp_path):
    """Determinism: the plant flying the emulated servo and pump on simulation time."""
    def run(index):
        loop = None
        clock = SimClock(speed=50.0)
        source = PlantSource(Plant())
        rack = DeviceRack(str(tmp_path / f'devices{index}'), source, clock=clock.now, seed=7,
                          speed=50.0).start()
        try:
            loop = PlantLoop(source, rack.actuators, 100.0, clock=clock)
            for step in range(1500):
                if step == 100:
                    goal = dxl.position_from_angle(0.5)
                    heavy = ballast_protocol.encode(ballast_protocol.SetTarget(2e-4))
                    for device, frame in (
                            ('wing', dxl.encode(dxl.write(1, dxl.TORQUE_ENABLE, 1))),
                            ('wing', dxl.encode(dxl.write(1, dxl.GOAL_POSITION, goal))),
                            ('ballast', heavy)):
                        rack._call(device, lambda emulator: emulator.feed(frame, clock.now()))
                loop.step()
            return source.state
        finally:
            rack.stop()

    first, second = run(1), run(2)
    assert first.z > 0.2 and first.wing_angle == pytest.approx(0.5, abs=1e-3)
    assert first == second


def test_the_emulated_servo_reports_the_angle_the_plant_flies(tmp_path):
    """Through the Dynamixel protocol: Present Position is the wing angle of the plant."""
    clock_now = [0.0]
    rack = DeviceRack(str(tmp_path / 'devices'), clock=lambda: clock_now[0]).start()
    try:
        wing = rack.emulators['wing']
        wing.feed(
            dxl.encode(
                dxl.InstructionPacket(1, dxl.INST_WRITE, bytes((dxl.TORQUE_ENABLE[0], 0, 1)))
            ),
            0.0,
        )
        goal = dxl.position_from_angle(math.radians(-25.0))
        wing.feed(
            dxl.encode(
                dxl.InstructionPacket(
                    1, dxl.INST_WRITE, bytes((dxl.GOAL_POSITION[0], 0)) + dxl.pack_value(goal, 4)
                )
            ),
            0.0,
        )
        source = PlantSource(Plant())
        for _ in range(200):
            clock_now[0] += 0.01
            source.step_to(0.01, *rack.actuators(clock_now[0]))
        assert source.state.wing_angle == pytest.approx(
            math.radians(-25.0), abs=2 * math.pi / 4096
        )
        assert rack.emulators['ballast'].reading().flags & ballast_protocol.FLAG_MOVING == 0
    finally:
        rack.stop()


def test_a_flood_weighs_the_buoy_down_for_its_duration_then_the_water_leaves():
    source = PlantSource(Plant(initial_state=[0.0, 2.0, 0.0, 0.0, 0.0, 0.0]))
    assert source.inject('flood', duration=5.0, value=0.5) == 'plant: flood of 0.5 kg for 5 s'
    density = source.plant.dynamics.params.reference_density
    for _ in range(300):                                # 3 s flooded
        source.step_to(0.01, math.pi / 2, 0.0)
    flooded = source.state
    assert flooded.ballast_volume == pytest.approx(0.5 / density)
    assert flooded.net_buoyancy_mass == pytest.approx(0.5, rel=0.01)
    assert flooded.z > 2.05 and flooded.w > 0.0         # sinking
    for _ in range(300):                                # past the 5 s: dry again
        source.step_to(0.01, math.pi / 2, 0.0)
    assert source.state.ballast_volume == 0.0
    with pytest.raises(ValueError, match="plant does not support fault 'leak'"):
        source.inject('leak')
    assert source.inject('flood') == 'plant: flood of 0.8 kg until cleared'
    assert source.inject('clear') == 'plant: cleared all faults'
    source.step_to(0.01, math.pi / 2, 0.0)
    assert source.state.ballast_volume == 0.0


@pytest.mark.parametrize('speed, steps', [(1.0, 1), (2.0, 1), (4.0, 2), (10.0, 5), (20.0, 5),
                                          (100.0, 5)])
def test_clock_goes_out_at_most_clock_rate_a_wall_second_and_never_coarser_than_its_period(
        speed, steps):
    # 100 Hz steps, 200 /clock a wall second, 50 ms of simulation time at most between two.
    assert clock_every(speed, 100.0, 200.0, 0.05) == steps
    assert clock_every(speed, 100.0, 200.0, 0.001) == 1      # a period below a step: every step
