"""
mission: the mission state machine as a node (``ros2 run buoy_control mission``).

Services ``mission/start`` (a file path or inline YAML), ``mission/abort``, ``mission/reset``.
Each control step feeds the drivers' readings to :class:`~buoy_control.machine.MissionMachine`
and publishes its commands on ``mission/wing_command`` and ``mission/ballast_command``,
which the safety node forwards to the drivers unless it has latched an abort. Publishes
``mission/state`` at ``state_rate`` and on every transition (the supervisor's heartbeat),
``mission/events`` on every transition, and the accepted mission text on ``mission/plan``
(transient local) so the supervisor takes its limits from the same file.
"""
import math
import os

from ament_index_python.packages import get_package_share_directory
from buoy_msgs.msg import BallastCommand, MissionEvent, MissionState, SafetyStatus, WingCommand
from buoy_msgs.srv import AbortMission, StartMission
from buoy_runtime import diagnostics
from buoy_runtime import node as runtime
from buoy_runtime.entities import LeanEntities
from buoy_runtime.parameters import declare, floating, require, text
from rcl_interfaces.msg import SetParametersResult
from rclpy.node import Node
from std_msgs.msg import String
from std_srvs.srv import Trigger

from . import ros_io
from .machine import COMMAND_REFRESH, MissionMachine
from .mission import load_mission, MissionError, Problem
from .phases import Phase, phase_name
from .plan import make_plan, Physics

PARAMETERS = (
    floating('control_rate', 10.0, 'State machine steps per second, Hz', 1.0, 100.0),
    floating('state_rate', 2.0, 'mission/state rate (the supervisor heartbeat), Hz', 1.0, 50.0),
    text('mission_dir', '', 'Directory of relative mission_file paths; empty: the '
         "package's share/buoy_control/missions", read_only=True),
    text('plant_params', '', 'YAML overrides of the dynamics parameters the plan uses; '
         'empty: buoy_model defaults', read_only=True),
)
RATES = ('control_rate', 'state_rate')     # applied live: each paces one timer


class MissionNode(LeanEntities, Node):
    """The thin ROS side of the mission machine (see the module docstring)."""

    def __init__(self):
        super().__init__('mission')
        self.values = values = declare(self, PARAMETERS)
        require(not self.rates_problem(values), 'state_rate', self.rates_problem(values))
        self.mission_dir = values['mission_dir'] or os.path.join(
            get_package_share_directory('buoy_control'), 'missions')
        dynamics = None
        if values['plant_params']:
            from buoy_model import Dynamics, load_parameters
            dynamics = Dynamics(load_parameters(values['plant_params']))
        self.physics = Physics(dynamics)
        # The model's first solve compiles it (seconds on a loaded machine): do it now, not in
        # the first start request, which would hold the node's clock (and the self-test) back.
        self.physics.velocity(math.pi / 2, 0.1)
        self.machine = MissionMachine()
        self.last_command = None
        self.last_command_time = None
        self.sensor_inputs = ros_io.SensorInputs(self, self.machine.sensors)
        self.create_subscription(SafetyStatus, 'safety/status', self.on_safety, 10)
        self.state_publisher = self.create_publisher(MissionState, 'mission/state', 10)
        self.event_publisher = self.create_publisher(MissionEvent, 'mission/events',
                                                     ros_io.EVENTS_QOS)
        self.plan_publisher = self.create_publisher(String, 'mission/plan', ros_io.PLAN_QOS)
        self.wing_publisher = self.create_publisher(WingCommand, 'mission/wing_command', 10)
        self.ballast_publisher = self.create_publisher(
            BallastCommand, 'mission/ballast_command', 10)
        self.create_service(StartMission, 'mission/start', self.on_start)
        self.create_service(AbortMission, 'mission/abort', self.on_abort)
        self.create_service(Trigger, 'mission/reset', self.on_reset)
        self.paced_timers = {}
        for name in RATES:
            self.start_timer(name)
        self.add_on_set_parameters_callback(self.on_set_parameters)
        self.diagnostics = diagnostics.DiagnosticsPublisher(self, self.report)
        self.get_logger().info(f'ready: missions from {self.mission_dir}')

    # --- parameters ------------------------------------------------------------------
    @staticmethod
    def rates_problem(values):
        """Why the rates do not go together ('' if they do)."""
        if values['state_rate'] > values['control_rate']:
            return f"must not exceed control_rate ({values['control_rate']:g} Hz)"
        return ''

    def start_timer(self, name):
        """(Re)start the timer that the rate parameter ``name`` paces."""
        if name in self.paced_timers:
            self.destroy_timer(self.paced_timers[name])
        callback = self.step if name == 'control_rate' else self.publish_state
        self.paced_timers[name] = self.create_timer(1.0 / self.values[name], callback)

    def on_set_parameters(self, parameters):
        """Apply the rates live; refuse a state_rate above control_rate with the reason."""
        values = dict(self.values)
        values.update({p.name: p.value for p in parameters if p.name in RATES})
        problem = self.rates_problem(values)
        if problem:
            return SetParametersResult(successful=False, reason=f'state_rate {problem}')
        for name in RATES:
            if values[name] != self.values[name]:
                self.values[name] = values[name]
                self.start_timer(name)
        return SetParametersResult(successful=True)

    # --- services ------------------------------------------------------------------
    def read_request(self, request):
        """(text, source) of a StartMission request, or raise MissionError."""
        if bool(request.mission_file) == bool(request.mission_yaml):
            raise MissionError('request', [Problem(1, '', 'give exactly one of mission_file and '
                                                   'mission_yaml')])
        if request.mission_yaml:
            return request.mission_yaml, 'inline'
        path = request.mission_file
        if not os.path.isabs(path):
            path = os.path.join(self.mission_dir, path)
        try:
            with open(path, encoding='utf-8') as stream:
                return stream.read(), path
        except OSError as error:
            raise MissionError(path, [Problem(1, '', f'cannot read: {error.strerror}')]) from error

    def on_start(self, request, response):
        """Serve ``start``: load and plan the mission, start it; refuse with the reason."""
        try:
            text, source = self.read_request(request)
            mission = load_mission(text, source, self.physics)
        except MissionError as error:
            response.success, response.message = False, str(error)
            self.get_logger().error(f'mission refused:\n{error}')
            return response
        plan = make_plan(mission, self.physics)
        refusal = self.machine.start(mission, plan)
        if refusal:
            response.success, response.message = False, refusal
            return response
        self.plan_publisher.publish(String(data=text))
        self.step()     # the transition happens before the reply
        response.success, response.mission_name = True, mission.name
        response.message = (f'mission {mission.name!r}: {len(mission.segments)} segments, '
                            f'{len(plan.steps)} phases, expected {plan.duration:.0f} s')
        self.get_logger().info(response.message)
        return response

    def on_abort(self, request, response):
        """Serve ``abort``: abort the mission (emergency ascent); refuse with the reason."""
        refusal = self.machine.abort(request.reason or 'operator abort', 'commanded')
        if not refusal:
            self.step()
        response.success = not refusal
        response.message = refusal or 'aborting: emergency ascent'
        return response

    def on_reset(self, request, response):
        """Serve ``reset``: back to idle after an abort; refuse with the reason."""
        if self.machine.phase == Phase.IDLE:
            response.success, response.message = True, 'already idle'
            return response
        refusal = self.machine.reset()
        if not refusal:
            self.step()
        response.success = not refusal
        response.message = refusal or 'reset: idle'
        return response

    def on_safety(self, status):
        """Take the safety supervisor's latch: a latch aborts (or restores an abort)."""
        self.machine.safety_latch(status.latched, status.reason, status.cause)

    # --- the step ------------------------------------------------------------------
    def step(self):
        """Step the machine now: publish its events, and the commands when new or due."""
        self.sensor_inputs.take_polled()
        now = ros_io.seconds(self)
        command, events = self.machine.step(now)
        for event in events:
            self.event_publisher.publish(ros_io.event_message(
                self, event.kind, event.severity, event.from_phase, event.to_phase,
                event.message, event.cause))
            if event.severity == 'error':
                self.get_logger().error(event.message)
            else:
                self.get_logger().info(event.message)
        if events:
            self.publish_state()
        if command is not None and (command != self.last_command or (
                now - self.last_command_time >= COMMAND_REFRESH)):
            wing, ballast = ros_io.command_messages(self, command,
                                                    self.machine.mission.vehicle.wing_rate)
            self.wing_publisher.publish(wing)
            self.ballast_publisher.publish(ballast)
            self.last_command, self.last_command_time = command, now

    def publish_state(self):
        """Publish mission/state (SI units: m, rad, m^3, s)."""
        status = self.machine.status(ros_io.seconds(self))
        message = MissionState(
            mode=int(status.mode), phase=int(status.phase), mission_name=status.mission_name,
            segment_index=status.segment_index, segment_count=status.segment_count,
            cycle=status.cycle, depth=float(status.depth),
            target_depth=float(status.target_depth),
            wing_angle_target=float(status.wing_angle_target),
            ballast_target=float(status.ballast_target),
            phase_elapsed=float(status.phase_elapsed),
            mission_elapsed=float(status.mission_elapsed), abort_reason=status.abort_reason,
            abort_cause=status.abort_cause, phase_timeout=float(status.phase_timeout))
        message.header.stamp = self.get_clock().now().to_msg()
        self.state_publisher.publish(message)

    def report(self):
        """Return the mission DiagnosticStatus: ERROR while aborted, else OK."""
        status = self.machine.status(ros_io.seconds(self))
        level = diagnostics.ERROR if status.abort_reason else diagnostics.OK
        reason = f': {status.abort_reason}' if status.abort_reason else ''
        message = phase_name(status.phase) + reason
        return [diagnostics.status('mission', level, message, values=(
            ('mission', status.mission_name), ('segment', status.segment_index),
            ('cycle', status.cycle), ('phase_elapsed', f'{status.phase_elapsed:.1f}')))]


def main(args=None):
    """Run the mission executable."""
    runtime.main(MissionNode, 'mission', args)
