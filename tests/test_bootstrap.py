"""
The ``./buoy`` entry point: its environment, its rebuild rule, its errors.

And the wheel fix-up.
"""

import os
import pathlib
import subprocess
import sys

import pytest

REPO = pathlib.Path(__file__).resolve().parents[1]
BUOY = str(REPO / 'buoy')


def buoy(*args, env=None):
    child_env = os.environ.copy()
    child_env.update(env or {})
    return subprocess.run(
        [BUOY, *args], capture_output=True, text=True, env=child_env, timeout=300
    )


def test_the_environment_keeps_discovery_on_this_machine():
    env = {
        k: v
        for k, v in os.environ.items()
        if k not in ('ROS_AUTOMATIC_DISCOVERY_RANGE', 'ROS_LOG_DIR')
    }
    result = subprocess.run(
        [
            BUOY,
            'shell',
            '--',
            'bash',
            '-c',
            'echo $ROS_AUTOMATIC_DISCOVERY_RANGE $RMW_IMPLEMENTATION $ROS_LOG_DIR',
        ],
        capture_output=True,
        text=True,
        env=env,
        timeout=300,
    )
    assert result.returncode == 0, result.stderr
    assert result.stdout.split() == ['LOCALHOST', 'rmw_fastrtps_cpp', str(REPO / 'runs/ros_log')]


def test_a_caller_setting_wins():
    result = buoy(
        'shell',
        '--',
        'bash',
        '-c',
        'echo $ROS_AUTOMATIC_DISCOVERY_RANGE',
        env={'ROS_AUTOMATIC_DISCOVERY_RANGE': 'OFF'},
    )
    assert result.stdout.strip() == 'OFF'


def test_a_run_with_nothing_changed_builds_nothing():
    buoy('shell', '--', 'true')   # settle whatever changed before this test
    stamp = REPO / 'ros2_ws/.buoy-built'
    before = stamp.stat().st_mtime_ns
    result = buoy('shell', '--', 'true')
    assert result.returncode == 0 and 'building' not in result.stderr
    assert stamp.stat().st_mtime_ns == before


def test_a_changed_package_alone_is_rebuilt():
    buoy('shell', '--', 'true')
    os.utime(REPO / 'src/buoy_control/package.xml')
    result = buoy('shell', '--', 'true')
    assert result.returncode == 0, result.stderr
    assert 'building the workspace (colcon: buoy_control)' in result.stderr


def test_an_unknown_command_is_refused_with_usage():
    result = buoy('frobnicate')
    assert result.returncode != 0
    assert "unknown command 'frobnicate'" in result.stderr and 'usage: ./buoy' in result.stderr


def test_the_wheel_cmake_exports_are_pointed_at_this_python(tmp_path):
    export = tmp_path / 'share/std_msgs/cmake/export_std_msgs__rosidl_generator_pyExport.cmake'
    export.parent.mkdir(parents=True)
    export.write_text(
        'INTERFACE_INCLUDE_DIRECTORIES "/opt/python/cp311-cp311/include/python3.11;'
        '/opt/python/cp311-cp311/lib/python3.11/site-packages/numpy/_core/include"\n'
    )
    result = subprocess.run(
        [sys.executable, str(REPO / 'tools/bootstrap/fix_wheel_cmake.py'), str(tmp_path)],
        capture_output=True,
        text=True,
    )
    assert result.returncode == 0, result.stderr
    import sysconfig

    import numpy
    text = export.read_text()
    assert '/opt/python' not in text
    assert sysconfig.get_paths()['include'] in text and numpy.get_include() in text


def fake_command(directory, name, output):
    """
    Return a stand-in for ``name`` on PATH that prints ``output``.

    (to test the platform checks).
    """
    directory.mkdir(exist_ok=True)
    path = directory / name
    path.write_text(f'#!/bin/sh\necho {output}\n')
    path.chmod(0o755)
    return str(directory)


WHEELS_ONLY = pytest.mark.skipif(
    os.path.exists('/opt/ros/jazzy/setup.bash'),
    reason='a system ROS brings its own Python; the check is for the wheels',
)


@WHEELS_ONLY
@pytest.mark.parametrize('command, output, message', [
    ('python3', '3.12', 'Python 3.12 found; the ROS 2 Jazzy wheels need CPython 3.11'),
    ('uname', 'aarch64', 'architecture aarch64: the ROS 2 Jazzy wheels exist for x86_64 only'),
])
def test_an_unsupported_platform_is_named_with_what_to_do(tmp_path, command, output, message):
    fake = fake_command(tmp_path / 'bin', command, output)
    result = buoy('shell', '--', 'true', env={'PATH': f"{fake}:{os.environ['PATH']}"})
    assert result.returncode != 0
    assert message in result.stderr


def stand_in_system_ros(root):
    """
    Make a stand-in for /opt/ros/jazzy from this environment's ROS (the wheels).

    Its setup.bash exports the ROS paths, as the real one does, and puts first on PATH a
    ``colcon`` that stands for the system's /usr/bin/colcon: it refuses to run, since the
    interpreter of whichever colcon builds becomes every installed node's shebang.
    """
    system_bin = root / 'bin'
    system_bin.mkdir(parents=True)
    colcon = system_bin / 'colcon'
    colcon.write_text('#!/bin/sh\necho "the system colcon ran" >&2\nexit 1\n')
    colcon.chmod(0o755)
    (root / 'setup.bash').write_text(
        f'export PATH={system_bin}:$PATH\n'
        f'export AMENT_PREFIX_PATH={sys.prefix}\n'
        f'export CMAKE_PREFIX_PATH={sys.prefix}\n')
    return root


def system_site_venv(path):
    """
    Make a venv as ./buoy makes one on a system ROS, with system site packages.

    Its "system" packages (ROS, colcon, the libraries) are this environment's, seen through a
    .pth file.
    """
    subprocess.run([sys.executable, '-m', 'venv', '--system-site-packages', '--without-pip',
                    str(path)], check=True, timeout=120)
    site_packages = next(path.glob('lib/python3*/site-packages'))
    environment_site = next(p for p in sys.path
                            if p.endswith('site-packages') and p.startswith(sys.prefix))
    (site_packages / 'system_ros_stand_in.pth').write_text(
        f'import site; site.addsitedir({environment_site!r})\n')
    return path


@WHEELS_ONLY
@pytest.mark.slow
def test_on_a_system_ros_the_nodes_start_with_the_environments_python(tmp_path):
    system_ros = stand_in_system_ros(tmp_path / 'opt_ros_jazzy')
    venv = system_site_venv(tmp_path / 'venv')
    workspace = tmp_path / 'ws'
    (workspace / 'src').mkdir(parents=True)
    (workspace / 'src/buoy_sim').symlink_to(REPO / 'src/buoy_sim')
    env = {'BUOY_SYSTEM_ROS': str(system_ros), 'BUOY_VENV': str(venv), 'BUOY_WS': str(workspace)}
    result = buoy('build', env=env)
    assert result.returncode == 0, result.stderr
    assert 'the system colcon ran' not in result.stderr
    for script in (workspace / 'install/buoy_sim/lib/buoy_sim').iterdir():
        assert script.read_text().splitlines()[0] == f'#!{venv}/bin/python3', script
    # sweep imports numba, scipy, matplotlib and tqdm: it runs only where they are found.
    sweep = workspace / 'install/buoy_sim/lib/buoy_sim/sweep'
    result = buoy('shell', '--', str(sweep), '--help', env=env)
    assert result.returncode == 0 and 'usage:' in result.stdout, result.stderr
