"""Code style of this package: ament_flake8 with the ROS 2 configuration."""
import pathlib
import subprocess
import sys

import pytest

PACKAGE = pathlib.Path(__file__).resolve().parents[1]


@pytest.mark.flake8
@pytest.mark.linter
def test_flake8():
    # In a process of its own: flake8's worker pool must not fork a process holding DDS threads.
    run = subprocess.run([sys.executable, '-m', 'ament_flake8.main', str(PACKAGE)],
                         capture_output=True, text=True, timeout=170)
    assert run.returncode == 0, f'code style errors / warnings:\n{run.stdout}{run.stderr}'
