"""The actuator drivers' command guard without ROS: clipping, the supervisor rule, the dead-man."""
import math

from buoy_drivers.command_guard import (clip, CommandGuard, DeadMan, foreign_publishers,
                                        RESEND, TRIP)
import pytest


def test_clip_brings_a_target_to_the_nearest_limit_and_keeps_one_inside():
    assert clip(400e-6, -300e-6, 300e-6) == 300e-6
    assert clip(-1.0, -0.5, 0.5) == -0.5
    assert clip(0.1, -0.5, 0.5) == 0.1


def test_clip_refuses_what_cannot_be_clipped():
    with pytest.raises(ValueError, match='not finite'):
        clip(math.nan, -1.0, 1.0)
    with pytest.raises(ValueError, match='empty range'):
        clip(0.0, 1.0, -1.0)


def test_foreign_publishers_are_the_other_nodes_and_an_unknown_sender_is_one():
    assert foreign_publishers(['safety', 'safety'], 'safety') == []
    assert foreign_publishers(['safety', 'teleop', 'mission', 'teleop'], 'safety') == \
        ['mission', 'teleop']
    assert foreign_publishers([], 'safety') == ['<unknown>']
    # A respawned supervisor's publisher, matched before its node's name was discovered.
    assert foreign_publishers(['_NODE_NAME_UNKNOWN_'], 'safety') == ['<not yet discovered>']


def test_the_dead_man_trips_after_the_timeout_of_silence_while_armed():
    dead_man = DeadMan(5.0)
    assert dead_man.check(100.0) is None, 'disarmed: no dead-man'
    dead_man.status(True, 100.0)
    assert dead_man.check(104.9) is None, 'the silence counts from the arming'
    assert dead_man.check(105.0) == TRIP
    assert dead_man.tripped and dead_man.trips == 1
    assert dead_man.check(105.5) is None
    assert dead_man.check(106.0) == RESEND, 'the safe state is sent again every second'
    dead_man.command(106.2)
    assert not dead_man.tripped, 'a command ends the trip'
    assert dead_man.check(111.1) is None
    assert dead_man.check(111.2) == TRIP and dead_man.trips == 2


def test_a_command_restarts_the_silence_and_a_disarm_stops_the_dead_man():
    dead_man = DeadMan(2.0)
    dead_man.status(True, 0.0)
    dead_man.command(1.5)
    assert dead_man.check(3.0) is None and dead_man.silence(3.0) == pytest.approx(1.5)
    assert not dead_man.status(True, 3.0), 'the same status is no change'
    assert dead_man.status(False, 3.2)
    assert dead_man.check(100.0) is None and dead_man.silence(100.0) == 0.0
    dead_man.status(True, 100.0)
    assert dead_man.check(101.9) is None, 're-armed: the silence counts from the new arming'
    assert dead_man.check(102.0) == TRIP


def test_the_last_status_holds_when_the_supervisor_goes_silent():
    dead_man = DeadMan(5.0)
    dead_man.status(True, 0.0)
    dead_man.command(1.0)                 # then neither a status nor a command
    assert dead_man.check(6.0) == TRIP


def test_the_timeout_changes_live_and_must_be_positive():
    dead_man = DeadMan(5.0)
    dead_man.status(True, 0.0)
    dead_man.set_timeout(1.0)
    assert dead_man.check(1.0) == TRIP
    with pytest.raises(ValueError, match='positive'):
        dead_man.set_timeout(0.0)


def test_the_guard_admits_anyone_disarmed_and_only_the_supervisor_armed():
    guard = CommandGuard(5.0, 'safety')
    assert guard.check_publishers(['teleop']) == [], 'disarmed: every command is executed'
    guard.dead_man.status(True, 0.0)
    assert guard.check_publishers(['safety']) == []
    assert guard.check_publishers(['safety', 'teleop']) == ['teleop']
    assert guard.foreign == 1 and guard.last_foreign == 'teleop'
    values = dict(guard.values(2.0))
    assert values['commands_foreign'] == 1 and values['last_foreign_publisher'] == 'teleop'
    assert values['supervisor_armed'] is True
    assert values['deadman'] == 'watching (2.0 s of 5 s)'
    guard.dead_man.check(5.0)
    assert dict(guard.values(5.0))['deadman'] == 'tripped'
