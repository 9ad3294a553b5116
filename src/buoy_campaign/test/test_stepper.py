"""The compiled actuator motion is the emulators' ServoModel.step and PumpModel.step."""
import math

from buoy_campaign.stepper import (Actuators, PUMP_RUNNING, PUMPED_OUT, SERVO_MOVING)
from buoy_sim.emulators.actuators import PumpModel, ServoModel
import numpy as np
import pytest

DT = 0.01


@pytest.mark.parametrize('goal, rate, target, jammed, torque', [
    (math.radians(30), 1.0, -300e-6, False, True),     # both move, the pump reaches its limit
    (-1.2, 4.8, 200e-6, False, True),
    (0.5, 1.0, 100e-6, True, False),                   # jammed pump, servo without torque
    (0.0, 1.0, 0.0, False, True),                      # nothing to do
])
def test_actuator_steps_follow_the_emulators_models_step_by_step(
        goal, rate, target, jammed, torque):
    reference_servo, reference_pump = ServoModel(angle=0.3), PumpModel(volume=-250e-6)
    servo, pump = ServoModel(angle=0.3), PumpModel(volume=-250e-6)
    for model in (reference_servo, servo):
        model.set_torque(torque)
        model.set_goal(goal, rate)
    for model in (reference_pump, pump):
        model.set_target(target)
        model.jammed = jammed
    reference_servo.step(0.0)
    reference_pump.step(0.0)
    actuators = Actuators(servo, pump)
    moving = running = pumped_out = 0.0
    totals = np.zeros(3)
    for index in range(1, 201):
        before_angle, before_volume = reference_servo.angle, reference_pump.volume
        reference_servo.step(index * DT)
        reference_pump.step(index * DT)
        moving += DT if reference_servo.angle != before_angle else 0.0
        running += DT if reference_pump.flow_rate != 0.0 else 0.0
        pumped_out += max(0.0, before_volume - reference_pump.volume)
        angles, volumes = actuators.steps(DT, 1)
        totals += actuators.totals
        # The models step to absolute times: their dt carries the rounding of the times.
        assert angles[0] == pytest.approx(reference_servo.angle, abs=1e-12)
        assert volumes[0] == pytest.approx(reference_pump.volume, abs=1e-15)
        assert servo.velocity == pytest.approx(reference_servo.velocity, abs=1e-9)
        assert pump.flow_rate == pytest.approx(reference_pump.flow_rate, abs=1e-12)
    assert totals[SERVO_MOVING] == pytest.approx(moving)
    assert totals[PUMP_RUNNING] == pytest.approx(running)
    assert totals[PUMPED_OUT] == pytest.approx(pumped_out)


def test_many_steps_in_one_call_end_where_single_steps_end():
    one = Actuators(ServoModel(), PumpModel())
    many = Actuators(ServoModel(), PumpModel())
    for actuators in (one, many):
        actuators.servo.set_torque(True)
        actuators.servo.set_goal(1.0, 1.0)
        actuators.pump.set_target(120e-6)
    for _ in range(50):
        one.steps(DT, 1)
    angles, volumes = many.steps(DT, 50)
    assert angles[-1] == one.servo.angle and volumes[-1] == one.pump.volume
