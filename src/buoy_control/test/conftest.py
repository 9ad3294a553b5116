"""Shared fixtures of the buoy_control unit tests: the dynamics model, scripted readings."""
import math
import os

from buoy_control.mission import load_mission
from buoy_control.plan import make_plan, Physics
import pytest

MISSIONS = os.path.join(os.path.dirname(__file__), '..', 'missions')


@pytest.fixture(scope='session')
def physics():
    """Steady speeds from buoy_model's dynamics model (one instance per test session)."""
    return Physics()


@pytest.fixture(scope='session')
def example():
    """Path of an example mission shipped with the package, by file name."""
    return lambda name: os.path.join(MISSIONS, name)


ARGO = math.pi / 2

BASE = """
name: scripted
water_depth: 10.0
limits: {max_depth: 9.8, mission_timeout: 3000}
segments:
"""


def mission_and_plan(segments_yaml, physics, limits=None):
    """Return a validated mission of the given segments (YAML list items) and its plan."""
    text = BASE + segments_yaml
    if limits:
        text = text.replace('limits: {max_depth: 9.8, mission_timeout: 3000}', limits)
    mission = load_mission(text, 'scripted', physics)
    return mission, make_plan(mission, physics)


class Feed:
    """Feeds healthy readings of every sensor at a time, with the actuators where commanded."""

    def __init__(self, machine):
        self.machine = machine
        self.sensors = machine.sensors
        self.wing = ARGO
        self.volume = 0.0

    def at(self, now, depth, follow=True):
        """Every sensor heard at ``now``; the wing and pump reach their commands if ``follow``."""
        command = self.machine.command
        if follow and command is not None:
            self.wing, self.volume = command.wing_angle, command.ballast_volume
        s = self.sensors
        s.on_depth(now, depth)
        s.on_imu(now)
        s.on_hull(now, 100000.0, s.leak)
        s.on_wing(now, self.wing, command.wing_angle if command else self.wing, s.wing_error,
                  s.wing_torque)
        s.on_ballast(now, self.volume, command.ballast_volume if command else self.volume,
                     s.ballast_fault, False)

    def run(self, start, end, depth_of_time, period=0.1, follow=True):
        """Feed and step from ``start`` to ``end`` s; returns the events in order."""
        events = []
        steps = int(round((end - start) / period))
        for index in range(steps + 1):
            now = start + index * period
            self.at(now, depth_of_time(now), follow)
            events += self.machine.step(now)[1]
        return events


@pytest.fixture
def make_mission(physics):
    """mission_and_plan with the session's physics: (segments YAML, limits line) -> (M, P)."""
    return lambda segments, limits=None: mission_and_plan(segments, physics, limits)


@pytest.fixture
def feeder():
    """Return the Feed class: Feed(machine) scripts the sensors of a MissionMachine."""
    return Feed
