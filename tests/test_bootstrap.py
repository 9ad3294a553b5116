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


def python_lacking(directory, *what):
    """
    Return the environment of a ``python3`` that lacks ``what``: 'venv' and/or 'headers'.

    A module directory put first on PYTHONPATH shadows ``ensurepip`` with one that cannot be
    imported, and its ``sitecustomize`` points ``sysconfig``'s include directory at an empty
    one (a Python without its -dev package has no Python.h there).
    """
    directory.mkdir()
    if 'venv' in what:
        (directory / 'ensurepip.py').write_text("raise ImportError('no ensurepip here')\n")
    if 'headers' in what:
        (directory / 'include').mkdir()
        (directory / 'sitecustomize.py').write_text(
            'import sysconfig\n'
            'get_path = sysconfig.get_path\n'
            'sysconfig.get_path = lambda name, *args, **kwargs: (\n'
            f"    {str(directory / 'include')!r} if name == 'include'\n"
            '    else get_path(name, *args, **kwargs))\n')
    return {'PYTHONPATH': str(directory)}


def recording_apt_get(directory, log):
    """
    Return a PATH directory whose ``apt-get`` appends its arguments to ``log``.

    ``update`` succeeds, ``install`` fails (the test stops there, before any environment).
    """
    return fake_script(directory, 'apt-get', f'echo "$*" >>{log}\n[ "$1" = update ]')


def fake_script(directory, name, body):
    directory.mkdir(exist_ok=True)
    path = directory / name
    path.write_text(f'#!/bin/sh\n{body}\n')
    path.chmod(0o755)
    return str(directory)


MISSING = [
    (('venv',), 'python3-venv'),
    (('headers',), 'python3-dev'),
    (('venv', 'headers'), 'python3-venv python3-dev'),
]


@WHEELS_ONLY
@pytest.mark.parametrize('lacking, packages', MISSING)
def test_as_root_the_first_run_installs_what_is_missing_with_apt_get(tmp_path, lacking, packages):
    log = tmp_path / 'apt-get.log'
    env = python_lacking(tmp_path / 'python', *lacking)
    env['PATH'] = f"{recording_apt_get(tmp_path / 'bin', log)}:{os.environ['PATH']}"
    env['BUOY_VENV'] = str(tmp_path / 'venv')   # a first run: no environment yet
    if os.getuid() != 0:
        fake_script(tmp_path / 'bin', 'id', 'echo 0')
    result = buoy('shell', '--', 'true', env=env)
    assert result.returncode != 0
    assert log.read_text().splitlines() == ['update -qq', f'install -y -qq {packages}']
    assert f'installing the Debian packages the first run needs: {packages}' in result.stderr
    assert f'apt-get install {packages} failed' in result.stderr
    assert not (tmp_path / 'venv').exists()


@WHEELS_ONLY
@pytest.mark.parametrize('lacking, packages', MISSING)
def test_not_root_the_first_run_names_the_one_command_to_install_it(tmp_path, lacking, packages):
    log = tmp_path / 'apt-get.log'
    env = python_lacking(tmp_path / 'python', *lacking)
    recording_apt_get(tmp_path / 'bin', log)
    env['PATH'] = f"{fake_script(tmp_path / 'bin', 'id', 'echo 1000')}:{os.environ['PATH']}"
    env['BUOY_VENV'] = str(tmp_path / 'venv')
    result = buoy('shell', '--', 'true', env=env)
    assert result.returncode != 0
    assert result.stderr.strip().endswith(
        f'missing: {packages}. Install them with: sudo apt-get install -y {packages}')
    assert not log.exists() and not (tmp_path / 'venv').exists()


def test_with_nothing_missing_apt_get_is_not_run(tmp_path):
    log = tmp_path / 'apt-get.log'
    env = {'PATH': f"{recording_apt_get(tmp_path / 'bin', log)}:{os.environ['PATH']}"}
    result = buoy('shell', '--', 'true', env=env)
    assert result.returncode == 0, result.stderr
    assert not log.exists()


@pytest.mark.slow
def test_a_build_without_python_headers_says_so_and_where_the_log_is(tmp_path):
    package = tmp_path / 'ws/src/no_headers'
    package.mkdir(parents=True)
    (package / 'package.xml').write_text(
        '<package format="3"><name>no_headers</name><version>0.0.0</version>'
        '<description>d</description><maintainer email="m@example.com">m</maintainer>'
        '<license>Apache-2.0</license><export><build_type>cmake</build_type></export>'
        '</package>\n')
    # What buoy_msgs' interface generation meets where Python.h is missing.
    (package / 'CMakeLists.txt').write_text(
        'cmake_minimum_required(VERSION 3.14)\n'
        'project(no_headers NONE)\n'
        'set(Python3_INCLUDE_DIR "${CMAKE_CURRENT_SOURCE_DIR}/no-headers" CACHE PATH "")\n'
        'find_package(Python3 REQUIRED COMPONENTS Interpreter Development.Module)\n')
    result = buoy('build', env={'BUOY_WS': str(tmp_path / 'ws')})
    assert result.returncode != 0
    assert 'Could NOT find Python3 (missing: Development.Module)' in result.stderr
    assert 'CMake found no Python headers (Python.h)' in result.stderr
    assert 'sudo apt-get install -y python3-dev' in result.stderr
    assert f"colcon build failed (full log: {tmp_path / 'ws/log/buoy-build.txt'})" in result.stderr
