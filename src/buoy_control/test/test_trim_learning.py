"""
The depth hold learns its trim: designed on the linearised plant, checked on the plant.

A park at 4 m on a plant whose neutral ballast volume is 20 mL off the zero the hold starts
from (the buoy_control README, Controllers, gives the step responses these tests check).
"""
import math

from buoy_control.controllers import (DepthHold, HOLD_DAMPING, HOLD_GAIN, TRIM_GAIN,
                                      TRIM_WITHIN)
from buoy_control.sensors import VerticalVelocity
from buoy_model import Dynamics, load_parameters, Plant
from buoy_model.iosystem import buoy_system
import control
import numpy as np
import pytest

PARK, BAND = 4.0, 0.3         # m: the demo mission's park depth and dead band
MIS_TRIM = 20e-6              # m^3
SETTLING = 150.0              # s: after this the park stays inside its dead band (README)
CONTROL_PERIOD, PLANT_DT = 0.1, 0.02


def hold_on_plant(trim_gain, mis_trim=MIS_TRIM, t_end=600.0, trim=0.0):
    """Return (times, depths, learnt trims) of a park held on a mis-trimmed plant."""
    neutral = load_parameters()
    params = load_parameters(overrides={
        'vehicle.hull_volume': neutral['vehicle.mass'] / neutral.reference_density + mis_trim,
        'actuators.ballast_flow_rate': 10e-6,
        'actuators.ballast_min_volume': -500e-6, 'actuators.ballast_max_volume': 500e-6})
    plant = Plant(params, initial_state=[0.0, PARK - 0.175, 0.0, 0.0, 0.0, 0.0],
                  wing_angle=math.pi / 2)
    hold = DepthHold(PARK, BAND, (-500e-6, 500e-6), trim=trim, trim_gain=trim_gain)
    velocity = VerticalVelocity()
    times, depths, trims = [], [], []
    next_control = 0.0
    while plant.time < t_end:
        if plant.time >= next_control - 1e-9:
            next_control += CONTROL_PERIOD
            depth = plant.sensors().port_depth
            velocity.add(plant.time, depth)
            plant.command_ballast(hold.update(depth, velocity.value(plant.time), plant.time))
            times.append(plant.time)
            depths.append(depth)
            trims.append(hold.trim)
        plant.step(PLANT_DT)
    return np.array(times), np.array(depths), np.array(trims)


def test_without_learning_the_mis_trim_pushes_the_park_out_of_its_dead_band():
    times, depths, _ = hold_on_plant(trim_gain=0.0)
    late = depths[times > SETTLING]
    # The plant is light by 20 mL; the offset is the mis-trim over the gain: 20 mL / 60 mL/m
    # = 0.33 m above the park, beyond the 0.3 m dead band (nudges and stillness blur it).
    assert abs(np.median(late) - (PARK - MIS_TRIM / HOLD_GAIN)) < 0.06
    assert np.mean(np.abs(late - PARK) > BAND) > 0.3


def test_the_learnt_trim_keeps_the_park_inside_its_dead_band_after_the_settling_time():
    times, depths, trims = hold_on_plant(trim_gain=TRIM_GAIN)
    assert np.all(np.abs(depths[times > SETTLING] - PARK) <= BAND)
    assert abs(trims[-1] - MIS_TRIM) < 5e-6      # within a nudge of the truth


def test_an_identified_trim_needs_no_learning():
    times, depths, trims = hold_on_plant(trim_gain=TRIM_GAIN, trim=MIS_TRIM, t_end=300.0)
    assert np.all(np.abs(depths[times > 30.0] - PARK) <= BAND)
    assert abs(trims[-1] - MIS_TRIM) < 5e-6


def test_the_trim_is_not_learnt_far_from_the_target():
    hold = DepthHold(PARK, BAND, (-500e-6, 500e-6))
    hold.update(PARK + TRIM_WITHIN + 1.0, 0.1, 0.0)
    hold.update(PARK + TRIM_WITHIN + 1.0, 0.1, 10.0)
    assert hold.trim == 0.0
    hold.update(PARK + 0.5, 0.0, 20.0)
    assert hold.trim == pytest.approx(-TRIM_GAIN * 0.5 * 10.0)


def linearised_hold():
    """Return the closed loop of the hold on the plant linearised in Argo mode (2 cm/s sink)."""
    dynamics = Dynamics().with_parameters(water_depth=1e9)
    system = buoy_system(dynamics)
    state, inputs = control.find_eqpt(
        system, [0.0, PARK, 0.0, 0.0, 0.02, 0.0], [math.pi / 2, 1e-6],
        y0=[PARK, 0.0, 0.0, 0.02], iu=[0], ix=[0, 1], iy=[3], idx=[2, 3, 4, 5])
    linear = system.linearize(state, inputs)
    # Heave alone (Z, w): in Argo mode pitch and surge hardly couple to it, and their own
    # modes (the 4.5 s pendulum, undamped at rest in this linearisation) are no concern here.
    heave = [1, 4]
    depth = control.ss(linear.A[np.ix_(heave, heave)], linear.B[heave, 1:2],
                       linear.C[0:1, heave], 0.0)
    s = control.tf('s')
    # The velocity is a 2 s least-squares slope: about a first-order lag of 1 s.
    hold = HOLD_GAIN + HOLD_DAMPING * s / (1.0 + s) + TRIM_GAIN / s
    return control.feedback(control.tf(depth) * hold, 1)


def test_the_trim_gain_keeps_the_linearised_hold_well_damped():
    poles = [p for p in linearised_hold().poles() if abs(p) > 1e-6]
    assert all(p.real < 0 for p in poles)
    damping = min(-p.real / abs(p) for p in poles)
    assert damping > 0.5
    slowest = max(p.real for p in poles)
    assert slowest < -1.0 / 60.0        # the trim is learnt within minutes


def test_the_holds_start_from_the_trim_of_the_model_the_mission_plans_with(example, tmp_path):
    from buoy_control.machine import MissionMachine
    from buoy_control.mission import load_mission_file
    from buoy_control.phases import Phase
    from buoy_control.plan import make_plan, Physics
    neutral = load_parameters()
    identified = tmp_path / 'identified.yaml'
    identified.write_text('/**:\n  ros__parameters:\n    vehicle:\n      hull_volume: '
                          f'{neutral["vehicle.mass"] / neutral.reference_density + MIS_TRIM!r}\n')
    physics = Physics(Dynamics(load_parameters(identified)))
    mission = load_mission_file(example('tank_demo.yaml'), physics)
    plan = make_plan(mission, physics)
    assert plan.trim == pytest.approx(MIS_TRIM, abs=1e-12)
    assert make_plan(mission, Physics()).trim == 0.0
    machine = MissionMachine()
    assert machine.trim == 0.0
    machine.start(mission, plan)
    machine.step(0.0)
    assert machine.phase == Phase.SELF_TEST and machine.trim == pytest.approx(MIS_TRIM)


def test_transits_ballast_about_the_trim_the_holds_learnt(make_mission, feeder):
    """Descents, profiles and ascents command their buoyancy about the trim, not about zero."""
    from buoy_control.machine import MissionMachine
    from buoy_control.phases import Phase
    mission, plan = make_mission(
        '  - argo_profile: {park_depth: 3.0, park_time: 60, profile_depth: 6.0}\n')
    plan.trim = MIS_TRIM
    machine = MissionMachine()
    feed = feeder(machine)
    assert machine.start(mission, plan) == ''
    values = mission.segments[0].values
    density = mission.vehicle.water_density
    feed.run(0.0, 2.0, lambda t: 0.4)
    assert machine.phase == Phase.DESCENT
    assert machine.command.ballast_volume == pytest.approx(
        MIS_TRIM + values.descent_buoyancy / density, abs=1e-12)
    feed.run(2.1, 3.0, lambda t: 3.0)
    assert machine.phase == Phase.PARK
    feed.run(3.1, 64.0, lambda t: 3.2)         # 0.2 m deep: the hold learns a lighter trim
    assert machine.phase == Phase.PROFILE_DESCENT
    learnt = machine.trim
    assert learnt < MIS_TRIM - 10e-6
    assert machine.command.ballast_volume == pytest.approx(
        learnt + values.descent_buoyancy / density, abs=1e-12)
    feed.run(64.1, 65.0, lambda t: 6.0)
    assert machine.phase == Phase.ASCENT
    assert machine.command.ballast_volume == pytest.approx(
        learnt - plan.ascent_buoyancy[0] / density, abs=1e-12)
