"""
safety: the independent safety supervisor and actuator mux (``ros2 run buoy_control safety``).

It owns the drivers' command topics ``wing/command`` and ``ballast/command``: it forwards
the mission node's ``mission/wing_command`` and ``mission/ballast_command`` while nothing is
latched, and once an abort latches it drops them and sends the emergency ascent instead.
While armed it sends its current command (the last forwarded, or the emergency) at least
every ``command_period`` even when nothing changes: the drivers' dead-man listens for it.
It watches the sensors itself and the mission node through its heartbeat
(``mission/state``), so the abort happens even when the mission node is wedged or killed,
and it checks that the actuators follow the emergency command (``emergency_not_followed``).
Limits: the running mission's (``mission/plan``), else the parameters. Services
``safety/abort`` (AbortMission) and ``safety/reset`` (std_srvs/Trigger).
"""
import math
import time

from buoy_msgs.msg import (BallastCommand, MissionEvent, MissionState, SafetyStatus,
                           WingCommand)
from buoy_msgs.srv import AbortMission
from buoy_runtime import diagnostics, node as runtime
from buoy_runtime.entities import LeanEntities
from buoy_runtime.parameters import declare, floating
from rcl_interfaces.msg import SetParametersResult
from rclpy.node import Node
from std_msgs.msg import String
from std_srvs.srv import Trigger

from . import ros_io
from .mission import load_mission, MissionError
from .phases import Phase
from .safety import (ARMING_PHASES, COMMANDED, EMERGENCY_NOT_FOLLOWED, Heartbeat,
                     MISSION_ABORT, SafetyLimits, SafetySupervisor)
from .sensors import FirstReadings, Sensors

PARAMETERS = (
    floating('check_rate', 20.0,
             'Cause checks per second (also on every depth and hull reading), Hz',
             1.0, 200.0),
    floating('status_rate', 2.0, 'safety/status rate (also on every change), Hz', 0.5, 50.0),
    floating('command_period', 0.5, 'While armed, the current commands are sent at least '
             "this often (the drivers' dead-man), s", 0.05, 2.0),
    floating('discovery_window', 5.0, 'Wall seconds from start-up in which a sensor whose '
             'topic has no publisher yet is not judged stale (DDS discovery of a supervisor '
             'respawned mid-mission), s', 0.0, 60.0, read_only=True),
    floating('water_depth', 10.0, 'Water depth until a mission gives its own, m', 0.5, 12000.0,
             read_only=True),
    floating('max_depth', 9.0, 'Over-depth limit until a mission gives its own, m',
             0.1, 12000.0, read_only=True),
    floating('heartbeat_timeout', 3.0, 'Mission silence before an abort, until a mission '
             'gives its own, s', 0.1, 600.0, read_only=True),
    floating('lightest_volume', -500e-6, 'Emergency ballast target, m^3 (light: negative)',
             -0.01, 0.0, read_only=True),
    floating('argo_wing_angle', math.pi / 2, 'Emergency wing angle, rad', 1.3, math.pi / 2,
             read_only=True),
)
# Parameters applied live: each is the period (or rate) of one timer.
TIMED = ('check_rate', 'status_rate', 'command_period')


def default_limits(values):
    """Build SafetyLimits from the parameters, the rest at the mission schema's defaults."""
    text = (f"name: safety-defaults\nwater_depth: {values['water_depth']!r}\n"
            f"vehicle: {{ballast_range: [{values['lightest_volume'] * 1e6!r}, 500.0], "
            f"argo_wing_angle: {math.degrees(values['argo_wing_angle'])!r}}}\n"
            f"limits: {{max_depth: {values['max_depth']!r}, mission_timeout: 1.0e+7, "
            f"heartbeat_timeout: {values['heartbeat_timeout']!r}}}\n"
            'segments: [ascent: {}]\n')
    return SafetyLimits.from_mission(load_mission(text, 'safety parameters'))


class SafetyNode(LeanEntities, Node):
    """The thin ROS side of the SafetySupervisor (see the module docstring)."""

    def __init__(self):
        super().__init__('safety')
        self.values = declare(self, PARAMETERS)
        try:
            limits = default_limits(self.values)
        except MissionError as error:
            raise ValueError(f'parameters inconsistent: {error}') from error
        self.sensors = Sensors()
        self.supervisor = SafetySupervisor(limits)
        self.first_heartbeat = True
        self.last_sent = float('-inf')
        self.forwarded = {}             # publisher -> the last command it forwarded
        self.unmet = []                 # what has not followed the emergency command
        self.sensor_inputs = ros_io.SensorInputs(self, self.sensors, self.check)
        self.first_readings = FirstReadings(self.sensors, self.values['discovery_window'],
                                            time.monotonic)
        self.wing_publisher = self.create_publisher(WingCommand, 'wing/command', 10)
        self.ballast_publisher = self.create_publisher(BallastCommand, 'ballast/command', 10)
        self.status_publisher = self.create_publisher(SafetyStatus, 'safety/status', 10)
        self.event_publisher = self.create_publisher(MissionEvent, 'safety/events',
                                                     ros_io.EVENTS_QOS)
        self.create_subscription(WingCommand, 'mission/wing_command', self.forward_wing, 10)
        self.create_subscription(BallastCommand, 'mission/ballast_command',
                                 self.forward_ballast, 10)
        self.create_subscription(MissionState, 'mission/state', self.on_heartbeat, 10)
        self.create_subscription(MissionEvent, 'mission/events', self.on_mission_event, 50)
        self.create_subscription(String, 'mission/plan', self.on_plan, ros_io.PLAN_QOS)
        self.create_service(AbortMission, 'safety/abort', self.on_abort)
        self.create_service(Trigger, 'safety/reset', self.on_reset)
        self.paced_timers = {}
        for name in TIMED:
            self.start_timer(name)
        self.add_on_set_parameters_callback(self.on_set_parameters)
        self.diagnostics = diagnostics.DiagnosticsPublisher(self, self.report)

    # --- parameters ------------------------------------------------------------------
    def start_timer(self, name):
        """(Re)start the timer that the parameter ``name`` paces."""
        if name in self.paced_timers:
            self.destroy_timer(self.paced_timers[name])
        value = self.values[name]
        period = value if name == 'command_period' else 1.0 / value
        callback = {'check_rate': self.check, 'status_rate': self.publish_status,
                    'command_period': self.refresh_commands}[name]
        self.paced_timers[name] = self.create_timer(period, callback)

    def on_set_parameters(self, parameters):
        """Apply the timers' parameters live (the descriptors checked range and read-only)."""
        for parameter in parameters:
            if parameter.name in TIMED:
                self.values[parameter.name] = parameter.value
                self.start_timer(parameter.name)
        return SetParametersResult(successful=True)

    # --- the mux -------------------------------------------------------------------
    def forward_wing(self, command):
        """Pass a mission wing command on unless the abort is latched."""
        if self.supervisor.latched is None:
            self.wing_publisher.publish(command)
            self.forwarded[self.wing_publisher] = command

    def forward_ballast(self, command):
        """Pass a mission ballast command on unless the abort is latched."""
        if self.supervisor.latched is None:
            self.ballast_publisher.publish(command)
            self.forwarded[self.ballast_publisher] = command

    def send_emergency(self, now):
        """Publish the emergency commands (wing and ballast to ascend, in the devices' range)."""
        command = self.supervisor.emergency_command(self.sensors)
        wing, ballast = ros_io.command_messages(self, command, self.supervisor.limits.wing_rate)
        self.wing_publisher.publish(wing)
        self.ballast_publisher.publish(ballast)
        self.last_sent = now

    def refresh_commands(self):
        """While armed, send the current commands again: the drivers' dead-man hears them."""
        if not self.supervisor.armed:
            return
        now = ros_io.seconds(self)
        if self.supervisor.latched is not None:
            self.send_emergency(now)
        else:
            stamp = self.get_clock().now().to_msg()
            for publisher, message in self.forwarded.items():
                message.header.stamp = stamp
                publisher.publish(message)

    # --- inputs ----------------------------------------------------------------------
    def on_heartbeat(self, state):
        """Take the mission's state as its heartbeat; restore a latch after a restart."""
        now = ros_io.seconds(self)
        if not now:
            return      # simulation time that has not begun: the next heartbeat will do
        phase = Phase(state.phase) if state.phase in Phase._value2member_map_ else Phase.IDLE
        self.supervisor.on_heartbeat(Heartbeat(now, phase, state.phase_elapsed,
                                               state.phase_timeout, state.mission_elapsed,
                                               state.mission_name))
        if self.first_heartbeat and phase == Phase.ABORT:
            # Started (or respawned) while the mission is aborted: restore the latch.
            self.latch(self.supervisor.trigger(MISSION_ABORT, state.abort_reason or 'aborted',
                                               now), now)
        self.first_heartbeat = False

    def on_mission_event(self, event):
        """Latch on the mission's own abort event."""
        if event.kind == MissionEvent.KIND_ABORT:
            now = ros_io.seconds(self)
            self.latch(self.supervisor.trigger(MISSION_ABORT, f'mission: {event.message}', now),
                       now)

    def on_plan(self, message):
        """Take the limits of a new mission plan (kept as they are if it is unreadable)."""
        try:
            mission = load_mission(message.data, 'mission/plan')
        except MissionError as error:
            self.get_logger().error(f'mission/plan unreadable, keeping the limits: {error}')
            return
        self.supervisor.set_limits(SafetyLimits.from_mission(mission))

    def on_abort(self, request, response):
        """Serve ``abort``: latch the emergency ascent (fails if already latched)."""
        now = ros_io.seconds(self)
        latched = self.supervisor.trigger(COMMANDED, request.reason or 'operator abort', now)
        self.latch(latched, now)
        response.success = latched is not None
        response.message = ('latched: emergency ascent' if latched else
                            f'already latched: {self.supervisor.latched.reason}')
        return response

    def on_reset(self, request, response):
        """Serve ``reset``: clear the latch when it is safe; refuse with the reason."""
        now = ros_io.seconds(self)
        before = self.supervisor.latched
        refusal = self.supervisor.reset(now, self.sensors)
        response.success = not refusal
        response.message = refusal or f'reset (was: {before.reason})'
        if not refusal:
            self.event_publisher.publish(ros_io.event_message(
                self, 'reset', 'info', Phase.ABORT, Phase.IDLE, response.message, before.cause))
            self.get_logger().info(response.message)
            self.publish_status()
        return response

    # --- checks ----------------------------------------------------------------------
    def check(self):
        """Run the checks now; latch on a trigger; escalate an emergency not followed."""
        self.sensor_inputs.take_polled()
        now = ros_io.seconds(self)
        if not now:
            return      # simulation time that has not begun
        waiting = self.first_readings.waiting()
        if waiting:
            self.first_readings.update(now, self.sensor_inputs.publisher_counts(waiting))
        latched, triggers = self.supervisor.step(now, self.sensors)
        for trigger in triggers:
            self.publish_event('safety_trigger', 'warn', trigger.reason, trigger.cause)
        self.latch(latched, now)
        unmet = self.supervisor.emergency_unmet(now, self.sensors)
        if unmet and not self.unmet:
            reason = 'emergency not followed: ' + '; '.join(unmet)
            self.publish_event('safety_trigger', 'error', reason, EMERGENCY_NOT_FOLLOWED)
            self.get_logger().error(reason)
        self.unmet = unmet

    def publish_event(self, kind, severity, reason, cause):
        """Publish a safety/events event from the mission's phase to ABORT."""
        beat = self.supervisor.heartbeat
        self.event_publisher.publish(ros_io.event_message(
            self, kind, severity, beat.phase if beat else Phase.IDLE, Phase.ABORT, reason,
            cause))

    def latch(self, trigger, now):
        """Act on a newly latched Trigger (None: nothing new)."""
        if trigger is None:
            return
        self.send_emergency(now)
        self.publish_event('abort', 'error', f'abort latched: {trigger.reason}', trigger.cause)
        self.get_logger().error(f'abort latched ({trigger.cause}): {trigger.reason}')
        self.publish_status()

    def publish_status(self):
        """Publish safety/status: armed, latched and the causes active now."""
        latched = self.supervisor.latched
        active = sorted({t.cause for t in self.supervisor.causes(ros_io.seconds(self),
                                                                 self.sensors)})
        message = SafetyStatus(armed=self.supervisor.armed, latched=latched is not None,
                               cause=latched.cause if latched else '',
                               reason=latched.reason if latched else '', active=active)
        message.header.stamp = self.get_clock().now().to_msg()
        self.status_publisher.publish(message)

    def report(self):
        """Return the safety DiagnosticStatus: ERROR while latched, else OK."""
        latched = self.supervisor.latched
        if latched is not None:
            level, text = diagnostics.ERROR, f'latched ({latched.cause}): {latched.reason}'
            if self.unmet:
                text += '; emergency not followed: ' + '; '.join(self.unmet)
        elif self.supervisor.heartbeat is not None and not self.supervisor.armed and (
                self.supervisor.heartbeat.phase in ARMING_PHASES):
            level, text = diagnostics.WARN, 'disarmed: a mission flies, its plan not yet heard'
        else:
            level, text = diagnostics.OK, 'armed' if self.supervisor.armed else 'disarmed'
        return [diagnostics.status('safety', level, text, values=(
            ('armed', self.supervisor.armed), ('latched', latched is not None),
            ('emergency_followed', not self.unmet)))]


def main(args=None):
    """Run the safety executable."""
    runtime.main(SafetyNode, 'safety', args)
