"""
The campaign engine: one mission flown headless, in lockstep on simulation time (no ROS).

:func:`fly` runs the objects the nodes run, built from the files the nodes read: the
:class:`~buoy_control.machine.MissionMachine` (the mission node), the
:class:`~buoy_control.safety.SafetySupervisor` with its own
:class:`~buoy_control.sensors.Sensors` (the safety node), the drivers' dead-man
(:class:`~buoy_drivers.command_guard.DeadMan`), the emulated servo and pump
(:class:`~buoy_sim.emulators.actuators.ServoModel`, ``PumpModel``) and the dynamics
:class:`~buoy_model.Plant`. Each is stepped at its node's rate: the plant at the plant node's
``step_rate``, the machine at ``control_rate``, the heartbeat at ``state_rate`` and on every
transition, the supervisor's checks at ``check_rate`` and on every depth reading, its status
at ``status_rate`` and on every change, its command refresh every ``command_period``. The
sensors are read at their drivers' rates with the emulators' noise, quantisation and the
serial latency (:mod:`buoy_campaign.instruments`). All randomness comes from one
``numpy.random.Generator`` per run, seeded by :attr:`RunSpec.seed`: the same spec gives the
same result.
"""
from dataclasses import dataclass, field
import heapq
import math

from buoy_control.machine import COMMAND_REFRESH, MissionMachine
from buoy_control.phases import Phase, phase_name
from buoy_control.safety import (EMERGENCY_MARGIN, Heartbeat, MISSION_ABORT, OVERTIME_GRACE,
                                 SafetyLimits, SafetySupervisor)
from buoy_control.sensors import Sensors
from buoy_drivers.command_guard import clip, DeadMan, DEADMAN_CHECK_PERIOD, RESEND, TRIP
from buoy_drivers.protocols import ballast, dynamixel
from buoy_log.summary import (leg_angle, PUMP_AT_TARGET, steady_samples, through_water,
                              WING_AT_TARGET)
from buoy_model import kernel, load_parameters, ParameterError, Plant
from buoy_model.energy import PowerModel
from buoy_sim.emulators.actuators import PumpModel, ServoModel
from buoy_sim.emulators.ballast_emulator import STALL_DETECT_TIME
from buoy_sim.emulators.values import HullTruth
from buoy_sim.plant_source import DEFAULT_FLOOD
import numpy as np

from . import configuration
from .instruments import DepthReading, quantised, sensor_models, TICK
from .stepper import Actuators, PUMP_RUNNING, PUMPED_OUT, SERVO_MOVING

DEVICES = ('depth', 'imu', 'hull', 'wing', 'ballast')
NODES = ('mission', 'safety')
# Fault kind -> the targets it applies to (the emulators' and the plant's vocabulary).
FAULT_TARGETS = {
    'leak': frozenset({'hull'}),
    'unplug': frozenset(DEVICES),
    'silence': frozenset(DEVICES + NODES),
    'freeze': frozenset({'imu'}),
    'overload': frozenset({'wing'}),
    'stall': frozenset({'ballast'}),
    'flood': frozenset({'plant'}),
}
EPSILON = 1e-9              # s: times this close are the same instant
NOISE_BLOCK = 4096          # normal draws taken from the generator at once
HULL_AIR = HullTruth()      # the hull's air as the plant gives it to the hull board: constant
PHASE_NAMES = {phase_name(p): p for p in Phase}
PHASE_LABELS = {p: phase_name(p) for p in Phase}


class RunSpecError(ValueError):
    """A RunSpec the engine cannot fly; the message names the field and the value."""


@dataclass(frozen=True)
class FaultSpec:
    """
    One fault: what (``kind`` on ``target``), when it strikes, for how long.

    It strikes once every condition given holds, then after ``delay`` s: ``at_phase`` (the
    mission has entered that phase, by name: 'hold', 'glide_dive', ...), ``at_time`` (mission
    time, s from the start) and ``at_depth`` (the buoy at or below it, m). ``duration`` None:
    for good; a node silenced for a duration is respawned afterwards, as the launcher does.
    ``value``: the fault's magnitude where it has one (flood: kg of water; 0 = its default).
    """

    kind: str
    target: str
    at_phase: str = None
    at_time: float = None
    delay: float = 0.0
    duration: float = None
    at_depth: float = None
    value: float = 0.0


@dataclass(frozen=True)
class RunSpec:
    """One run: a mission file, a seed, the sea and the vehicle (overrides), the faults."""

    mission: str
    seed: int = 0
    plant_overrides: dict = field(default_factory=dict)
    plant_params_file: str = None
    control_params_file: str = None
    faults: tuple = ()
    time_limit: float = None
    keep_trajectory: bool = False
    drivers_params_file: str = None
    energy_params_file: str = None
    keep_readings: bool = False


@dataclass
class RunResult:
    """What a run did; ``measures`` keys are documented in the package README."""

    outcome: str
    cause: str
    events: list
    measures: dict
    trajectory: dict = None
    triggers: list = field(default_factory=list)
    readings: list = None


def check_fault(index, fault):
    """Raise RunSpecError naming ``faults[index]``'s bad field, if any."""
    where = f'faults[{index}]'
    if not isinstance(fault, FaultSpec):
        raise RunSpecError(f'{where}: not a FaultSpec: {fault!r}')
    if fault.kind not in FAULT_TARGETS:
        raise RunSpecError(f'{where}.kind: unknown fault kind {fault.kind!r}; known: '
                           f'{", ".join(sorted(FAULT_TARGETS))}')
    if fault.target not in FAULT_TARGETS[fault.kind]:
        raise RunSpecError(f'{where}.target: {fault.kind} does not apply to {fault.target!r}; '
                           f'it applies to: {", ".join(sorted(FAULT_TARGETS[fault.kind]))}')
    if fault.at_phase is None and fault.at_time is None and fault.at_depth is None:
        raise RunSpecError(f'{where}: give at least one of at_phase, at_time, at_depth')
    if fault.at_phase is not None and fault.at_phase not in PHASE_NAMES:
        raise RunSpecError(f'{where}.at_phase: unknown phase {fault.at_phase!r}; known: '
                           f'{", ".join(PHASE_NAMES)}')
    for name in ('at_time', 'delay', 'duration', 'at_depth', 'value'):
        value = getattr(fault, name)
        if value is None:
            continue
        if isinstance(value, bool) or not isinstance(value, (int, float)) or (
                not math.isfinite(value) or value < 0):
            raise RunSpecError(f'{where}.{name}: must be a number >= 0, got {value!r}')


def check_spec(spec):
    """Raise RunSpecError naming the first field of ``spec`` the engine cannot fly."""
    if not isinstance(spec, RunSpec):
        raise RunSpecError(f'not a RunSpec: {spec!r}')
    if isinstance(spec.seed, bool) or not isinstance(spec.seed, int) or spec.seed < 0:
        raise RunSpecError(f'seed: must be an integer >= 0, got {spec.seed!r}')
    if not isinstance(spec.plant_overrides, dict):
        raise RunSpecError(f'plant_overrides: must be a mapping of dotted keys, got '
                           f'{spec.plant_overrides!r}')
    if spec.time_limit is not None and not (
            isinstance(spec.time_limit, (int, float)) and spec.time_limit > 0):
        raise RunSpecError(f'time_limit: must be a positive number of s, got '
                           f'{spec.time_limit!r}')
    for index, fault in enumerate(spec.faults):
        check_fault(index, fault)


# --- the devices ---------------------------------------------------------------------------
class Devices:
    """
    The emulated servo and pump with the drivers in front of them, and the devices' faults.

    A command reaches a device through its driver: clipped to the driver's range, the servo
    rate quantised to the profile-velocity unit and the goal to a position tick, as the wing
    driver writes them. A latched servo overload or pump stall is cleared by the next command
    once the fault is over (the drivers' ``recover_on_command``).
    """

    def __init__(self, drivers, servo, pump):
        self.wing_driver = drivers['wing_driver']
        self.ballast_driver = drivers['ballast_driver']
        self.servo, self.pump = servo, pump
        self.wing_limits = (self.wing_driver['min_angle'], self.wing_driver['max_angle'])
        self.ballast_limits = (max(self.ballast_driver['min_volume'], pump.min_volume),
                               min(self.ballast_driver['max_volume'], pump.max_volume))
        self.dead_men = {name: DeadMan(drivers[name + '_driver']['deadman_timeout'])
                         for name in ('wing', 'ballast')}
        self.silent = set()           # devices (or their drivers) not answering
        self.active = {}              # fault kind -> value, of the devices' own faults
        self.hardware_error = 0
        self.stall_latched = False
        self._no_flow_since = None

    def wing(self, angle, rate, now, commanded=True):
        """
        Execute a wing command in the wing driver (rad, rad/s; 0: its default rate).

        ``commanded`` False: the driver's own safe state, which the dead-man does not hear.
        """
        if 'wing' in self.silent:
            return
        if self.hardware_error and self.wing_driver['recover_on_command'] and (
                'overload' not in self.active):
            self.hardware_error = 0
            self.servo.set_torque(True)
        rate = rate if rate > 0 else self.wing_driver['default_rate']
        velocity = max(1, round(rate / dynamixel.VELOCITY_UNIT))
        goal = dynamixel.angle_from_position(dynamixel.position_from_angle(
            clip(angle, *self.wing_limits) + self.wing_driver['angle_offset']))
        self.servo.set_goal(goal - self.wing_driver['angle_offset'],
                            velocity * dynamixel.VELOCITY_UNIT)
        if commanded:
            self.dead_men['wing'].command(now)

    def ballast(self, volume, now, commanded=True):
        """Execute a ballast command in its driver (m^3, + heavy; ``commanded``: as wing)."""
        if 'ballast' in self.silent:
            return
        if self.stall_latched and self.ballast_driver['recover_on_command'] and (
                'stall' not in self.active):
            self.stall_latched = False
        self.pump.set_target(clip(volume, *self.ballast_limits))
        if commanded:
            self.dead_men['ballast'].command(now)

    def safe_state(self, name, now):
        """Send a driver's dead-man safe state: ballast lightest, or wings to Argo."""
        if name == 'ballast':
            self.ballast(self.ballast_limits[0], now, commanded=False)
        else:
            self.wing(clip(math.pi / 2, *self.wing_limits), self.wing_driver['default_rate'],
                      now, commanded=False)

    def watch_pump(self, now):
        """Run the pump controller's stall detection: commanded without flow for a while."""
        if self.pump.commanded and self.pump.flow_rate == 0.0 and self.pump.jammed:
            if self._no_flow_since is None:
                self._no_flow_since = now
            if now - self._no_flow_since >= STALL_DETECT_TIME:
                self.stall_latched = True
        else:
            self._no_flow_since = None

    @property
    def ballast_fault(self):
        """Return the fault code (BallastState.FAULT_*) the driver reports of the flags."""
        return ballast.fault_of(ballast.FLAG_STALL if self.stall_latched else 0)


# --- the nodes --------------------------------------------------------------------------------
class MissionNode:
    """The mission node's step, heartbeat and command publication, on one MissionMachine."""

    def __init__(self, run):
        self.run = run
        self.machine = MissionMachine(Sensors())
        self.last_command = None
        self.last_command_time = None

    def start(self, mission, plan, now):
        """Serve mission/start: start the machine, publish the plan, step once."""
        refusal = self.machine.start(mission, plan)
        if refusal:
            raise RunSpecError(f'mission: the machine refused to start it: {refusal}')
        self.run.safety_call('on_plan', mission)
        self.step(now)

    def step(self, now):
        """Step the machine: transitions, heartbeat on events, commands when new or due."""
        self.run.take_imu(self.machine.sensors, now)
        command, events = self.machine.step(now)
        for event in events:
            self.run.on_event(now, event)
            if event.kind == 'abort':
                self.run.safety_call('on_mission_abort', event.message, now)
        if events:
            self.publish_state(now)
        if command is not None and (command != self.last_command or (
                now - self.last_command_time >= COMMAND_REFRESH)):
            self.run.safety_call('forward', command, self.machine.mission.vehicle.wing_rate,
                                 now)
            self.last_command, self.last_command_time = command, now

    def publish_state(self, now):
        """Publish mission/state: the supervisor's heartbeat."""
        status = self.machine.status(now)
        self.run.safety_call('on_heartbeat', Heartbeat(
            now, status.phase, status.phase_elapsed, status.phase_timeout,
            status.mission_elapsed, status.mission_name), status.abort_reason)

    def on_safety_status(self, latched, reason, cause):
        """Take safety/status."""
        self.machine.safety_latch(latched, reason, cause)


class SafetyNode:
    """The safety node's checks, latch, mux and command refresh, on one SafetySupervisor."""

    def __init__(self, run, mission):
        self.run = run
        self.sensors = Sensors()
        limits = SafetyLimits.from_mission(mission)
        self.supervisor = SafetySupervisor(limits)
        self.first_heartbeat = True
        self.forwarded = None         # the last (Command, wing rate) forwarded

    def on_plan(self, mission):
        """Take mission/plan's limits."""
        self.supervisor.set_limits(SafetyLimits.from_mission(mission))

    def forward(self, command, wing_rate, now):
        """Pass the mission's commands to the drivers unless latched."""
        if self.supervisor.latched is None:
            self.forwarded = (command, wing_rate)
            self.run.devices.wing(command.wing_angle, wing_rate, now)
            self.run.devices.ballast(command.ballast_volume, now)

    def on_heartbeat(self, beat, abort_reason):
        """Take mission/state; restore a latch on a first heartbeat in ABORT."""
        self.supervisor.on_heartbeat(beat)
        if self.first_heartbeat and beat.phase == Phase.ABORT:
            self.latch(self.supervisor.trigger(MISSION_ABORT, abort_reason or 'aborted',
                                               beat.time), beat.time)
        self.first_heartbeat = False

    def on_mission_abort(self, message, now):
        """Latch on the mission's own abort event."""
        self.latch(self.supervisor.trigger(MISSION_ABORT, f'mission: {message}', now), now)

    def check(self, now):
        """Run the checks; latch on a trigger."""
        self.run.take_imu(self.sensors, now)
        latched, triggers = self.supervisor.step(now, self.sensors)
        for trigger in triggers:
            self.run.on_trigger(trigger)
        self.latch(latched, now)

    def latch(self, trigger, now):
        """Act on a newly latched Trigger: the emergency command, then the status."""
        if trigger is None:
            return
        self.run.on_latch(now)
        self.send_emergency(now)
        self.publish_status(now)

    def send_emergency(self, now):
        """Send the emergency ascent to both drivers."""
        command = self.supervisor.emergency_command(self.sensors)
        self.run.devices.wing(command.wing_angle, self.supervisor.limits.wing_rate, now)
        self.run.devices.ballast(command.ballast_volume, now)

    def refresh(self, now):
        """While armed, send the current commands again (the drivers' dead-man hears them)."""
        if not self.supervisor.armed:
            return
        if self.supervisor.latched is not None:
            self.send_emergency(now)
        elif self.forwarded is not None:
            command, rate = self.forwarded
            self.run.devices.wing(command.wing_angle, rate, now)
            self.run.devices.ballast(command.ballast_volume, now)

    def publish_status(self, now):
        """Publish safety/status to the mission node and the drivers."""
        latched = self.supervisor.latched
        self.run.mission_call('on_safety_status', latched is not None,
                              latched.reason if latched else '', latched.cause if latched else '')
        for dead_man in self.run.devices.dead_men.values():
            dead_man.status(self.supervisor.armed, now)


# --- the run -----------------------------------------------------------------------------------
class _Task:
    """Run ``action(now)`` every ``period`` s from ``start``."""

    def __init__(self, name, period, action, start=0.0):
        self.name, self.period, self.action, self.due = name, period, action, start


class Run:
    """Fly one RunSpec; :func:`fly` makes one and calls :meth:`fly`."""

    def __init__(self, spec):
        check_spec(spec)
        self.spec = spec
        control = configuration.node_parameters('buoy_control', 'control.yaml',
                                                spec.control_params_file)
        self.mission_values, self.safety_values = control['mission'], control['safety']
        self.drivers = configuration.node_parameters('buoy_drivers', 'drivers.yaml',
                                                     spec.drivers_params_file)
        plant_node = configuration.plant_node_parameters()
        self.text, self.mission, self.plan = configuration.mission_and_plan(
            spec.mission, self.mission_values['plant_params'])
        self.physics = configuration.physics_for(self.mission_values['plant_params'])
        servo, pump = ServoModel(), PumpModel()
        servo.set_torque(True)
        self.devices = Devices(self.drivers, servo, pump)
        self.actuators = Actuators(servo, pump)
        overrides = {'actuators.wing_max_rate': servo.max_rate,
                     'actuators.wing_deadband': 0.0,
                     'actuators.ballast_flow_rate': pump.max_flow_rate,
                     'actuators.ballast_min_volume': pump.min_volume,
                     'actuators.ballast_max_volume': pump.max_volume}
        overrides.update(spec.plant_overrides)
        try:
            params = load_parameters(spec.plant_params_file, overrides)
        except ParameterError as error:
            raise RunSpecError(f'plant_overrides / plant_params_file: {error}') from error
        self.plant = Plant(params, initial_state=[0.0, plant_node['initial_depth'], 0.0, 0.0,
                                                  0.0, 0.0], wing_angle=servo.angle,
                           ballast_volume=pump.volume)
        self.dt = configuration.period(plant_node['step_rate'], 'plant step_rate')
        self.profile, self.gravity = self.plant.dynamics.profile, params['environment.gravity']
        self.reference_density = params.reference_density
        self.sensor_models = sensor_models(self.drivers)
        self.depth_reading = DepthReading(self.sensor_models['depth'],
                                          self.drivers['depth_driver'])
        try:
            self.power = PowerModel.load(spec.energy_params_file)
        except ParameterError as error:
            raise configuration.ConfigurationError(str(error)) from error
        self.rng = np.random.default_rng(spec.seed)
        self._noise, self._drawn = [], NOISE_BLOCK
        self.time_limit = spec.time_limit or self.default_time_limit()
        self.mission_node = MissionNode(self)
        self.safety_node = SafetyNode(self, self.mission)
        self.now = 0.0
        self.depth = self.plant.port_depth
        self.events, self.triggers = [], []
        self.flood = 0.0
        self.frozen_imu = None
        self.readings = [] if spec.keep_readings else None   # (time, device, values)
        self._imu_recorded = None     # the time of the last IMU reading kept
        self.pending = []             # heap of (time, order, action, args): deliveries, faults
        self._order = 0
        self.faults = [[fault, None] for fault in spec.faults]   # [spec, strike time]
        self.unstruck = len(self.faults)
        self.entered = set()          # phases entered so far
        self.abort_time = self.surface_time = None
        self.recorder = Recorder(self)
        self.tasks = self._tasks()

    def default_time_limit(self):
        """
        Return the mission's timeout plus the ascent allowance, s.

        The allowance: the supervisor's overtime grace, the pump's travel over the whole
        tank, the water depth at the slowest emergency ascent (Argo wings, the lightest
        ballast, by the plan's physics) and the emergency margin.
        """
        vehicle, mission = self.mission.vehicle, self.mission
        low, high = vehicle.ballast_range
        speed = self.physics.vertical_speed(vehicle.argo_wing_angle,
                                            -mission.max_ascent_buoyancy)
        return (mission.limits.mission_timeout + OVERTIME_GRACE + (high - low) / vehicle.pump_rate
                + mission.water_depth / speed + EMERGENCY_MARGIN)

    def _tasks(self):
        mission, safety = self.mission_values, self.safety_values
        tasks = [
            _Task('control', configuration.period(mission['control_rate'], 'control_rate'),
                  lambda now: self.mission_call('step', now)),
            _Task('state', configuration.period(mission['state_rate'], 'state_rate'),
                  lambda now: self.mission_call('publish_state', now)),
            _Task('check', configuration.period(safety['check_rate'], 'check_rate'),
                  lambda now: self.safety_call('check', now)),
            _Task('status', configuration.period(safety['status_rate'], 'status_rate'),
                  lambda now: self.safety_call('publish_status', now)),
            _Task('refresh', float(safety['command_period']),
                  lambda now: self.safety_call('refresh', now)),
            _Task('deadman', DEADMAN_CHECK_PERIOD, self.check_dead_men),
            _Task('record', configuration.period(mission['control_rate'], 'control_rate'),
                  self.recorder.sample),
        ]
        for name, model in self.sensor_models.items():
            if name != 'imu':           # polled by the nodes at their steps (take_imu)
                tasks.append(_Task(name, model.period, getattr(self, 'sample_' + name)))
        return tasks

    # --- calls between the nodes (a dead node hears nothing) ---------------------------------
    def mission_call(self, method, *args):
        """Call the mission node unless it is dead."""
        if self.mission_node is not None:
            getattr(self.mission_node, method)(*args)

    def safety_call(self, method, *args):
        """Call the safety node unless it is dead."""
        if self.safety_node is not None:
            getattr(self.safety_node, method)(*args)

    def node_sensors(self):
        """Return the Sensors of the live nodes."""
        found = []
        if self.mission_node is not None:
            found.append(self.mission_node.machine.sensors)
        if self.safety_node is not None:
            found.append(self.safety_node.sensors)
        return found

    # --- events ------------------------------------------------------------------------------
    def on_event(self, now, event):
        """Record a machine transition; the strikes keyed on a phase watch these."""
        if event.kind == 'safety_trigger':
            self.triggers.append((now, event.cause, event.message))
            return
        reason = event.message.split(': ', 1)[1] if ': ' in event.message else event.message
        self.events.append((now, phase_name(event.from_phase), phase_name(event.to_phase),
                            reason))
        self.entered.add(event.to_phase)
        self.recorder.on_phase(now, event.to_phase)
        if event.to_phase == Phase.ABORT and self.abort_time is None:
            self.abort_time = now

    def on_latch(self, now):
        """Take the supervisor's latch: the emergency ascent begins, if nothing began it."""
        if self.abort_time is None:
            self.abort_time = now

    def on_trigger(self, trigger):
        """Record a supervisor trigger (a cause that started to hold)."""
        self.triggers.append((trigger.time, trigger.cause, trigger.reason))

    def schedule(self, time, action, *args):
        """Run ``action(*args)`` at ``time`` s (a delivery or a fault's end)."""
        self._order += 1
        heapq.heappush(self.pending, (time, self._order, action, args))

    # --- sensors -------------------------------------------------------------------------------
    def _normal(self):
        """One N(0, 1) draw of the run's generator (drawn in blocks: a call costs little)."""
        if self._drawn >= NOISE_BLOCK:
            self._noise, self._drawn = self.rng.standard_normal(NOISE_BLOCK).tolist(), 0
        self._drawn += 1
        return self._noise[self._drawn - 1]

    def _deliver(self, name, method, *args, reading=None):
        """Have the nodes hear a reading after its latency; keep it (``reading``, else args)."""
        if self.readings is not None:
            self.readings.append((self.now, name, args if reading is None else reading))
        latency = self.sensor_models[name].latency
        self.schedule(self.now + latency, self._hear, name, method, args)

    def _hear(self, name, method, args):
        now = self.now
        for sensors in self.node_sensors():
            getattr(sensors, method)(now, *args)
        if name == 'depth':
            self.safety_call('check', now)

    def sample_depth(self, now):
        """Poll the Keller (the depth driver's rate)."""
        if 'depth' in self.devices.silent:
            return
        depth, pressure = self.depth_reading(self.plant.hydrostatic_pressure(self.depth),
                                             self._normal())
        self._deliver('depth', 'on_depth', depth, now, reading=(depth, pressure))

    def take_imu(self, sensors, now):
        """
        Give a node the VN-100 messages since its last step (both nodes poll the IMU).

        Its 50 Hz serve only freshness and the frozen check, so a node's take is one
        reading: noisy attitude and rate, or, frozen, the last reading repeated exactly.
        """
        if 'imu' in self.devices.silent:
            return
        if 'freeze' not in self.devices.active or self.frozen_imu is None:
            attitude, gyro = self.sensor_models['imu'].noise
            state = self.plant.state_vector
            self.frozen_imu = (state[2] + attitude * self._normal(),
                               state[5] + gyro * self._normal())
        if self.readings is not None and now != self._imu_recorded:
            self.readings.append((now, 'imu', self.frozen_imu))
            self._imu_recorded = now
        sensors.on_imu(now, self.frozen_imu)

    def sample_hull(self, now):
        """Sample the hull board: internal pressure and the leak contact."""
        if 'hull' in self.devices.silent:
            return
        model = self.sensor_models['hull']
        pressure = quantised(HULL_AIR.internal_pressure + model.noise[0] * self._normal(),
                             model.quantum)
        self._deliver('hull', 'on_hull', pressure, 'leak' in self.devices.active)

    def sample_wing(self, now):
        """Poll the servo: present position (noise, ticks), goal, error and torque."""
        if 'wing' in self.devices.silent:
            return
        servo, offset = self.devices.servo, self.devices.wing_driver['angle_offset']
        noise = self.sensor_models['wing'].noise[0]
        present = quantised(servo.angle + offset + noise * self._normal(), TICK) - offset
        goal = quantised(servo.goal + offset, TICK) - offset
        self._deliver('wing', 'on_wing', present, goal, self.devices.hardware_error,
                      servo.torque_enabled, self.devices.wing_limits)

    def sample_ballast(self, now):
        """Sample the pump controller: volume (noise, 0.1 mL), target, fault, limit flag."""
        if 'ballast' in self.devices.silent:
            return
        pump, model = self.devices.pump, self.sensor_models['ballast']
        volume = quantised(pump.volume + model.noise[0] * self._normal(), model.quantum)
        target = quantised(pump.target, model.quantum)
        at_limit = pump.volume <= pump.min_volume or pump.volume >= pump.max_volume
        self._deliver('ballast', 'on_ballast', volume, target, self.devices.ballast_fault,
                      at_limit, self.devices.ballast_limits)

    def check_dead_men(self, now):
        """Check the actuator drivers' dead-man timers."""
        for name, dead_man in self.devices.dead_men.items():
            if name in self.devices.silent:
                continue
            action = dead_man.check(now)
            if action in (TRIP, RESEND):
                if action == TRIP:
                    self.triggers.append((now, 'deadman', f'{name} driver: no command for '
                                          f'{dead_man.timeout:g} s, safe state'))
                    if self.abort_time is None:
                        self.abort_time = now
                self.devices.safe_state(name, now)

    # --- faults ----------------------------------------------------------------------------------
    def watch_faults(self, now):
        """Strike the faults whose conditions all hold now."""
        depth = self.depth
        mission_time = now - self.start_time
        for entry in self.faults:
            fault, armed = entry
            if armed is not None:
                continue
            if fault.at_phase is not None and PHASE_NAMES[fault.at_phase] not in self.entered:
                continue
            if fault.at_time is not None and mission_time < fault.at_time - EPSILON:
                continue
            if fault.at_depth is not None and depth < fault.at_depth:
                continue
            entry[1] = now + fault.delay
            self.unstruck -= 1
            self.schedule(now + fault.delay, self.strike, fault)

    def strike(self, fault):
        """Begin a fault (and schedule its end)."""
        now, devices = self.now, self.devices
        self.triggers.append((now, 'fault', f'{fault.kind} on {fault.target}'))
        if fault.target in NODES and fault.kind == 'silence':
            if fault.target == 'mission':
                self.mission_node = None
            else:
                self.safety_node = None
        elif fault.kind in ('silence', 'unplug'):
            devices.silent.add(fault.target)
        elif fault.kind == 'flood':
            self.flood = (fault.value or DEFAULT_FLOOD) / self.reference_density
        else:
            devices.active[fault.kind] = fault.value
            if fault.kind == 'overload':
                devices.hardware_error |= dynamixel.HW_ERROR_OVERLOAD
                devices.servo.set_torque(False)
            elif fault.kind == 'stall':
                devices.pump.jammed = True
        if fault.duration is not None:
            self.schedule(now + fault.duration, self.end_fault, fault)

    def end_fault(self, fault):
        """End a fault with a duration (a silenced node is respawned)."""
        now, devices = self.now, self.devices
        if fault.target in NODES and fault.kind == 'silence':
            if fault.target == 'mission':
                self.mission_node = MissionNode(self)
                self.mission_node.publish_state(now)
                self.safety_call('publish_status', now)
            else:
                self.safety_node = SafetyNode(self, self.mission)
        elif fault.kind == 'unplug':
            reconnect = self.drivers[fault.target + '_driver']['reconnect_period']
            self.schedule(now + reconnect, devices.silent.discard, fault.target)
        elif fault.kind == 'silence':
            devices.silent.discard(fault.target)
        elif fault.kind == 'flood':
            self.flood = 0.0
        else:
            devices.active.pop(fault.kind, None)
            if fault.kind == 'stall':
                devices.pump.jammed = False

    # --- the loop --------------------------------------------------------------------------------
    def advance(self, until):
        """Step the plant in whole steps up to ``until`` s, flying the servo and pump."""
        plant, dt = self.plant, self.dt
        count = math.ceil((until - plant.time) / dt - EPSILON)
        if count <= 0:
            return
        actuators, depth = self.actuators, self.depth
        wing_angles, volumes = actuators.steps(dt, count)
        if self.flood:
            volumes += self.flood
        plant.step_through(dt, wing_angles, volumes)
        self.now = plant.time
        self.depth = plant.port_depth
        self.devices.watch_pump(self.now)
        totals = actuators.totals
        pumped_out = totals[PUMPED_OUT]
        # the sea's pressure at the port, where the steps began (it multiplies the volume)
        gauge = kernel.gauge_pressure(depth, self.profile, self.gravity) if pumped_out else 0.0
        self.power.add(totals[PUMP_RUNNING], pumped_out, gauge, totals[SERVO_MOVING],
                       self.devices.servo.torque_enabled, count * dt,
                       PHASE_LABELS[self.recorder.phase])

    def finished(self):
        """Return the outcome once the run is over, else None."""
        machine = self.mission_node.machine if self.mission_node else None
        if machine is not None and machine.phase == Phase.COMPLETE:
            return 'complete'
        aborting = self.abort_time is not None or (
            self.safety_node is not None and self.safety_node.supervisor.latched is not None)
        surfaced = self.depth < self.mission.limits.surface_depth
        if aborting and surfaced:
            if self.surface_time is None:
                self.surface_time = self.now
            # A latch at the surface: the live mission node still takes it at its next step
            # and publishes its abort, as in the graph.
            if machine is None or not machine.safety_latched or machine.phase == Phase.ABORT:
                return 'aborted'
        return None

    def fly(self):
        """Fly to the end; returns the RunResult."""
        self.start_time = 0.0
        tasks = self.tasks
        self.mission_node.start(self.mission, self.plan, 0.0)
        for task in tasks:
            if task.name == 'control':
                task.due = task.period          # the start request stepped it once
        outcome = None
        while outcome is None and self.now < self.time_limit:
            due = min(task.due for task in tasks)
            if self.pending and self.pending[0][0] < due:
                due = self.pending[0][0]
            # Events fire on the first plant step at or after their time, as timers on /clock.
            self.advance(due)
            now = self.now
            while self.pending and self.pending[0][0] <= now + EPSILON:
                _, _, action, args = heapq.heappop(self.pending)
                action(*args)
            for task in tasks:
                if task.due <= now + EPSILON:
                    task.action(now)
                    task.due += task.period
            if self.unstruck:
                self.watch_faults(now)
            outcome = self.finished()
        return self.result(outcome or 'lost')

    def result(self, outcome):
        """Return the RunResult of a finished run."""
        machine = self.mission_node.machine if self.mission_node else None
        cause = None
        if outcome != 'complete':
            if machine is not None and machine.abort_cause:
                cause = machine.abort_cause
            elif self.safety_node is not None and self.safety_node.supervisor.latched:
                cause = self.safety_node.supervisor.latched.cause
            elif any(t[1] == 'deadman' for t in self.triggers):
                cause = 'deadman'
        measures = self.recorder.measures()
        cycles = measures['yos'] + sum(1 for _, _, target, _ in self.events
                                       if target == 'surface')
        measures.update(self.power.measures(cycles, PHASE_NAMES))
        measures = {key: value if isinstance(value, str) or value is None else float(value)
                    for key, value in measures.items()}
        return RunResult(outcome, cause, list(self.events), measures,
                         self.recorder.trajectory() if self.spec.keep_trajectory else None,
                         list(self.triggers), self.readings)


def steady_angle(rows):
    """
    Glide angle of one leg, degrees, as the demo's summary measures it (buoy_log.summary).

    Through the water, over the leg's steady part (actuators arrived, little vertical
    acceleration); NaN without one. ``rows``: (time, state, wing arrived, pump arrived).
    """
    if len(rows) < 3:
        return math.nan
    times = np.array([row[0] for row in rows])
    forward, heave = through_water(np.array([row[1] for row in rows]))
    steady = steady_samples(times, heave, np.array([row[2] for row in rows]),
                            np.array([row[3] for row in rows]))
    return leg_angle(times, forward, heave, steady)[0]


class Recorder:
    """Samples the truth at the control rate; the measures and the trajectory come from it."""

    def __init__(self, run):
        self.run = run
        self.phase = Phase.IDLE
        self.columns = {name: [] for name in ('time', 'x', 'depth', 'pitch', 'wing', 'ballast',
                                              'phase', 'power', 'z', 'u', 'w', 'q')}
        self.legs = []                # [(phase, [(time, state, wing arrived, pump arrived)])]
        self.park = []                # |depth - target| in PARK after reaching the dead band
        self._settled = False

    def on_phase(self, now, phase):
        """Take a new phase: start its leg (glides) or its settling (park)."""
        self.phase = phase
        if phase in (Phase.GLIDE_DIVE, Phase.GLIDE_CLIMB):
            self.legs.append((phase, []))
        self._settled = False

    def sample(self, now):
        """Take one sample of the truth."""
        run = self.run
        state = run.plant.state_vector
        depth = run.depth
        c = self.columns
        c['time'].append(now)
        c['x'].append(state[0])
        c['depth'].append(depth)
        c['pitch'].append(state[2])
        c['wing'].append(run.plant.wing_angle)
        c['ballast'].append(run.plant.ballast_volume)
        c['phase'].append(int(self.phase))
        c['power'].append(run.power.last_power)
        c['z'].append(state[1])
        c['u'].append(state[3])
        c['w'].append(state[4])
        c['q'].append(state[5])
        if self.phase in (Phase.GLIDE_DIVE, Phase.GLIDE_CLIMB) and self.legs:
            servo, pump = run.devices.servo, run.devices.pump
            self.legs[-1][1].append((now, tuple(state),
                                     abs(servo.angle - servo.goal) <= WING_AT_TARGET,
                                     abs(pump.volume - pump.target) <= PUMP_AT_TARGET))
        if self.phase == Phase.PARK and run.mission_node is not None:
            machine = run.mission_node.machine
            error = depth - machine.target_depth()
            band = machine.segment.values.park_dead_band if machine.segment else 0.0
            self._settled = self._settled or abs(error) <= band
            if self._settled:
                self.park.append(error)

    def measures(self):
        """Return what the run measured: floats, NaN where a measure does not apply."""
        run, c = self.run, self.columns
        nan = math.nan
        dive = [steady_angle(rows) for phase, rows in self.legs if phase == Phase.GLIDE_DIVE]
        climb = [steady_angle(rows) for phase, rows in self.legs if phase == Phase.GLIDE_CLIMB]
        angles = [a for a in dive + climb if math.isfinite(a)]
        park = np.abs(np.array(self.park)) if self.park else None
        yos = sum(1 for _, source, target, _ in run.events
                  if source == 'glide_climb' and target != 'abort')
        first = next((cause for _, cause, _ in run.triggers if cause != 'fault'), None)
        return {
            'duration': run.now,
            'time_to_surface_after_abort': (run.surface_time - run.abort_time
                                            if run.surface_time is not None
                                            and run.abort_time is not None else nan),
            'park_rms': float(np.sqrt(np.mean(park ** 2))) if park is not None else nan,
            'park_max': float(park.max()) if park is not None else nan,
            'yos': float(yos),
            'distance': c['x'][-1] - c['x'][0] if c['x'] else 0.0,
            'glide_angle': float(np.mean(angles)) if angles else nan,
            'glide_angle_dive': _mean_finite(dive),
            'glide_angle_climb': _mean_finite(climb),
            'max_depth': max(c['depth']) if c['depth'] else 0.0,
            'first_failing_check': first,
        }

    def trajectory(self):
        """Return the samples as numpy arrays."""
        return {name: np.array(values) for name, values in self.columns.items()}


def _mean_finite(values):
    finite = [v for v in values if math.isfinite(v)]
    return float(np.mean(finite)) if finite else math.nan


def fly(spec):
    """Fly one RunSpec; returns its RunResult (RunSpecError for a spec it cannot fly)."""
    return Run(spec).fly()
