"""
The plant node with real drivers on its ptys: ballast makes it sink, the wing turns.

Truth and sensors agree.

One dive (module fixture ``dive``): the plant and four drivers start, the test commands a
30 degree wing and heavy ballast, and waits until the measured depth has grown by 0.25 m.
Each test then checks one thing the dive recorded. The dive runs as the ``sim`` graph does: the
plant DIVE_SPEED times faster than real time, the drivers on its /clock (``use_sim_time``), so
that every stamp compared is simulation time.
"""

import math

from buoy_msgs.msg import BallastCommand, Depth, PlantState, WingCommand, WingState
from diagnostic_msgs.msg import DiagnosticArray
from nav_msgs.msg import Odometry
import pytest
from sensor_msgs.msg import Imu
from std_srvs.srv import Trigger

pytestmark = pytest.mark.slow
DRIVERS = ('depth_driver', 'imu_driver', 'wing_driver', 'ballast_driver')
DEVICE_LINKS = ('depth', 'imu', 'wing', 'ballast')
PORT_BELOW_CENTRE = 0.175    # m, sensors.pressure_port_z of config/plant.yaml
WING_COMMAND = math.radians(30.0)
DIVE_SPEED = 3.0             # the plant's speed factor during the dive


def start_node(processes, python, package, executable, **parameters):
    """Start an installed executable with ``-p name:=value`` parameters."""
    args = [python, '-m', 'buoy_bringup.executables', package, executable, '--ros-args']
    for name, value in parameters.items():
        args += ['-p', f'{name}:={value}']
    return processes.start(args, name=executable)


def start_plant(processes, python, wait_until, devices, speed=1.0):
    """Start the plant node at ``speed``; wait until its device links exist."""
    plant = start_node(processes, python, 'buoy_sim', 'plant', device_dir=str(devices),
                       publish_rate=20.0, speed=speed)
    assert wait_until(lambda: all((devices / name).exists() for name in DEVICE_LINKS)
                      or plant.poll() is not None, timeout=20), processes.output(plant)
    assert plant.poll() is None, processes.output(plant)
    return plant


def seconds(stamp):
    """Return a builtin_interfaces/Time in s."""
    return stamp.sec + stamp.nanosec * 1e-9


def pitch_of(orientation):
    """REP 103 pitch (rad, about y) of a geometry_msgs/Quaternion."""
    o = orientation
    return math.asin(max(-1.0, min(1.0, 2.0 * (o.w * o.y - o.z * o.x))))


class Dive:
    """What the test node received during the dive, in arrival order."""

    def __init__(self, node):
        self.states, self.depths, self.imus, self.wing_states, self.plant_status = (
            [],
            [],
            [],
            [],
            [],
        )
        self.odometry = {}
        node.create_subscription(PlantState, 'plant/state', self.states.append, 50)
        node.create_subscription(Odometry, 'plant/odometry', self._on_odometry, 50)
        node.create_subscription(Depth, 'depth', self.depths.append, 50)
        node.create_subscription(Imu, 'imu/data', self.imus.append, 50)
        node.create_subscription(WingState, 'wing/state', self.wing_states.append, 50)
        node.create_subscription(DiagnosticArray, '/diagnostics', self._on_diagnostics, 50)

    def _on_odometry(self, message):
        self.odometry[(message.header.stamp.sec, message.header.stamp.nanosec)] = message

    def _on_diagnostics(self, array):
        self.plant_status.extend(s for s in array.status if s.name == 'plant')


@pytest.fixture(scope='module')
def dive(tmp_path_factory, module_processes, module_ros_node, python, wait_until):
    """
    Return the plant and its four drivers.

    Flown down with a 30 degree wing and heavy ballast.
    """
    processes, node = module_processes, module_ros_node
    devices = tmp_path_factory.mktemp('plant') / 'devices'
    plant = start_plant(processes, python, wait_until, devices, speed=DIVE_SPEED)
    for driver in DRIVERS:
        start_node(processes, python, 'buoy_drivers', driver,
                   port=str(devices / driver.split('_')[0]), use_sim_time='true')
    record = Dive(node)
    wing = node.create_publisher(WingCommand, 'wing/command', 10)
    ballast = node.create_publisher(BallastCommand, 'ballast/command', 10)

    def ready():
        return (record.depths and record.imus and record.states and record.wing_states
                and wing.get_subscription_count() >= 1 and ballast.get_subscription_count() >= 1)
    assert wait_until(ready, timeout=30, spin=node), processes.output(plant)[-3000:]

    start_depth = record.depths[-1].depth
    wing.publish(WingCommand(angle=WING_COMMAND, max_rate=0.0))
    ballast.publish(BallastCommand(target_volume=250e-6))  # heavy: m0 about +0.26 kg once pumped
    assert wait_until(
        lambda: record.depths[-1].depth > start_depth + 0.25, timeout=20, spin=node
    ), (start_depth, record.depths[-1].depth, record.states[-1])
    return record


def test_ballast_makes_the_buoy_sink(dive):
    recent = [s.z for s in dive.states[-40:]]
    assert recent[-1] > recent[0] and dive.states[-1].w > 0.0
    assert dive.states[-1].ballast_volume > 50e-6 and dive.states[-1].net_buoyancy_mass > 0.05


def test_the_depth_driver_reads_the_plants_pressure_port(dive):
    """Through the emulated Keller: the depth of the port, below the centre by the pitch."""
    depth = dive.depths[-1]
    at_reading = min(dive.states,
                     key=lambda s: abs(seconds(s.header.stamp) - seconds(depth.header.stamp)))
    expected_depth = at_reading.z + PORT_BELOW_CENTRE * math.cos(at_reading.theta)
    assert abs(depth.depth - expected_depth) < 0.03, (depth.depth, expected_depth)


def test_the_plant_flies_the_servos_wing_as_the_wing_driver_reports_it(dive):
    assert abs(dive.states[-1].wing_angle - WING_COMMAND) < math.radians(0.5), dive.states[
        -1
    ].wing_angle
    assert abs(dive.wing_states[-1].angle - dive.states[-1].wing_angle) < math.radians(1.0)


def test_the_imu_driver_publishes_the_plants_pitch(dive):
    assert abs(pitch_of(dive.imus[-1].orientation) - dive.states[-1].theta) < math.radians(1.5)


def test_odometry_is_the_state_in_rep105_odom_enu_with_the_same_stamp(dive):
    for message in dive.states[-10:]:
        odom = dive.odometry.get((message.header.stamp.sec, message.header.stamp.nanosec))
        assert (
            odom is not None
            and odom.header.frame_id == 'odom'
            and odom.child_frame_id == 'base_link'
        )
        assert odom.pose.pose.position.z == -message.z and odom.pose.pose.position.x == message.x
        assert odom.twist.twist.linear.z == -message.w and odom.twist.twist.angular.y == message.q


def test_the_plant_reports_its_real_time_factor_on_diagnostics(dive):
    """The figure is reported (its size is a benchmark's business, not a test's)."""
    assert dive.plant_status, 'no plant diagnostics'
    values = {kv.key: kv.value for kv in dive.plant_status[-1].values}
    assert float(values['real_time_factor']) > 0.0, values


def test_reset_puts_the_plant_back_at_rest_and_its_time_goes_on(
        dive, module_ros_node, wait_until, call_service):
    """The last test of the dive: std_srvs/Trigger ``reset`` to the initial depth, at rest."""
    node = module_ros_node
    reset = node.create_client(Trigger, 'reset')
    before = dive.states[-1]
    assert before.z > 0.3
    reply = call_service(node, reset, Trigger.Request())
    assert reply is not None and reply.success, reply
    count = len(dive.states)
    assert wait_until(lambda: any(s.z < 0.2 for s in dive.states[count:]), timeout=10, spin=node)
    after = next(s for s in dive.states[count:] if s.z < 0.2)
    assert abs(after.w) < 0.05 and abs(after.x) < 1e-3
    assert seconds(after.header.stamp) > seconds(before.header.stamp)
    node.destroy_client(reset)


def test_stopping_the_plant_removes_its_device_links(tmp_path, processes, python, wait_until):
    devices = tmp_path / 'devices'
    plant = start_plant(processes, python, wait_until, devices)
    assert processes.stop(plant) == 0, processes.output(plant)
    assert not any(devices.glob('*')), 'device links left behind'
