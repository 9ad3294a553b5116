"""
``./buoy mission start|abort|reset`` against the running ``sim`` graph.

One launcher, then the command-line tool as an operator runs it, each call a process of its
own: a mission starts, a second start is refused, an abort latches the supervisor and the
mission, a second abort is refused, a reset brings both back to idle, a second reset is refused.
Each answer is checked on the tool's output and exit status and on the nodes' topics.
"""

import pathlib
import sys

from ament_index_python.packages import get_package_share_directory
from buoy_msgs.msg import MissionState, SafetyStatus
import pytest

pytestmark = pytest.mark.slow
CLI_TIMEOUT = 60.0     # s for one call of the tool (its own service wait is 10 s per call)


def run_cli(processes, *args):
    """Run ``./buoy mission ARGS`` (its executable); return (exit status, output)."""
    tool = processes.start([sys.executable, '-m', 'buoy_bringup.executables', 'buoy_control',
                            'mission_cli', *args], name='mission_cli')
    status = processes.exit_status(tool, timeout=CLI_TIMEOUT)
    return status, processes.output(tool)


def test_start_abort_and_reset_reach_the_running_nodes(tmp_path, processes, ros_node,
                                                       wait_until):
    up = processes.start([sys.executable, '-m', 'buoy_bringup.launcher', 'sim'], name='up',
                         env={'BUOY_DEVICE_DIR': str(tmp_path / 'devices'),
                              'BUOY_BAG': str(tmp_path / 'bag')})
    states, statuses = [], []
    ros_node.create_subscription(MissionState, 'mission/state', states.append, 10)
    ros_node.create_subscription(SafetyStatus, 'safety/status', statuses.append, 10)
    assert wait_until(lambda: states and statuses, timeout=60, spin=ros_node), (
        processes.output(up)[-3000:])
    mission = pathlib.Path(get_package_share_directory('buoy_control'), 'missions',
                           'tank_demo.yaml')

    status, output = run_cli(processes, 'start', str(mission))
    assert status == 0 and "mission 'tank-demo'" in output, output
    assert wait_until(lambda: states[-1].mission_name == 'tank-demo'
                      and states[-1].phase != MissionState.PHASE_IDLE,
                      timeout=20, spin=ros_node), states[-1]
    status, output = run_cli(processes, 'start', str(mission))
    assert status == 1 and 'a mission is running' in output, output

    status, output = run_cli(processes, 'abort', 'cli test')
    assert status == 0 and 'latched: emergency ascent' in output, output
    assert wait_until(lambda: statuses[-1].latched
                      and states[-1].phase == MissionState.PHASE_ABORT,
                      timeout=20, spin=ros_node), (statuses[-1], states[-1])
    assert statuses[-1].cause == 'commanded' and 'cli test' in statuses[-1].reason, statuses[-1]
    status, output = run_cli(processes, 'abort')
    assert status == 1 and 'already latched: cli test' in output, output

    status, output = run_cli(processes, 'reset')
    assert status == 0 and 'reset (was: cli test)' in output and 'reset: idle' in output, output
    assert wait_until(lambda: not statuses[-1].latched
                      and states[-1].phase == MissionState.PHASE_IDLE,
                      timeout=20, spin=ros_node), (statuses[-1], states[-1])
    status, output = run_cli(processes, 'reset')
    assert status == 1 and 'not latched' in output, output
    assert up.poll() is None, processes.output(up)[-3000:]
