"""
What the mission and safety nodes share: sensor subscriptions and message conversions.

Both nodes keep their own :class:`~buoy_control.sensors.Sensors` from the drivers' topics
(the supervisor must not depend on the mission node) and stamp readings with the time they
arrive on the node clock (simulation time under ``use_sim_time``).
"""
import struct

from buoy_msgs.msg import (BallastCommand, BallastState, Depth, HullStatus, MissionEvent,
                           WingCommand, WingState)
from buoy_runtime.entities import PolledSubscription
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import Imu

SENSOR_QUEUE = 10
IMU_QUEUE = 50          # IMU messages kept between two steps: a second at 50 Hz
PLAN_QOS = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                      durability=DurabilityPolicy.TRANSIENT_LOCAL)
# mission/events and safety/events: the last EVENTS_KEPT stay with their publisher, so that
# a subscriber that matches late (the recorder, when the node has just been respawned) still
# gets the events published before it matched. Volatile subscribers match too.
EVENTS_KEPT = 50
EVENTS_QOS = QoSProfile(depth=EVENTS_KEPT, reliability=ReliabilityPolicy.RELIABLE,
                        durability=DurabilityPolicy.TRANSIENT_LOCAL)
KINDS = {'mission_started': MissionEvent.KIND_MISSION_STARTED,
         'phase_changed': MissionEvent.KIND_PHASE_CHANGED,
         'mode_switched': MissionEvent.KIND_MODE_SWITCHED,
         'inflection': MissionEvent.KIND_INFLECTION,
         'segment_complete': MissionEvent.KIND_SEGMENT_COMPLETE,
         'mission_complete': MissionEvent.KIND_MISSION_COMPLETE,
         'abort': MissionEvent.KIND_ABORT, 'reset': MissionEvent.KIND_RESET,
         'safety_trigger': MissionEvent.KIND_SAFETY_TRIGGER}
SEVERITIES = {'info': MissionEvent.SEVERITY_INFO, 'warn': MissionEvent.SEVERITY_WARN,
              'error': MissionEvent.SEVERITY_ERROR}


def seconds(node):
    """Return the node clock's now, in seconds."""
    return node.get_clock().now().nanoseconds * 1e-9


class SensorInputs:
    """
    The drivers' topics feeding one node's :class:`~buoy_control.sensors.Sensors`.

    depth, hull/status, wing/state and ballast/state arrive through callbacks; ``on_urgent()``
    runs after each depth and hull reading, so the supervisor checks over-depth, a leak and
    the hull pressure at once rather than at its next periodic check. The IMU's 50 Hz serve only
    its freshness and the frozen check, so they are taken in the node's own step
    (:meth:`take_polled`): no executor wake-up per message. The vertical velocity is fitted
    on the depth readings' stamps (when the driver sampled), so that a reading delayed on a
    loaded machine does not bend it (and a replay sees the same).
    """

    def __init__(self, node, sensors, on_urgent=None):
        self.node = node
        self.sensors = sensors

        def timed(take):
            # A reading that arrives before simulation time has begun (a node just
            # respawned, its /clock not heard yet) is not taken: heard "at 0 s" it would
            # look as old as the simulation at the first check, and be stale.
            def callback(message):
                now = seconds(node)
                if now:
                    take(now, message)
            return callback

        def depth(now, message):
            stamp = message.header.stamp
            sensors.on_depth(now, message.depth, stamp.sec + stamp.nanosec * 1e-9)
            if on_urgent is not None:
                on_urgent()

        def hull(now, message):
            sensors.on_hull(now, message.internal_pressure, message.leak)
            if on_urgent is not None:
                on_urgent()

        def wing(now, message):
            sensors.on_wing(now, message.angle, message.target, message.hardware_error,
                            message.torque_enabled, (message.min_angle, message.max_angle))

        def ballast(now, message):
            sensors.on_ballast(now, message.volume, message.target_volume, message.fault,
                               message.at_limit, (message.min_volume, message.max_volume))

        self.imu = PolledSubscription(node, Imu, 'imu/data', IMU_QUEUE, raw=True)
        self.by_sensor = {
            'depth': node.create_subscription(Depth, 'depth', timed(depth), SENSOR_QUEUE),
            'imu': self.imu,
            'hull': node.create_subscription(HullStatus, 'hull/status', timed(hull),
                                             SENSOR_QUEUE),
            'wing': node.create_subscription(WingState, 'wing/state', timed(wing),
                                             SENSOR_QUEUE),
            'ballast': node.create_subscription(BallastState, 'ballast/state', timed(ballast),
                                                SENSOR_QUEUE)}

    def publisher_counts(self, names) -> dict:
        """Return {sensor: how many publishers its topic has} for the sensors ``names``."""
        return {name: self.by_sensor[name].get_publisher_count() for name in names}

    def take_polled(self) -> None:
        """Feed the IMU messages that arrived since the last step, heard now (once time runs)."""
        now = seconds(self.node)
        for data in self.imu.take():
            if now:
                self.sensors.on_imu(now, imu_reading(data))


def imu_reading(cdr: bytes) -> tuple:
    """
    Return (orientation x, y, z, w, angular velocity x, y, z) of a serialized sensor_msgs/Imu.

    Read in place from the CDR bytes (no message is built: the IMU's 50 Hz reach two nodes).
    After the 4-byte encapsulation header: the stamp (two 32-bit words), frame_id (a 32-bit
    length, then that many bytes with its NUL), padding to 8 bytes from the header's end,
    orientation (4 doubles), its covariance (9), then angular_velocity (3).
    """
    order = '<' if cdr[1] == 1 else '>'
    (length,) = struct.unpack_from(order + 'I', cdr, 12)
    body = 12 + length                       # bytes of the body before orientation
    orientation = 4 + body + (-body % 8)
    q = struct.unpack_from(order + '4d', cdr, orientation)
    w = struct.unpack_from(order + '3d', cdr, orientation + 13 * 8)
    return q + w


def command_messages(node, command, wing_rate):
    """(WingCommand, BallastCommand) of a machine Command at ``wing_rate`` rad/s, stamped now."""
    stamp = node.get_clock().now().to_msg()
    wing = WingCommand(angle=float(command.wing_angle), max_rate=float(wing_rate))
    ballast = BallastCommand(target_volume=float(command.ballast_volume))
    wing.header.stamp = ballast.header.stamp = stamp
    return wing, ballast


def event_message(node, kind, severity, from_phase, to_phase, message, cause=''):
    """Make a MissionEvent stamped now; ``kind``, ``severity`` by name (KINDS, SEVERITIES)."""
    event = MissionEvent(severity=SEVERITIES[severity], kind=KINDS[kind],
                         from_phase=int(from_phase), to_phase=int(to_phase),
                         message=message, cause=cause)
    event.header.stamp = node.get_clock().now().to_msg()
    return event
