"""
What the mission and safety nodes share: sensor subscriptions and message conversions.

Both nodes keep their own :class:`~buoy_control.sensors.Sensors` from the drivers' topics
(the supervisor must not depend on the mission node) and stamp readings with the time they
arrive on the node clock (simulation time under ``use_sim_time``).
"""
from buoy_msgs.msg import (BallastCommand, BallastState, Depth, HullStatus, MissionEvent,
                           WingCommand, WingState)
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import Imu

SENSOR_QUEUE = 10
PLAN_QOS = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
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


def subscribe_sensors(node, sensors, on_depth=None):
    """
    Subscribe ``sensors`` to depth, imu/data, hull/status, wing/state and ballast/state.

    ``on_depth()`` runs after each depth reading (the supervisor checks at once). The
    vertical velocity is fitted on the depth readings' stamps (when the driver sampled), so
    that a reading delayed on a loaded machine does not bend it (and a replay sees the same).
    """
    def depth(message):
        stamp = message.header.stamp
        sensors.on_depth(seconds(node), message.depth, stamp.sec + stamp.nanosec * 1e-9)
        if on_depth is not None:
            on_depth()

    def imu(message):
        q, w = message.orientation, message.angular_velocity
        sensors.on_imu(seconds(node), (q.x, q.y, q.z, q.w, w.x, w.y, w.z))

    def hull(message):
        sensors.on_hull(seconds(node), message.internal_pressure, message.leak)

    def wing(message):
        sensors.on_wing(seconds(node), message.angle, message.target, message.hardware_error,
                        message.torque_enabled)

    def ballast(message):
        sensors.on_ballast(seconds(node), message.volume, message.target_volume, message.fault,
                           message.at_limit)

    return [node.create_subscription(Depth, 'depth', depth, SENSOR_QUEUE),
            node.create_subscription(Imu, 'imu/data', imu, SENSOR_QUEUE),
            node.create_subscription(HullStatus, 'hull/status', hull, SENSOR_QUEUE),
            node.create_subscription(WingState, 'wing/state', wing, SENSOR_QUEUE),
            node.create_subscription(BallastState, 'ballast/state', ballast, SENSOR_QUEUE)]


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
