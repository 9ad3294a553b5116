"""
One campaign run as a rosbag2 MCAP bag, as the ``sim`` graph records it (no rclpy).

The engine's trajectory (sampled at the mission's control rate) is resampled at each topic's
rate in the graph and written with :class:`buoy_log.writer.BagWriter`, serialized to CDR by
``rosbags`` from the installed definitions, so ``./buoy info``, ``plot``, ``summary`` and
Foxglove read it as a graph's bag. Log times are simulation time from 0. What the engine does
not sample (forces, the actuators' targets) is NaN. With the run's readings
(``RunSpec.keep_readings``) the measured topics (depth, IMU, wing, ballast) carry what the
sensors read, at their drivers' rates with their noise and quantisation, stamped when sampled.
"""
import math

from buoy_control.phases import Mode, Phase
from buoy_log.interfaces import DefinitionStore
from buoy_log.metadata import TopicInfo
from buoy_log.qos import QosProfile
from buoy_log.summary import WING_AT_TARGET
from buoy_log.writer import BagWriter
import numpy as np
from rosbags.typesys import get_types_from_msg, get_typestore, Stores

NS = 1_000_000_000
GRAVITY = 9.81
DENSITY = 1025.0
ATMOSPHERE = 101325.0
NAN = math.nan
# topic -> (type, rate Hz of the graph's publisher); docs/architecture.md.
TOPICS = {
    '/plant/state': ('buoy_msgs/msg/PlantState', 20.0),
    '/depth': ('buoy_msgs/msg/Depth', 10.0),
    '/imu/data': ('sensor_msgs/msg/Imu', 50.0),
    '/wing/state': ('buoy_msgs/msg/WingState', 20.0),
    '/ballast/state': ('buoy_msgs/msg/BallastState', 5.0),
    '/mission/state': ('buoy_msgs/msg/MissionState', 2.0),
    '/mission/events': ('buoy_msgs/msg/MissionEvent', None),
}
# the topics of what the vehicle measures: from the readings when the run kept them
MEASURED = frozenset({'/depth', '/imu/data', '/wing/state', '/ballast/state'})
GLIDER_PHASES = frozenset({Phase.GLIDE_DIVE, Phase.GLIDE_CLIMB, Phase.INFLECT})
PHASE_NUMBERS = {phase.name.lower(): int(phase) for phase in Phase}


class _Messages:
    """Builds and serializes messages of the bag's types from the installed definitions."""

    def __init__(self, definitions):
        self.store = get_typestore(Stores.EMPTY)
        for type_name in {type_name for type_name, _ in TOPICS.values()}:
            self.store.register(get_types_from_msg(definitions.definition(type_name).text,
                                                   type_name))

    def header(self, time, frame_id):
        sec, nanosec = divmod(int(round(time * NS)), NS)
        types = self.store.types
        return types['std_msgs/msg/Header'](
            stamp=types['builtin_interfaces/msg/Time'](sec=sec, nanosec=nanosec),
            frame_id=frame_id)

    def vector(self, x=0.0, y=0.0, z=0.0):
        return self.store.types['geometry_msgs/msg/Vector3'](x=x, y=y, z=z)

    def serialize(self, type_name, **fields):
        return self.store.serialize_cdr(self.store.types[type_name](**fields), type_name)


def _sample(trajectory, rate):
    """Sample times at ``rate`` over the trajectory, and each column interpolated there."""
    time = np.asarray(trajectory['time'], dtype=float)
    at = np.arange(time[0], time[-1] + 0.5 / rate, 1.0 / rate)
    values = {name: np.interp(at, time, np.asarray(trajectory[name], dtype=float))
              for name in ('x', 'z', 'depth', 'pitch', 'u', 'w', 'q', 'wing', 'ballast')}
    # the phase is held, never interpolated
    values['phase'] = np.asarray(trajectory['phase'])[
        np.clip(np.searchsorted(time, at, side='right') - 1, 0, len(time) - 1)]
    values['wing_rate'] = np.gradient(values['wing'], at) if len(at) > 1 else np.zeros(len(at))
    values['flow'] = np.gradient(values['ballast'], at) if len(at) > 1 else np.zeros(len(at))
    return at, values


def _mode(phase):
    if phase == Phase.IDLE:
        return Mode.NONE
    return Mode.GLIDER if phase in GLIDER_PHASES else Mode.ARGO


def _depth(build, time, depth, pressure=None):
    if pressure is None:
        pressure = ATMOSPHERE + DENSITY * GRAVITY * depth
    return build.serialize(TOPICS['/depth'][0], header=build.header(time, 'pressure_link'),
                           depth=depth, depth_variance=0.0, pressure=pressure)


def _imu(build, time, pitch, pitch_rate=0.0):
    types = build.store.types
    return build.serialize(
        TOPICS['/imu/data'][0], header=build.header(time, 'imu_link'),
        orientation=types['geometry_msgs/msg/Quaternion'](
            x=0.0, y=math.sin(pitch / 2), z=0.0, w=math.cos(pitch / 2)),
        orientation_covariance=np.zeros(9), angular_velocity=build.vector(y=pitch_rate),
        angular_velocity_covariance=np.zeros(9),
        linear_acceleration=build.vector(-GRAVITY * math.sin(pitch), 0.0,
                                         GRAVITY * math.cos(pitch)),
        linear_acceleration_covariance=np.zeros(9))


def _wing(build, time, angle, target=NAN, velocity=NAN, moving=False, torque_enabled=True,
          limits=(0.0, 0.0), hardware_error=0):
    return build.serialize(
        TOPICS['/wing/state'][0], header=build.header(time, 'wing_link'), angle=angle,
        target=target, velocity=velocity, moving=moving, torque_enabled=torque_enabled,
        min_angle=limits[0], max_angle=limits[1], hardware_error=hardware_error)


def _ballast(build, time, volume, target=NAN, flow_rate=NAN, at_limit=False,
             limits=(0.0, 0.0), fault=0):
    return build.serialize(
        TOPICS['/ballast/state'][0], header=build.header(time, 'ballast_link'), volume=volume,
        target_volume=target, flow_rate=flow_rate, at_limit=at_limit, min_volume=limits[0],
        max_volume=limits[1], fault=fault)


def _reading(build, time, device, values):
    """Return (topic, CDR bytes) of one engine reading, or None for the hull board's."""
    if device == 'depth':
        return '/depth', _depth(build, time, float(values[0]), float(values[1]))
    if device == 'imu':
        return '/imu/data', _imu(build, time, float(values[0]), float(values[1]))
    if device == 'wing':
        angle, goal, error, torque, limits = values
        return '/wing/state', _wing(build, time, float(angle), float(goal), NAN,
                                    abs(angle - goal) > WING_AT_TARGET, bool(torque),
                                    tuple(map(float, limits)), int(error))
    if device == 'ballast':
        volume, target, fault, at_limit, limits = values
        return '/ballast/state', _ballast(build, time, float(volume), float(target), NAN,
                                          bool(at_limit), tuple(map(float, limits)),
                                          int(fault))
    return None


def _messages(build, trajectory, events, mission_name, cause, readings):
    """Yield (time s, topic, CDR bytes) of every message of the bag."""
    for topic, (type_name, rate) in TOPICS.items():
        if rate is None or (readings is not None and topic in MEASURED):
            continue
        at, v = _sample(trajectory, rate)
        for i, time in enumerate(at):
            phase = Phase(int(v['phase'][i]))
            depth, pitch = float(v['depth'][i]), float(v['pitch'][i])
            if topic == '/plant/state':
                data = build.serialize(
                    type_name, header=build.header(time, 'odom'), x=float(v['x'][i]),
                    z=float(v['z'][i]), theta=pitch, u=float(v['u'][i]), w=float(v['w'][i]),
                    q=float(v['q'][i]), wing_angle=float(v['wing'][i]),
                    ballast_volume=float(v['ballast'][i]),
                    net_buoyancy_mass=DENSITY * float(v['ballast'][i]), angle_of_attack=NAN,
                    lift=NAN, drag=NAN, force_x=NAN, force_z=NAN, moment=NAN,
                    at_surface=depth <= 0.0, on_bottom=False)
            elif topic == '/depth':
                data = _depth(build, time, depth)
            elif topic == '/imu/data':
                data = _imu(build, time, pitch)
            elif topic == '/wing/state':
                rate = float(v['wing_rate'][i])
                data = _wing(build, time, float(v['wing'][i]), velocity=rate,
                             moving=abs(rate) > 1e-3)
            elif topic == '/ballast/state':
                data = _ballast(build, time, float(v['ballast'][i]),
                                flow_rate=float(v['flow'][i]))
            else:
                entered = max((t for t, *_ in events if t <= time), default=0.0)
                data = build.serialize(
                    type_name, header=build.header(time, ''), mode=int(_mode(phase)),
                    phase=int(phase), mission_name=mission_name, segment_index=0,
                    segment_count=0, cycle=0, depth=depth, target_depth=NAN,
                    wing_angle_target=NAN, ballast_target=NAN, phase_elapsed=time - entered,
                    mission_elapsed=time, abort_reason=cause if phase == Phase.ABORT else '',
                    abort_cause=cause if phase == Phase.ABORT else '', phase_timeout=0.0)
            yield time, topic, data
    for time, device, values in readings or ():
        message = _reading(build, time, device, values)
        if message is not None:
            yield (time,) + message
    type_name = TOPICS['/mission/events'][0]
    kinds = build.store.types[type_name]
    for time, source, target, reason in events:
        kind = kinds.KIND_ABORT if target == 'abort' else kinds.KIND_PHASE_CHANGED
        data = build.serialize(
            type_name, header=build.header(time, ''),
            severity=kinds.SEVERITY_ERROR if target == 'abort' else kinds.SEVERITY_INFO,
            kind=kind, from_phase=PHASE_NUMBERS.get(source, 0),
            to_phase=PHASE_NUMBERS.get(target, 0), message=reason or '',
            cause=cause if target == 'abort' else '')
        yield time, '/mission/events', data


def write_run_bag(path, trajectory, events, mission_name, cause='', definitions=None,
                  readings=None, until=None):
    """
    Write one run's bag directory at ``path`` (it must not exist); returns its metadata.

    ``readings``: the run's sensor readings (``RunResult.readings``); given, the measured
    topics carry them instead of the resampled truth. ``until``: no message after it (s).
    """
    definitions = definitions or DefinitionStore()
    build = _Messages(definitions)
    writer = BagWriter(path)
    try:
        for topic, (type_name, _) in TOPICS.items():
            writer.add_topic(TopicInfo(topic, type_name, [QosProfile()]),
                             definitions.definition(type_name))
        for time, topic, data in sorted(_messages(build, trajectory, events, mission_name,
                                                  cause or '', readings), key=lambda m: m[0]):
            if until is not None and time > until:
                break
            writer.write(topic, bytes(data), int(round(time * NS)))
    finally:
        metadata = writer.close()
    return metadata
