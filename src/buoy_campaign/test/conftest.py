"""Shared fixtures of the buoy_campaign tests: the shipped missions, one flight per spec."""
import os

from ament_index_python.packages import get_package_share_directory
from buoy_campaign.engine import fly
import pytest


@pytest.fixture(scope='session')
def example():
    """Path of a mission shipped with buoy_control, by file name."""
    missions = os.path.join(get_package_share_directory('buoy_control'), 'missions')
    return lambda name: os.path.join(missions, name)


@pytest.fixture(scope='session')
def flown():
    """fly(spec), each spec flown once per session (the missions take seconds each)."""
    results = {}

    def flight(spec):
        key = repr(spec)        # a RunSpec holds a dict: not hashable
        if key not in results:
            results[key] = fly(spec)
        return results[key]
    return flight
