"""
plant: the dynamics plant on simulation time, driving the emulated devices; /clock.

A thin node around :class:`buoy_sim.plant_source.PlantLoop`: the plant steps at ``step_rate``
(simulation Hz), ``speed`` times faster than the wall clock, and publishes that time on
/clock; the emulated devices behind ptys in ``device_dir`` live on it. In simulation
(``hil`` false) each step flies the servo and pump emulators' actual wing angle and ballast
volume; in hardware in the loop (``hil`` true) it flies what the real wing and ballast
drivers report on ``wing/state`` and ``ballast/state``, and only the sensors are emulated.
Publishes the ground truth as ``plant/state`` (buoy_msgs/PlantState), ``plant/odometry``
(nav_msgs/Odometry) and, where tf2_msgs is installed, /tf (the static frames are the frames
node's, buoy_bringup); the loop's health
on /diagnostics; offers ``inject_fault`` (device ``plant``: the buoy's own faults, see
PlantSource) and ``reset`` (std_srvs/Trigger).
"""
import time

from builtin_interfaces.msg import Time
from buoy_model import Dynamics, load_parameters, Plant
from buoy_model.params import SCHEMA
from buoy_msgs.msg import BallastState, PlantState, WingState
from buoy_runtime import diagnostics, node
from buoy_runtime.parameters import declare, flag, floating, floating_list, text
from buoy_runtime.transforms import transform_message
from nav_msgs.msg import Odometry
from rclpy.clock import Clock, ClockType
from rosgraph_msgs.msg import Clock as ClockMessage
from std_srvs.srv import Trigger

from . import frames
from .device_rack import DEVICES
from .plant_source import (BenchActuators, check_speed, clock_every, MAX_SPEED, PLANT_DEVICE,
                           PlantLoop, PlantSource, SimClock)
from .rack_node import RackNode

try:
    from tf2_msgs.msg import TFMessage
except ImportError:          # the PyPI wheels have no tf2_msgs: no /tf (see the README)
    TFMessage = None

SENSORS = ('depth', 'imu', 'hull')       # what hardware in the loop still emulates
SLOW_FACTOR = 0.95           # below this share of the requested speed the status is WARN

# All read-only (the loop is built once); config/plant.yaml lists the same defaults.
NODE_PARAMETERS = (
    floating('speed', 1.0, 'Simulation seconds per wall second (1 = real time)',
             0.01, MAX_SPEED, read_only=True),
    floating('step_rate', 100.0, 'Plant steps per second of simulation time, Hz '
             '(dt = 1 / rate)', 1.0, 1000.0, read_only=True),
    floating('publish_rate', 20.0, 'Rate of plant/state, plant/odometry and /tf, Hz of '
             'simulation time (whole steps)', 0.1, 100.0, read_only=True),
    floating('clock_rate', 200.0, 'Most /clock messages per wall second (at least one a step)',
             1.0, 10000.0, read_only=True),
    floating('clock_period', 0.05, 'Longest simulation time between two /clock messages, s '
             '(whole steps; it wins over clock_rate): no sim-time timer of the graph is faster',
             0.001, 1.0, read_only=True),
    floating('max_lag', 0.1, 'Wall seconds the loop may fall behind before it gives steps up '
             '(counted)', 0.001, 10.0, read_only=True),
    flag('hil', False, 'Hardware in the loop: fly wing/state and ballast/state of the real '
         'actuators', read_only=True),
    floating('initial_depth', 0.175, 'Depth of the hull centre at start and on reset, m '
             '(0.175: the hull just submerged)', 0.0, 11000.0, read_only=True),
)
STATE_FIELDS = ('x', 'z', 'theta', 'u', 'w', 'q', 'wing_angle', 'ballast_volume',
                'net_buoyancy_mass', 'angle_of_attack', 'lift', 'drag', 'force_x', 'force_z',
                'moment')


def stamp_of(seconds: float) -> Time:
    """Return the builtin_interfaces/Time of a simulation time in seconds."""
    nanoseconds = round(seconds * 1e9)
    return Time(sec=nanoseconds // 1_000_000_000, nanosec=nanoseconds % 1_000_000_000)


def odometry_from_state(state, message=None) -> Odometry:
    """Return the REP 105 odometry of a PlantState: base_link (FLU) in odom (ENU)."""
    message = message or Odometry()
    body = frames.body_in_odom(state)
    message.header.frame_id, message.child_frame_id = body.parent, body.child
    pose = message.pose.pose
    pose.position.x, pose.position.y, pose.position.z = body.translation
    orientation = pose.orientation
    orientation.x, orientation.y, orientation.z, orientation.w = body.rotation
    twist = message.twist.twist
    twist.linear.x, twist.linear.y, twist.linear.z = state.u, 0.0, -state.w
    twist.angular.x, twist.angular.y, twist.angular.z = 0.0, state.q, 0.0
    return message


def state_message(state) -> PlantState:
    """Return the buoy_msgs/PlantState of a plant state (unstamped)."""
    message = PlantState()
    message.header.frame_id = frames.ODOM_FRAME
    for field in STATE_FIELDS:
        setattr(message, field, float(getattr(state, field)))
    message.at_surface = bool(state.at_surface)
    message.on_bottom = bool(state.on_bottom)
    return message


def model_parameter(section: str, key: str, spec, default):
    """Return the runtime spec of one model parameter (read-only: the model is built once)."""
    name = f'{section}.{key}'
    unit = f', {spec.unit}' if spec.unit else ''
    description = f'Plant model {name}{unit} (buoy_sim README)'
    if spec.kind == 'number':
        if spec.nullable:
            return floating(name, default, description + '; 0 = derived', 0.0, spec.high,
                            read_only=True)
        return floating(name, default, description, spec.low, spec.high, read_only=True)
    if spec.kind == 'profile':
        return floating_list(name, default, description + f': flat depth_m, {spec.unit}, '
                             '...; unset = none', read_only=True)
    if spec.kind == 'choice':
        description += f': one of {", ".join(spec.choices)}'
    return text(name, default, description, read_only=True)


class PlantNode(RackNode):
    """The plant on simulation time behind its emulated devices (see the module docstring)."""

    def __init__(self, **kwargs):
        super().__init__('plant', **kwargs)
        self.declare_rack_parameters()
        value = declare(self, NODE_PARAMETERS)
        params = self.declare_model_parameters()
        dynamics = Dynamics(params)
        self.speed = check_speed(value['speed'])
        self.hil = value['hil']
        if self.hil and self.speed != 1.0:
            raise ValueError('speed must be 1 with hil true (real actuators move in real '
                             f'time), got {self.speed:g}')
        radius, water_depth = dynamics.radius, params['environment.water_depth']
        initial_depth = value['initial_depth']
        if not 0.0 <= initial_depth <= water_depth - radius:
            raise ValueError(f'initial_depth {initial_depth:g} m must be within '
                             f'0..{water_depth - radius:g} m (water depth {water_depth:g} m '
                             'less the hull radius)')
        step_rate, publish_rate = value['step_rate'], value['publish_rate']
        if publish_rate > step_rate:
            raise ValueError(f'publish_rate {publish_rate:g} Hz exceeds step_rate '
                             f'{step_rate:g} Hz')
        self.initial_state = [0.0, initial_depth, 0.0, 0.0, 0.0, 0.0]
        self.publish_every = max(1, round(step_rate / publish_rate))
        self.clock_every = clock_every(self.speed, step_rate, value['clock_rate'],
                                       value['clock_period'])

        self.clock_publisher = self.create_publisher(ClockMessage, '/clock', 10)
        self.state_publisher = self.create_publisher(PlantState, 'plant/state', 10)
        self.odometry_publisher = self.create_publisher(Odometry, 'plant/odometry', 10)
        self.tf_publisher = self.create_publisher(TFMessage, '/tf', 100) if TFMessage else None
        self.source = PlantSource(Plant(dynamics=dynamics, initial_state=self.initial_state))
        clock = SimClock(self.speed)
        rack = self.start_rack(self.source, clock=clock.now, speed=self.speed,
                               devices=SENSORS if self.hil else DEVICES)
        actuators = rack.actuators
        if self.hil:
            self.bench = actuators = BenchActuators()
            self.create_subscription(WingState, 'wing/state',
                                     lambda message: self.bench.wing(message.angle), 10)
            self.create_subscription(BallastState, 'ballast/state',
                                     lambda message: self.bench.ballast(message.volume), 10)
        self.loop = PlantLoop(self.source, actuators, step_rate, clock=clock,
                              max_lag=value['max_lag'], on_step=self.on_step)
        self.create_service(Trigger, 'reset', self.on_reset)
        # Health is about the machine keeping up: every wall second, stamped on simulation time.
        self._window = (time.monotonic(), 0.0, 0)     # (wall s, sim s, missed steps) last report
        self._reported_error = False
        self.diagnostics = diagnostics.DiagnosticsPublisher(
            self, self.diagnostics_report, clock=Clock(clock_type=ClockType.STEADY_TIME),
            stamp=lambda: stamp_of(self.loop.clock.now()))
        self.on_step(0, 0.0)
        self.loop.start()
        mode = 'hardware in the loop (wing, ballast from the bench)' if self.hil else 'simulation'
        self.get_logger().info(
            f'plant stepping at {step_rate:g} Hz of simulation time, {self.speed:g}x real time, '
            f'{mode}, from depth {initial_depth:g} m'
            + ('' if TFMessage else '; tf2_msgs not installed: no /tf'))

    def declare_model_parameters(self):
        """Declare every model parameter (defaults: config/plant.yaml); validate them together."""
        defaults = load_parameters().ros_values()
        values = declare(self, [
            model_parameter(section, key, spec, defaults[f'{section}.{key}'])
            for section, specs in SCHEMA.items() for key, spec in specs.items()])
        return load_parameters(overrides=values)    # ParameterError names the key and its range

    # --- the loop thread -----------------------------------------------------------------
    def on_step(self, steps: int, sim_time: float) -> None:
        """After a step: /clock every ``clock_every`` steps, the truth every ``publish_every``."""
        if steps % self.clock_every == 0:
            self.clock_publisher.publish(ClockMessage(clock=stamp_of(sim_time)))
        if steps % self.publish_every == 0:
            self.publish_state(self.source.state, stamp_of(sim_time))

    def publish_state(self, state, stamp) -> None:
        """Publish plant/state, plant/odometry and (with tf2_msgs) /tf of ``state``."""
        message = state_message(state)
        message.header.stamp = stamp
        self.state_publisher.publish(message)
        odometry = odometry_from_state(state)
        odometry.header.stamp = stamp
        self.odometry_publisher.publish(odometry)
        if self.tf_publisher is not None:
            self.tf_publisher.publish(TFMessage(transforms=[
                transform_message(frames.body_in_odom(state), stamp),
                transform_message(frames.wing_in_body(state.wing_angle), stamp)]))

    # --- ROS callbacks -------------------------------------------------------------------
    def on_reset(self, request, response):
        """Serve ``reset``: the body back at rest at ``initial_depth``; time goes on."""
        self.source.reset(self.initial_state)
        response.success = True
        response.message = (f'plant reset to rest at depth {self.initial_state[1]:g} m at '
                            f'simulation time {self.loop.clock.now():.2f} s')
        self.get_logger().info(response.message)
        return response

    def inject(self, device: str, fault: str, duration: float, value: float) -> str:
        """Device ``plant`` is the buoy itself (PlantSource.inject); the rest its devices."""
        if device == PLANT_DEVICE:
            return self.source.inject(fault, duration, value)
        return super().inject(device, fault, duration, value)

    def diagnostics_report(self):
        """Report the loop: stopped (ERROR), behind or waiting for the bench (WARN), or OK."""
        loop, state = self.loop, self.source.state
        status = loop.status()
        now = time.monotonic()
        wall, sim, missed = self._window
        factor = (status.sim_time - sim) / max(1e-9, now - wall)
        missed_now = status.missed_steps - missed
        self._window = (now, status.sim_time, status.missed_steps)
        if loop.error is not None:
            level, message = diagnostics.ERROR, f'plant stopped: {loop.error}'
            if not self._reported_error:
                self.get_logger().error(message)
                self._reported_error = True
        elif missed_now or factor < SLOW_FACTOR * self.speed:
            level = diagnostics.WARN
            message = (f'cannot keep up with {self.speed:g}x: {missed_now} steps given up, '
                       f'real-time factor {factor:.2f}')
        elif self.hil and not (self.bench.wing_reports and self.bench.ballast_reports):
            level = diagnostics.WARN
            message = 'hardware in the loop: waiting for wing/state and ballast/state'
        else:
            level = diagnostics.OK
            message = f'simulation time {status.sim_time:.1f} s at {self.speed:g}x real time'
        values = (('speed', f'{self.speed:g}'), ('real_time_factor', f'{factor:.3f}'),
                  ('sim_time', f'{status.sim_time:.2f}'), ('steps', status.steps),
                  ('missed_steps', status.missed_steps), ('slips', status.slips),
                  ('lag', f'{status.lag:.4f}'), ('worst_lag', f'{status.worst_lag:.4f}'),
                  ('at_surface', str(state.at_surface).lower()),
                  ('on_bottom', str(state.on_bottom).lower()))
        hardware_id = 'hil' if self.hil else 'simulation'
        return [diagnostics.status('plant', level, message, hardware_id, values)]

    def destroy_node(self):
        """Stop the loop, then the devices."""
        loop = getattr(self, 'loop', None)
        if loop is not None:
            loop.stop()
        return super().destroy_node()


def main(args=None):
    """Run the plant executable."""
    node.main(PlantNode, 'plant', args)


if __name__ == '__main__':
    main()
