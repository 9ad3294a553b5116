"""
Simulated trials where the truth is known: a mission flown in-process, written as a bag.

The buoy_model Plant (the emulated pump's 10 mL/s and +-500 mL) is flown by buoy_control's
MissionMachine at the mission node's 10 Hz; the sensors are sampled at their drivers' rates
with their drivers' noise (``drivers.yaml``: depth 10 Hz, 100 Pa; IMU 50 Hz, 0.01 rad and
0.001 rad/s; wing 20 Hz; ballast 5 Hz), and the bag is written by buoy_log's BagWriter with
the messages serialised to CDR from the installed definitions (mcap_ros2, no rclpy). The
plant's truth goes on ``plant/state`` at 10 Hz, as the sim graph records it.
"""
from dataclasses import dataclass, field
import math

from buoy_control.machine import MissionMachine
from buoy_control.phases import Phase
from buoy_control.sensors import Sensors
from buoy_log.interfaces import DefinitionStore
from buoy_log.metadata import TopicInfo
from buoy_log.qos import QosProfile
from buoy_log.writer import BagWriter, WriterOptions
from buoy_model import load_parameters, Plant
from mcap_ros2._dynamic import serialize_dynamic
import numpy as np

PLANT_DT = 0.01          # s
CONTROL_PERIOD = 0.1     # s, the mission node's control rate
PUMP_RATE = 10e-6        # m^3/s, the emulated pump
TANK = (-500e-6, 500e-6)  # m^3
PRESSURE_STDDEV = 100.0  # Pa
ORIENTATION_STDDEV = 0.01  # rad
RATE_STDDEV = 0.001      # rad/s
PERIODS = {'depth': 0.1, 'imu': 0.02, 'wing': 0.05, 'ballast': 0.2, 'mission': 0.5,
           'plant': 0.1}
TOPICS = {'depth': ('/depth', 'buoy_msgs/msg/Depth'),
          'imu': ('/imu/data', 'sensor_msgs/msg/Imu'),
          'wing': ('/wing/state', 'buoy_msgs/msg/WingState'),
          'ballast': ('/ballast/state', 'buoy_msgs/msg/BallastState'),
          'mission': ('/mission/state', 'buoy_msgs/msg/MissionState'),
          'plant': ('/plant/state', 'buoy_msgs/msg/PlantState')}
START_NS = 1_000_000_000


@dataclass
class Trial:
    """A flown mission: messages as (time s, kind, dict of fields) and the final phase."""

    messages: list = field(default_factory=list)
    final_phase: Phase = Phase.IDLE
    machine: MissionMachine = None


def trial_parameters(path=None, overrides=None):
    """Plant parameters (buoy_model files and overrides) with the emulated pump and tank."""
    return load_parameters(path, overrides=dict({
        'actuators.ballast_flow_rate': PUMP_RATE, 'actuators.ballast_min_volume': TANK[0],
        'actuators.ballast_max_volume': TANK[1]}, **(overrides or {})))


def fly(params, mission, plan, t_end, noise=True, seed=1, on_control=None):
    """
    Fly ``mission`` on a Plant of ``params`` (:func:`trial_parameters`); returns a Trial.

    At most ``t_end`` s of simulated time; the flight ends when the mission completes or
    aborts.

    ``on_control(now, plant, machine)`` is called at every control step (None: nothing).
    """
    rng = np.random.default_rng(seed)
    plant = Plant(params, wing_angle=math.pi / 2)
    rho_g = params.reference_density * params['environment.gravity']
    sensors = Sensors()
    machine = MissionMachine(sensors)
    machine.start(mission, plan)
    trial = Trial(machine=machine)
    due = dict.fromkeys(PERIODS, 0.0)
    next_control = 0.0
    now = 0.0

    def jitter(sigma):
        return float(rng.normal(0.0, sigma)) if noise else 0.0

    while now < t_end:
        truth = plant.sensors()
        if now >= due['depth'] - 1e-9:
            due['depth'] += PERIODS['depth']
            depth = max(0.0, truth.port_depth + jitter(PRESSURE_STDDEV) / rho_g)
            sensors.on_depth(now, depth)
            trial.messages.append((now, 'depth', {'depth': depth,
                                                  'pressure': truth.pressure}))
        if now >= due['imu'] - 1e-9:
            due['imu'] += PERIODS['imu']
            pitch = truth.pitch + jitter(ORIENTATION_STDDEV)
            sensors.on_imu(now)
            trial.messages.append((now, 'imu', {
                'orientation': {'x': 0.0, 'y': math.sin(pitch / 2), 'z': 0.0,
                                'w': math.cos(pitch / 2)},
                'angular_velocity': {'y': truth.pitch_rate + jitter(RATE_STDDEV)},
                'linear_acceleration': dict(zip('xyz', truth.specific_force_flu))}))
        if now >= due['wing'] - 1e-9:
            due['wing'] += PERIODS['wing']
            sensors.on_wing(now, plant.wing_angle, plant.wing_target, 0, True)
            trial.messages.append((now, 'wing', {'angle': plant.wing_angle,
                                                 'target': plant.wing_target,
                                                 'torque_enabled': True}))
        if now >= due['ballast'] - 1e-9:
            due['ballast'] += PERIODS['ballast']
            sensors.on_ballast(now, plant.ballast_volume, plant.ballast_target, 0, False)
            trial.messages.append((now, 'ballast', {'volume': plant.ballast_volume,
                                                    'target_volume': plant.ballast_target,
                                                    'min_volume': TANK[0],
                                                    'max_volume': TANK[1]}))
        if now >= due['plant'] - 1e-9:
            due['plant'] += PERIODS['plant']
            s = plant.state
            trial.messages.append((now, 'plant', {
                'x': s.x, 'z': s.z, 'theta': s.theta, 'u': s.u, 'w': s.w, 'q': s.q,
                'wing_angle': s.wing_angle, 'ballast_volume': s.ballast_volume,
                'net_buoyancy_mass': s.net_buoyancy_mass}))
        if now >= next_control - 1e-9:
            next_control += CONTROL_PERIOD
            sensors.on_hull(now, 100000.0, False)
            command, _ = machine.step(now)
            if on_control is not None:
                on_control(now, plant, machine)
            if command is not None:
                plant.command_wing(command.wing_angle)
                plant.command_ballast(command.ballast_volume)
            if machine.phase in (Phase.COMPLETE, Phase.ABORT):
                break
        if now >= due['mission'] - 1e-9:
            due['mission'] += PERIODS['mission']
            status = machine.status(now)
            trial.messages.append((now, 'mission', {
                'phase': int(status.phase), 'mode': int(status.mode),
                'mission_name': status.mission_name, 'depth': status.depth,
                'target_depth': status.target_depth}))
        plant.step(PLANT_DT)
        now = plant.time
    trial.final_phase = machine.phase
    status = machine.status(now)
    trial.messages.append((now, 'mission', {'phase': int(status.phase),
                                            'mode': int(status.mode),
                                            'mission_name': status.mission_name}))
    return trial


def write_bag(path, trial, until=None):
    """Write the trial's messages (up to ``until`` s; None: all) as a rosbag2 MCAP bag."""
    store = DefinitionStore()
    writer = BagWriter(path, WriterOptions(fsync=False))
    encoders = {}
    for kind, (topic, type_name) in TOPICS.items():
        definition = store.definition(type_name)
        writer.add_topic(TopicInfo(topic, type_name, [QosProfile()]), definition)
        encoders[kind] = serialize_dynamic(type_name, definition.text)[type_name]
    for now, kind, fields in trial.messages:
        if until is not None and now > until:
            break
        stamp = START_NS + int(round(now * 1e9))
        fields = dict(fields, header={'stamp': {'sec': stamp // 1_000_000_000,
                                                'nanosec': stamp % 1_000_000_000}})
        writer.write(TOPICS[kind][0], encoders[kind](fields), stamp)
    writer.close()
