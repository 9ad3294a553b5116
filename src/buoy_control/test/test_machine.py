"""The mission state machine: its table and every guard (whole missions: buoy_campaign)."""
import math

from buoy_control.machine import MissionMachine, NEXT_SEGMENT, TRANSITIONS
from buoy_control.phases import ACTIVE_PHASES, Phase
import pytest

ARGO = math.pi / 2

ARGO_SEGMENT = """  - argo_profile: {park_depth: 3.0, park_time: 20, profile_depth: 6.0, cycles: 2}
"""
GLIDE_SEGMENT = """  - glide: {yos: 2, top: 2.0, bottom: 6.0, wing_angle: 30, dive_buoyancy: 0.12,
             climb_buoyancy: 0.12}
"""
HOLD_SEGMENT = """  - hold: {depth: 9.5, duration: 30}
"""


def started(mission, plan, feeder):
    machine = MissionMachine()
    feed = feeder(machine)
    assert machine.start(mission, plan) == ''
    return machine, feed


def test_every_phase_is_in_the_table_and_every_guard_is_a_method():
    reached = {t.target for t in TRANSITIONS} | {s for t in TRANSITIONS for s in t.source}
    assert set(Phase) <= reached | {NEXT_SEGMENT}
    for transition in TRANSITIONS:
        assert callable(getattr(MissionMachine, 'guard_' + transition.guard)), transition.guard


def test_phase_numbers_are_the_message_constants():
    from buoy_msgs.msg import MissionState
    for phase in Phase:
        assert getattr(MissionState, 'PHASE_' + phase.name) == phase.value


def test_self_test_waits_for_every_sensor_and_for_the_actuators(make_mission, feeder):
    mission, plan = make_mission(ARGO_SEGMENT)
    machine, feed = started(mission, plan, feeder)
    machine.step(0.0)
    assert machine.phase == Phase.SELF_TEST
    assert 'stale: depth inf s' in machine.self_test_failures(0.0)[0]
    feed.at(1.0, 0.4)
    machine.sensors.on_ballast(1.0, 0.0, 50e-6, 0, False)    # the pump kept an old target
    machine.step(1.0)
    assert machine.phase == Phase.SELF_TEST
    assert 'pump has not taken the commanded target' in machine.self_test_failures(1.0)
    events = feed.run(1.1, 2.0, lambda t: 0.4)
    assert machine.phase != Phase.SELF_TEST
    assert events[0].message.endswith('every sensor fresh, wing servo and pump answer')


def test_self_test_overtime_aborts_naming_what_failed(make_mission, feeder):
    mission, plan = make_mission(ARGO_SEGMENT)
    machine, feed = started(mission, plan, feeder)
    machine.step(0.0)
    machine.sensors.leak = True
    events = feed.run(0.1, 21.0, lambda t: 0.4)
    assert machine.phase == Phase.ABORT
    assert 'self_test overtime' in machine.abort_reason and 'leak' in machine.abort_reason
    assert events[-1].kind == 'abort' and events[-1].cause == 'phase_overtime'


def test_mode_switch_waits_for_the_servo_and_times_out_when_it_jams(make_mission, feeder):
    mission, plan = make_mission(GLIDE_SEGMENT)
    machine, feed = started(mission, plan, feeder)
    feed.run(0.0, 1.0, lambda t: 0.4, follow=False)
    assert machine.phase == Phase.MODE_SWITCH
    assert machine.command.wing_angle == pytest.approx(math.radians(30))
    feed.run(1.1, 5.0, lambda t: 0.4, follow=False)     # the wing stays at 90 deg
    assert machine.phase == Phase.MODE_SWITCH
    feed.run(5.1, 12.0, lambda t: 0.4, follow=False)
    assert machine.phase == Phase.ABORT and 'mode_switch overtime' in machine.abort_reason


def test_argo_profile_phases_in_order_with_cycles(make_mission, feeder):
    mission, plan = make_mission(ARGO_SEGMENT)
    machine, feed = started(mission, plan, feeder)
    phases = [e.to_phase for e in feed.run(0.0, 1.0, lambda t: 0.4)]

    def depth_now(t):
        return {Phase.MODE_SWITCH: 0.4, Phase.DESCENT: 3.0, Phase.PARK: 3.0,
                Phase.PROFILE_DESCENT: 6.0, Phase.ASCENT: 0.4, Phase.SURFACE: 0.4}.get(
                    machine.phase, 0.4)
    for second in range(2, 400):
        events = feed.run(second, second + 0.9, depth_now)
        phases += [e.to_phase for e in events]
        if machine.phase == Phase.COMPLETE:
            break
    cycle = [Phase.DESCENT, Phase.PARK, Phase.PROFILE_DESCENT, Phase.ASCENT, Phase.SURFACE]
    assert phases == [Phase.SELF_TEST, Phase.MODE_SWITCH] + cycle + cycle + [Phase.COMPLETE]
    assert machine.cycle == 0 and machine.segment_index == 1


def test_grounded_on_the_way_to_park_rises_and_parks_there(make_mission, feeder):
    mission, plan = make_mission(
        '  - argo_profile: {park_depth: 9.5, park_time: 10, profile_depth: 9.6}\n')
    machine, feed = started(mission, plan, feeder)
    feed.run(0.0, 2.0, lambda t: 0.4)
    assert machine.phase == Phase.DESCENT
    events = feed.run(2.1, 2.5, lambda t: 9.75)
    assert machine.phase == Phase.RECOVERY
    assert [e.kind for e in events] == ['safety_trigger', 'phase_changed']
    assert events[0].cause == 'grounded'
    assert machine.command.ballast_volume < 0 and machine.target_depth() == pytest.approx(9.25)
    feed.run(2.6, 5.0, lambda t: 9.75 - 0.2 * (t - 2.6))
    assert machine.phase == Phase.PARK and machine.target_depth() == pytest.approx(9.25)


def test_grounded_on_the_way_to_profile_depth_profiles_from_there(make_mission, feeder):
    mission, plan = make_mission(
        '  - argo_profile: {park_depth: 5.0, park_time: 5, profile_depth: 9.6}\n')
    machine, feed = started(mission, plan, feeder)
    feed.run(0.0, 1.0, lambda t: 0.4)
    feed.run(1.1, 3.0, lambda t: 5.0)
    feed.run(3.1, 10.0, lambda t: 5.0)
    assert machine.phase == Phase.PROFILE_DESCENT
    feed.run(10.1, 10.5, lambda t: 9.8)
    assert machine.phase == Phase.ASCENT


def test_inflection_flips_the_wing_only_when_the_motion_reverses(make_mission, feeder):
    mission, plan = make_mission(GLIDE_SEGMENT)
    machine, feed = started(mission, plan, feeder)
    feed.run(0.0, 2.0, lambda t: 0.4)
    assert machine.phase == Phase.GLIDE_DIVE
    feed.run(2.1, 4.0, lambda t: 5.9 + 0.01 * (t - 2.1))     # sinking near the bottom
    assert machine.phase == Phase.INFLECT
    assert machine.command.wing_angle > 0 and machine.command.ballast_volume < 0
    feed.run(4.1, 8.0, lambda t: 5.92 + 0.003 * (t - 4.1))   # still sinking, slower
    assert machine.phase == Phase.INFLECT and machine.command.wing_angle > 0
    events = feed.run(8.1, 11.0, lambda t: 5.93 - 0.02 * (t - 8.1))   # now rising
    assert machine.phase == Phase.GLIDE_CLIMB
    assert machine.command.wing_angle == pytest.approx(-math.radians(30))
    assert 'rising' in events[-1].message


def test_hold_reaches_its_depth_then_counts_its_duration(make_mission, feeder):
    mission, plan = make_mission('  - hold: {depth: 4.0, duration: 30}\n')
    machine, feed = started(mission, plan, feeder)
    feed.run(0.0, 2.0, lambda t: 0.4)
    assert machine.phase == Phase.HOLD
    feed.run(2.1, 40.0, lambda t: 2.0 + 0.01 * t)    # not there yet: the clock does not run
    assert machine.phase == Phase.HOLD and machine.command.ballast_volume > 0
    feed.run(40.1, 71.0, lambda t: 4.0)
    assert machine.phase == Phase.COMPLETE


@pytest.mark.parametrize('segment, phase', [
    (ARGO_SEGMENT, Phase.DESCENT), (GLIDE_SEGMENT, Phase.GLIDE_DIVE)])
def test_phase_overtime_aborts_a_buoy_that_does_not_sink(make_mission, feeder, segment, phase):
    mission, plan = make_mission(segment)
    machine, feed = started(mission, plan, feeder)
    feed.run(0.0, 2.0, lambda t: 0.4)
    assert machine.phase == phase
    timeout = machine.phase_timeout()
    feed.run(2.1, 2.0 + timeout + 1.0, lambda t: 0.4)
    assert machine.phase == Phase.ABORT and machine.abort_cause == 'phase_overtime'
    assert machine.command.ballast_volume == mission.vehicle.ballast_range[0]
    assert machine.command.wing_angle == pytest.approx(ARGO)


def test_mission_overtime_aborts(make_mission, feeder):
    mission, plan = make_mission('  - hold: {depth: 4.0, duration: 500, timeout: 900}\n',
                                 limits='limits: {max_depth: 9.8, mission_timeout: 600}')
    machine, feed = started(mission, plan, feeder)
    feed.run(0.0, 2.0, lambda t: 0.4)
    for second in range(2, 700, 10):     # the buoy never leaves the surface: no hold starts
        feed.run(second, second + 9.9, lambda t: 0.4)
    assert machine.phase == Phase.ABORT and machine.abort_cause == 'mission_overtime'


def test_abort_latches_until_reset_and_reset_waits_for_the_supervisor(make_mission, feeder):
    mission, plan = make_mission(ARGO_SEGMENT)
    machine, feed = started(mission, plan, feeder)
    feed.run(0.0, 2.0, lambda t: 0.4)
    assert machine.abort('operator', 'commanded') == ''
    events = feed.run(2.1, 2.1, lambda t: 0.4)
    assert machine.phase == Phase.ABORT and events[0].message.endswith('operator')
    feed.run(2.2, 600.0, lambda t: 0.4)
    assert machine.phase == Phase.ABORT
    assert 'already' not in machine.start(mission, plan) and machine.phase == Phase.ABORT
    assert machine.abort('again') != ''
    machine.safety_latched = True
    assert 'safety supervisor is latched' in machine.reset()
    machine.safety_latched = False
    assert machine.reset() == ''
    events = feed.run(600.1, 600.1, lambda t: 0.4)
    assert machine.phase == Phase.IDLE and events[0].kind == 'reset'


def test_requests_out_of_place_are_refused(make_mission, feeder):
    mission, plan = make_mission(ARGO_SEGMENT)
    machine = MissionMachine()
    assert 'no mission running' in machine.abort('x')
    assert 'nothing to reset' in machine.reset()
    assert machine.start(mission, plan) == ''
    machine.step(0.0)
    assert 'a mission is running' in machine.start(mission, plan)


def test_a_machine_that_starts_under_a_latched_supervisor_reports_its_abort_and_starts_nothing(
        make_mission, feeder):
    mission, plan = make_mission(ARGO_SEGMENT)
    machine = MissionMachine()                 # a respawned mission node: idle, no mission
    feed = feeder(machine)
    machine.safety_latch(True, 'no mission heartbeat for 3.2 s (> 3 s)', 'heartbeat_lost')
    events = feed.run(0.0, 0.0, lambda t: 4.0)
    assert machine.phase == Phase.ABORT and machine.abort_cause == 'heartbeat_lost'
    assert machine.abort_reason == 'safety supervisor: no mission heartbeat for 3.2 s (> 3 s)'
    assert [e.kind for e in events] == ['abort'] and events[0].cause == 'heartbeat_lost'
    status = machine.status(0.0)
    assert status.phase == Phase.ABORT and status.abort_cause == 'heartbeat_lost'
    assert machine.command is None             # the supervisor alone commands the ascent
    assert 'safety supervisor is latched' in machine.reset()
    machine.safety_latch(False)
    assert machine.reset() == ''
    feed.run(0.1, 0.1, lambda t: 0.3)
    assert machine.phase == Phase.IDLE
    machine.safety_latch(True, 'operator abort', 'commanded')
    feed.run(0.2, 0.2, lambda t: 0.3)
    assert machine.phase == Phase.ABORT
    machine.safety_latch(False)
    machine.reset()
    feed.run(0.3, 0.3, lambda t: 0.3)
    machine.safety_latch(True, 'operator abort', 'commanded')
    assert 'safety supervisor is latched' in machine.start(mission, plan)


def test_a_stale_depth_holds_the_machine_and_its_command_until_the_reading_returns(
        make_mission, feeder):
    mission, plan = make_mission(ARGO_SEGMENT)
    machine, feed = started(mission, plan, feeder)
    feed.run(0.0, 1.0, lambda t: 0.4)
    for second in range(2, 200):
        feed.run(second, second + 0.9, lambda t: 0.4 if machine.phase != Phase.DESCENT else 3.0)
        if machine.phase == Phase.PARK:
            break
    assert machine.phase == Phase.PARK
    held = None
    start = second + 1.0
    s = machine.sensors
    for index in range(300):                  # 30 s without depth, past park_time (20 s)
        now = start + index * 0.1
        command = held or machine.command
        s.on_imu(now)
        s.on_hull(now, 100000.0, False)
        s.on_wing(now, command.wing_angle, command.wing_angle, 0, True)
        s.on_ballast(now, command.ballast_volume, command.ballast_volume, 0, False)
        command, events = machine.step(now)
        assert events == [], f'fired at {now:.1f} s without a new depth'
        if s.age('depth', now) > mission.limits.stale_after.depth:
            held = held or command            # the last command made on a current depth
            assert command == held, f'acted at {now:.1f} s on a stale depth'
    assert held is not None
    events = feed.run(start + 30.0, start + 31.0, lambda t: 3.0)
    assert [e.to_phase for e in events] == [Phase.PROFILE_DESCENT]


def test_the_self_test_sees_a_frozen_imu_as_the_supervisor_does(make_mission, feeder):
    mission, plan = make_mission(ARGO_SEGMENT)
    machine, feed = started(mission, plan, feeder)
    s = machine.sensors
    for index in range(40):                   # 4 s of one IMU reading repeated exactly
        now = -2.0 + 0.1 * index
        command = machine.command
        s.on_depth(now, 0.4)
        s.on_imu(now, (0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0))
        s.on_hull(now, 100000.0, False)
        if command is not None:
            s.on_wing(now, command.wing_angle, command.wing_angle, 0, True)
            s.on_ballast(now, command.ballast_volume, command.ballast_volume, 0, False)
        if now >= 0.0:                        # the mission starts on an IMU frozen for 2 s
            machine.step(now)
    assert machine.phase == Phase.SELF_TEST
    assert any('imu frozen' in failure for failure in machine.self_test_failures(1.9))


@pytest.mark.parametrize('segment, phase', [
    (ARGO_SEGMENT, Phase.DESCENT), (GLIDE_SEGMENT, Phase.GLIDE_DIVE),
    ('  - hold: {depth: 4.0, duration: 30}\n', Phase.HOLD)])
def test_a_heavy_buoy_that_stops_descending_is_grounded_without_a_chart(
        make_mission, feeder, segment, phase):
    mission, plan = make_mission(segment)       # water_depth 10 m; the bottom is at 2.5 m
    machine, feed = started(mission, plan, feeder)
    feed.run(0.0, 2.0, lambda t: 0.4)
    assert machine.phase == phase
    events = feed.run(2.1, 40.0, lambda t: min(2.5, 0.4 + 0.1 * (t - 2.0)))
    grounded = [e for e in events if e.cause == 'grounded']
    assert grounded and 'heavy and not descending' in grounded[0].message
    assert machine.phase != phase and machine.phase != Phase.ABORT
