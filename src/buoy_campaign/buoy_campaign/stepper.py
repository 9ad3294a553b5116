"""
The emulated servo's and pump's motion over many plant steps, compiled (no ROS).

The engine keeps the actuators' state in the emulators' own
:class:`~buoy_sim.emulators.actuators.ServoModel` and ``PumpModel`` objects, which take the
commands as in the graph (``set_goal``, ``set_torque``, ``set_target``, ``jammed``). Their
motion between two events of the run is :func:`actuator_steps`: ``ServoModel.step`` and
``PumpModel.step`` once per plant step, compiled with numba so that the plant's steps cost
no Python call each (a test checks it against the two ``step`` methods step by step).
"""
import math

from buoy_model.kernel import jit
import numpy as np

SERVO_FIELDS = ('angle', 'goal', 'rate', 'torque_enabled')
PUMP_FIELDS = ('volume', 'target', 'max_flow_rate', 'min_volume', 'max_volume', 'jammed')
# totals[...] that actuator_steps adds to
PUMPED_OUT = 0        # m^3 pushed out of the tank (the buoy getting lighter)
PUMP_RUNNING = 1      # s the pump moved water
SERVO_MOVING = 2      # s the wing turned
N_TOTALS = 3


@jit
def actuator_steps(dt, servo, pump, wing_angles, volumes, totals):
    """
    Move the servo and the pump through ``len(wing_angles)`` steps of ``dt`` s.

    ``servo`` [angle, goal, rate, torque 0/1] and ``pump`` [volume, target, max flow, min,
    max, jammed 0/1] are updated in place; the positions after each step go to
    ``wing_angles`` and ``volumes``; ``totals`` gains the pumped-out volume and the running
    times (indices PUMPED_OUT, PUMP_RUNNING, SERVO_MOVING). Returns (wing velocity, pump
    flow) of the last step (rad/s, m^3/s).
    """
    velocity = 0.0
    flow = 0.0
    for k in range(wing_angles.shape[0]):
        velocity = 0.0
        if servo[3] > 0.0:
            error = servo[1] - servo[0]
            move = math.copysign(min(abs(error), servo[2] * dt), error)
            servo[0] += move
            velocity = move / dt
            if move != 0.0:
                totals[SERVO_MOVING] += dt
        error = pump[1] - pump[0]
        flow = 0.0
        if pump[5] == 0.0 and error != 0.0:
            move = math.copysign(min(abs(error), pump[2] * dt), error)
            before = pump[0]
            pump[0] = min(pump[4], max(pump[3], pump[0] + move))
            flow = move / dt
            totals[PUMP_RUNNING] += dt
            if pump[0] < before:
                totals[PUMPED_OUT] += before - pump[0]
        wing_angles[k] = servo[0]
        volumes[k] = pump[0]
    return velocity, flow


class Actuators:
    """Packs the two models for :func:`actuator_steps` and unpacks them after it."""

    def __init__(self, servo, pump):
        self.servo, self.pump = servo, pump
        self._servo = np.zeros(len(SERVO_FIELDS))
        self._pump = np.zeros(len(PUMP_FIELDS))
        self.totals = np.zeros(N_TOTALS)

    def steps(self, dt, count):
        """Move both through ``count`` steps; returns (wing angles, volumes) after each."""
        servo, pump = self.servo, self.pump
        packed_servo, packed_pump = self._servo, self._pump
        packed_servo[:] = (servo.angle, servo.goal, servo.rate,
                           1.0 if servo.torque_enabled else 0.0)
        packed_pump[:] = (pump.volume, pump.target, pump.max_flow_rate, pump.min_volume,
                          pump.max_volume, 1.0 if pump.jammed else 0.0)
        wing_angles, volumes = np.empty(count), np.empty(count)
        servo.velocity, pump.flow_rate = actuator_steps(dt, packed_servo, packed_pump,
                                                        wing_angles, volumes, self.totals)
        servo.angle, pump.volume = float(packed_servo[0]), float(packed_pump[0])
        return wing_angles, volumes
