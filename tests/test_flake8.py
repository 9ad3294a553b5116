"""Code style of the repository's code outside the packages: ament_flake8, ROS 2 configuration."""
import pathlib
import subprocess
import sys

import pytest

REPO = pathlib.Path(__file__).resolve().parents[1]
PATHS = [REPO / 'tests', REPO / 'benchmarks', REPO / 'tools', REPO / 'conftest.py']


@pytest.mark.flake8
@pytest.mark.linter
def test_flake8():
    # In a process of its own: flake8's worker pool must not fork a process holding DDS threads.
    run = subprocess.run([sys.executable, '-m', 'ament_flake8.main', *map(str, PATHS)],
                         capture_output=True, text=True, timeout=170)
    assert run.returncode == 0, f'code style errors / warnings:\n{run.stdout}{run.stderr}'
