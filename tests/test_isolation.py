"""
Each test run has a ROS domain of its own, held against other runs.

And a log directory of its own.
"""

import fcntl
import json
import os
import pathlib
import sys
import tempfile

import pytest

REPO = pathlib.Path(__file__).resolve().parents[1]

PROBE = """
import json, os, pathlib, time

def test_probe():
    out = pathlib.Path(os.environ['PROBE_OUT'])
    keys = ('ROS_DOMAIN_ID', 'ROS_LOG_DIR', 'ROS_AUTOMATIC_DISCOVERY_RANGE')
    out.write_text(json.dumps({key: os.environ.get(key) for key in keys}))
    release = pathlib.Path(os.environ['PROBE_RELEASE'])
    deadline = time.monotonic() + 60.0
    while not release.exists() and time.monotonic() < deadline:   # hold the domain meanwhile
        time.sleep(0.02)
    assert release.exists()
"""


def test_the_run_holds_its_ros_domain():
    domain = int(os.environ['ROS_DOMAIN_ID'])
    assert 1 <= domain <= 100
    with open(
        os.path.join(tempfile.gettempdir(), f'buoy-test-ros-domain-{domain}.lock'), 'w'
    ) as lock:
        with pytest.raises(
            BlockingIOError
        ):  # held by this run, so another run picks another domain
            fcntl.flock(lock, fcntl.LOCK_EX | fcntl.LOCK_NB)


def test_two_runs_at_once_get_different_domains_and_log_directories(tmp_path, processes,
                                                                    wait_until):
    """
    Check two pytest runs with the repository's conftest, alive together.

    Started with DDS discovery opened to the subnet, each gets its own domain and log
    directory, and loopback.
    """
    (tmp_path / 'test_probe.py').write_text(PROBE)
    release = tmp_path / 'release'
    outputs = [tmp_path / f'run{i}.json' for i in range(2)]
    runs = [processes.start([sys.executable, '-m', 'pytest', '-q', '-p', 'conftest',
                             '-p', 'no:cacheprovider', '-p', 'no:randomly', 'test_probe.py'],
                            name=f'run{i}', cwd=tmp_path,
                            env={'PYTHONPATH': f"{REPO}{os.pathsep}{os.environ['PYTHONPATH']}",
                                 'PROBE_OUT': str(out),
                                 'PROBE_RELEASE': str(release),
                                 'ROS_AUTOMATIC_DISCOVERY_RANGE': 'SUBNET'})
            for i, out in enumerate(outputs)]
    both_hold = wait_until(lambda: all(out.exists() for out in outputs)
                           or any(run.poll() is not None for run in runs), timeout=60)
    release.touch()
    assert both_hold and all(out.exists() for out in outputs), [processes.output(r) for r in runs]
    for run in runs:
        assert processes.exit_status(run, 60) == 0, processes.output(run)
    first, second = (json.loads(out.read_text()) for out in outputs)
    assert first['ROS_DOMAIN_ID'] != second['ROS_DOMAIN_ID']
    assert os.environ['ROS_DOMAIN_ID'] not in (first['ROS_DOMAIN_ID'], second['ROS_DOMAIN_ID'])
    assert first['ROS_LOG_DIR'] != second['ROS_LOG_DIR']
    assert (
        first['ROS_AUTOMATIC_DISCOVERY_RANGE']
        == second['ROS_AUTOMATIC_DISCOVERY_RANGE']
        == 'LOCALHOST'
    )


def test_a_child_node_logs_into_the_runs_log_directory(processes):
    log_dir = os.environ['ROS_LOG_DIR']
    assert log_dir.startswith(tempfile.gettempdir()) and 'buoy-test-ros-log-' in log_dir
    before = set(os.listdir(log_dir))
    child = processes.start(
        [
            sys.executable,
            '-c',
            'import rclpy; rclpy.init(); '
            'n = rclpy.create_node("isolation_probe"); n.get_logger().info("probe"); '
            'n.destroy_node(); rclpy.shutdown()',
        ],
        name='probe',
    )
    assert processes.exit_status(child, 30) == 0, processes.output(child)
    new_logs = set(os.listdir(log_dir)) - before
    assert any(name.startswith('python') and name.endswith('.log') for name in new_logs), new_logs
