"""
Hardware in the loop: the plant flies the bench servo's and pump's reported state.

The bench hardware is the device_emulators node in a process of its own (its wing servo
and ballast pump on their ptys, on the wall clock, as real devices are); the real wing and
ballast drivers talk to it. The plant (``hil: true``) emulates only the depth transmitter,
IMU and hull board, and flies what ``wing/state`` and ``ballast/state`` report.
"""
import math

from buoy_msgs.msg import BallastCommand, BallastState, Depth, PlantState, WingCommand, WingState
import pytest

pytestmark = pytest.mark.slow

WING = math.radians(30.0)
BALLAST = 250e-6            # m^3: m0 about +0.26 kg once pumped


def start(processes, python, package, executable, **parameters):
    """Start an installed executable with ``-p name:=value`` parameters."""
    args = [python, '-m', 'buoy_bringup.executables', package, executable, '--ros-args']
    for name, value in parameters.items():
        args += ['-p', f'{name}:={value}']
    return processes.start(args, name=executable)


def test_the_plant_flies_the_bench_actuators_and_emulates_only_the_sensors(
        tmp_path, processes, python, ros_node, wait_until):
    bench, simulated = tmp_path / 'bench', tmp_path / 'plant'
    hardware = start(processes, python, 'buoy_sim', 'device_emulators', device_dir=str(bench))
    plant = start(processes, python, 'buoy_sim', 'plant', device_dir=str(simulated), hil='true')
    links = [bench / 'wing', bench / 'ballast']
    links += [simulated / name for name in ('depth', 'imu', 'hull')]
    assert wait_until(lambda: all(link.exists() for link in links) or plant.poll() is not None,
                      timeout=90), processes.output(plant)
    assert sorted(p.name for p in simulated.iterdir()) == ['depth', 'hull', 'imu']
    for driver, port in (('wing_driver', bench / 'wing'), ('ballast_driver', bench / 'ballast'),
                         ('depth_driver', simulated / 'depth')):
        start(processes, python, 'buoy_drivers', driver, port=str(port), use_sim_time='true')

    states, wing_states, ballast_states, depths = [], [], [], []
    ros_node.create_subscription(PlantState, 'plant/state', states.append, 50)
    ros_node.create_subscription(WingState, 'wing/state', wing_states.append, 50)
    ros_node.create_subscription(BallastState, 'ballast/state', ballast_states.append, 50)
    ros_node.create_subscription(Depth, 'depth', depths.append, 50)
    wing = ros_node.create_publisher(WingCommand, 'wing/command', 10)
    ballast = ros_node.create_publisher(BallastCommand, 'ballast/command', 10)

    def ready():
        return (states and wing_states and ballast_states and depths
                and wing.get_subscription_count() and ballast.get_subscription_count())
    assert wait_until(ready, timeout=60, spin=ros_node), processes.output(plant)[-2000:]
    start_depth = depths[-1].depth
    wing.publish(WingCommand(angle=WING, max_rate=0.0))
    ballast.publish(BallastCommand(target_volume=BALLAST))

    def arrived():
        return (abs(states[-1].wing_angle - WING) < math.radians(1.0)
                and states[-1].ballast_volume > 0.9 * BALLAST
                and depths[-1].depth > start_depth + 0.2)
    assert wait_until(arrived, timeout=90, spin=ros_node), \
        (states[-1], depths[-1].depth, start_depth)
    # What the plant flies is what the bench drivers report (sample and hold of their state):
    # the wing within its 20 Hz poll of slew, the volume within one 5 Hz report of flow.
    assert abs(states[-1].wing_angle - wing_states[-1].angle) < math.radians(1.0)
    assert abs(states[-1].ballast_volume - ballast_states[-1].volume) < 5e-6
    assert states[-1].net_buoyancy_mass > 0.2 and states[-1].w > 0.0

    assert processes.stop(hardware) == 0, processes.output(hardware)
    assert processes.stop(plant) == 0, processes.output(plant)
    assert not any(simulated.glob('*')), 'device links left behind'


def test_hil_refuses_a_speed_other_than_real_time(tmp_path, processes, python, wait_until):
    plant = start(processes, python, 'buoy_sim', 'plant', device_dir=str(tmp_path / 'devices'),
                  hil='true', speed=2.0)
    assert wait_until(lambda: plant.poll() is not None, timeout=60)
    assert plant.returncode == 2 and 'speed must be 1 with hil true' in processes.output(plant)
