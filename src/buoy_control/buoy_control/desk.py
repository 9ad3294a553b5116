"""
The mission machine and the safety supervisor flown against the dynamics plant (no ROS).

A desk run: the buoy_model Plant with the emulated pump's flow (10 mL/s) and tank
(+-500 mL), the sensors sampled at their drivers' rates, the machine and the supervisor
stepped at ``control_rate``. Much faster than real time; the unit tests, ``mission check
--fly`` and the controller tuning in the README use it.
"""
from dataclasses import dataclass, field

from buoy_model import load_parameters, Plant

from .machine import MissionMachine
from .phases import ACTIVE_PHASES, Phase
from .safety import Heartbeat, SafetyLimits, SafetySupervisor
from .sensors import Sensors

PLANT_DT = 0.02          # s
SENSOR_PERIOD = 0.1      # s, the depth driver's rate; the other sensors share it here


@dataclass
class Sample:
    """One logged instant: time (s), X and depth of the port (m), phase, commands."""

    time: float
    x: float
    depth: float
    phase: Phase
    wing: float
    ballast: float


@dataclass
class DeskRun:
    """The outcome of :func:`fly`: samples, events and safety triggers in order."""

    samples: list = field(default_factory=list)
    events: list = field(default_factory=list)
    triggers: list = field(default_factory=list)
    machine: MissionMachine = None
    supervisor: SafetySupervisor = None

    def phases(self):
        """Return the phases entered, in order, without repeats."""
        order = []
        for event in self.events:
            if not order or order[-1] != event.to_phase:
                order.append(event.to_phase)
        return order


def make_plant(initial_depth=None, pump_rate=10e-6, volume_range=(-500e-6, 500e-6)):
    """Make a Plant with the emulated pump's flow and tank limits."""
    params = load_parameters(overrides={
        'actuators.ballast_flow_rate': pump_rate,
        'actuators.ballast_min_volume': volume_range[0],
        'actuators.ballast_max_volume': volume_range[1]})
    plant = Plant(params, wing_angle=1.5707963267948966)
    if initial_depth is not None:
        plant = Plant(params, initial_state=[0.0, initial_depth, 0.0, 0.0, 0.0, 0.0],
                      wing_angle=1.5707963267948966)
    return plant


def fly(mission, plan, t_end, plant=None, on_step=None, control_period=0.1):
    """
    Fly ``mission`` for at most ``t_end`` s of simulated time; returns a DeskRun.

    ``on_step(time, plant, sensors)`` may inject faults by changing what the sensors see
    (return False to stop feeding a sensor). The run stops early once the mission is
    COMPLETE or has aborted and is back at the surface.
    """
    plant = plant or make_plant()
    sensors = Sensors()
    machine = MissionMachine(sensors)
    supervisor = SafetySupervisor(SafetyLimits.from_mission(mission))
    supervisor.set_limits(supervisor.limits)    # the mission's plan
    run = DeskRun(machine=machine, supervisor=supervisor)
    machine.start(mission, plan)
    now, next_control = 0.0, 0.0
    feed = {'depth': True, 'imu': True, 'hull': True, 'wing': True, 'ballast': True}
    while now < t_end:
        if now >= next_control:
            next_control += control_period
            truth = plant.sensors()
            if on_step is not None:
                feed = on_step(now, plant, sensors) or feed
            if feed['depth']:
                sensors.on_depth(now, truth.port_depth)
            if feed['imu']:
                sensors.on_imu(now)
            if feed['hull']:
                sensors.on_hull(now, 100000.0, sensors.leak)
            if feed['wing']:
                sensors.on_wing(now, plant.wing_angle, plant.wing_target, sensors.wing_error,
                                sensors.wing_torque)
            if feed['ballast']:
                sensors.on_ballast(now, plant.ballast_volume, plant.ballast_target,
                                   sensors.ballast_fault, False)
            command, events = machine.step(now)
            run.events.extend(events)
            status = machine.status(now)
            supervisor.on_heartbeat(Heartbeat(now, status.phase, status.phase_elapsed,
                                              status.phase_timeout, status.mission_elapsed))
            latched, triggers = supervisor.step(now, sensors)
            run.triggers.extend(triggers)
            if latched is not None and machine.phase in ACTIVE_PHASES:
                machine.abort(latched.reason, latched.cause)
            if supervisor.latched is not None:
                command = supervisor.emergency_command(sensors)
            if command is not None:
                plant.command_wing(command.wing_angle)
                plant.command_ballast(command.ballast_volume)
            run.samples.append(Sample(now, plant.state_vector[0], truth.port_depth, machine.phase,
                                      plant.wing_angle, plant.ballast_volume))
            surfaced = truth.port_depth < mission.limits.surface_depth
            if machine.phase == Phase.COMPLETE or (machine.phase == Phase.ABORT and surfaced):
                break
        plant.step(PLANT_DT)
        now = plant.time
    return run
