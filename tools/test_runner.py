#!/usr/bin/env python3
"""
``./buoy test``: run every test of the repository with pytest (a developer tool, not installed).

Package unit tests live in ``src/<pkg>/test``, system tests in ``tests/``; the repository's
``pytest.ini`` and ``conftest.py`` give each run its own ROS domain and log directory.
Exit status is pytest's, except that a run which collected no test fails (pytest's 5).
"""
import os
import pathlib
import sys

import pytest

REPO = pathlib.Path(__file__).resolve().parents[1]
NO_TESTS_COLLECTED = 5


def main(argv=None) -> int:
    """Run pytest from the repository root with ``argv``; return the exit status."""
    args = sys.argv[1:] if argv is None else argv
    os.chdir(REPO)
    status = pytest.main(list(args))
    if status == NO_TESTS_COLLECTED:
        print('buoy test: no test was collected: that is a failure, not a pass', file=sys.stderr)
        return 1
    return int(status)


if __name__ == '__main__':
    sys.exit(main())
