"""Sensors: the vertical velocity is a fit on current depth readings only."""
from buoy_control.sensors import Sensors, VELOCITY_WINDOW, VerticalVelocity
import pytest


def sinking(sensors, start, end, speed=0.1, period=0.1):
    """Depths sinking at ``speed`` m/s from 1 m, heard every ``period`` s from start to end."""
    for index in range(int(round((end - start) / period)) + 1):
        now = start + index * period
        sensors.on_depth(now, 1.0 + speed * now)


def test_the_velocity_is_the_slope_of_the_depths_within_the_window():
    sensors = Sensors()
    sinking(sensors, 0.0, 5.0)
    assert sensors.velocity.value(5.0) == pytest.approx(0.1)
    assert sensors.velocity.value(5.0 + VELOCITY_WINDOW / 2) == pytest.approx(0.1)


def test_a_velocity_fitted_on_readings_older_than_the_window_is_not_reported():
    sensors = Sensors()
    sinking(sensors, 0.0, 5.0)                      # then the depth stops coming
    assert sensors.velocity.value(5.0 + VELOCITY_WINDOW + 0.05) == 0.0
    sensors.on_depth(8.0, 2.0)                      # one fresh reading is no fit either
    assert sensors.velocity.value(8.0) == 0.0


def test_readings_sampled_long_before_they_are_heard_give_no_velocity():
    sensors = Sensors()
    for index in range(10):                         # heard now, sampled 3 s earlier
        now = 10.0 + 0.1 * index
        sensors.on_depth(now, 1.0 + 0.1 * index, sampled=now - 3.0)
    assert sensors.velocity.value(11.0) == 0.0


def test_the_velocity_is_worked_out_again_when_a_sample_leaves_the_window():
    velocity = VerticalVelocity(window=2.0)
    for k, depth in enumerate([0.0, 0.0, 0.0, 1.0, 2.0]):
        velocity.add(k * 0.5, depth)
    whole = velocity.value(2.0)             # the five samples
    later = velocity.value(2.2)             # the first has left the window, none came
    rest = VerticalVelocity(window=2.0)
    for k, depth in enumerate([0.0, 0.0, 1.0, 2.0], start=1):
        rest.add(k * 0.5, depth)
    assert later == rest.value(2.2) != whole
    assert velocity.value(2.2) == later
