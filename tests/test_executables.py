"""
Every console script of every package is installed where ``ros2 run`` finds it.

And ``./buoy run`` starts it.
"""

import ast
import functools
import os
import pathlib
import subprocess
import sys

import pytest

REPO = pathlib.Path(__file__).resolve().parents[1]
COMMAND_LINE_TOOLS = {
    ('buoy_sim', 'sweep'),
    ('buoy_log', 'bag'),
    ('buoy_log', 'player'),
    ('buoy_bringup', 'up'),
    ('buoy_bringup', 'replay'),
    ('buoy_bringup', 'scenarios'),
    ('buoy_bringup', 'chaos'),
    ('buoy_control', 'mission_cli'),
    ('buoy_identify', 'identify'),
    ('buoy_identify', 'validate'),
    ('buoy_campaign', 'campaign'),
    ('buoy_campaign', 'mission_check'),
}


def console_scripts():
    """(package, executable) for every console script declared in src/*/setup.py."""
    found = []
    for setup in sorted(REPO.glob('src/*/setup.py')):
        tree = ast.parse(setup.read_text())
        for node in ast.walk(tree):
            if (
                isinstance(node, ast.Constant)
                and isinstance(node.value, str)
                and ' = ' in node.value
                and ':' in node.value
            ):
                found.append((setup.parent.name, node.value.split(' = ')[0].strip()))
    return found


SCRIPTS = console_scripts()


def test_packages_declare_executables():
    assert len(SCRIPTS) >= 10


@pytest.mark.parametrize('package, executable', SCRIPTS)
def test_installed_where_ros2_run_looks(package, executable):
    path = REPO / 'ros2_ws/install' / package / 'lib' / package / executable
    assert path.is_file() and os.access(path, os.X_OK), path


@functools.cache
def environment_of(interpreter):
    """Return sys.prefix of ``interpreter`` (a venv's directory; /usr for the system's)."""
    return subprocess.run([interpreter, '-c', 'import sys; print(sys.prefix)'],
                          capture_output=True, text=True, check=True, timeout=60).stdout.strip()


@pytest.mark.parametrize('package, executable', SCRIPTS)
def test_the_shebang_names_this_environments_python(package, executable):
    # colcon writes its own interpreter into the scripts: a system colcon's /usr/bin/python3
    # would start the nodes without the environment's libraries.
    path = REPO / 'ros2_ws/install' / package / 'lib' / package / executable
    shebang = path.read_text().splitlines()[0]
    assert shebang.startswith('#!'), f'{path}: no shebang'
    interpreter = shebang[2:].split()[0]
    assert os.path.realpath(environment_of(interpreter)) == os.path.realpath(sys.prefix), shebang


def test_buoy_run_starts_every_command_line_tool(processes):
    """Each tool answers ``--help`` with its usage (all at once: each start takes a second)."""
    tools = {executable: processes.start([str(REPO / 'buoy'), 'run', package, executable,
                                          '--help'], name=executable)
             for package, executable in sorted(COMMAND_LINE_TOOLS)}
    failed = {name: processes.output(tool) for name, tool in tools.items()
              if processes.exit_status(tool, 60) != 0 or 'usage:' not in processes.output(tool)}
    assert not failed, failed


@pytest.mark.slow
def test_buoy_run_starts_every_node(processes, ros_node, wait_until, tmp_path):
    """
    Each node joins the graph under a remapped name, then stops cleanly on SIGINT.

    All at once: a node takes seconds to start and to be discovered.
    """
    nodes = {}
    for package, executable in (s for s in SCRIPTS if s not in COMMAND_LINE_TOOLS):
        workdir = tmp_path / executable
        workdir.mkdir()
        nodes[f'probe_{executable}'] = processes.start(
            [str(REPO / 'buoy'), 'run', package, executable, '--ros-args', '-r',
             f'__node:=probe_{executable}'], name=executable, cwd=workdir)

    def settled():
        names = ros_node.get_node_names()
        return all(probe in names or node.poll() is not None for probe, node in nodes.items())
    wait_until(settled, timeout=60, spin=ros_node)
    names = ros_node.get_node_names()
    missing = {probe: processes.output(node) for probe, node in nodes.items()
               if probe not in names or node.poll() is not None}
    assert not missing, missing
    unclean = {probe: processes.output(node) for probe, node in nodes.items()
               if processes.stop(node) != 0}
    assert not unclean, unclean


def test_buoy_run_names_a_missing_executable(processes):
    tool = processes.start([str(REPO / 'buoy'), 'run', 'buoy_sim', 'no_such_tool'], name='missing')
    assert processes.exit_status(tool, 60) != 0
    assert "no executable 'no_such_tool' in package 'buoy_sim'" in processes.output(tool)
