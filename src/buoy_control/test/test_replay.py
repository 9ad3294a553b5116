"""Replay's logic: operator commands read back from events, and the comparison of two runs."""
import dataclasses

from buoy_control.phases import Phase
from buoy_control.replay import (compare, default_tolerance, kind_name, KIND_NAMES, lateness,
                                 MISSION, operator_commands, ReplayError, SAFETY, stall,
                                 Transition, transition_of)
from buoy_msgs.msg import MissionEvent
import pytest

P = Phase
K = MissionEvent
PLAN = 'name: tank-demo\nwater_depth: 10.0\n'


def mission(time, kind, source, target, message='', cause=''):
    """Return a mission-stream Transition."""
    return Transition(MISSION, time, kind, int(source), int(target), cause, message)


def safety(time, kind, source, target, message='', cause=''):
    """Return a safety-stream Transition."""
    return Transition(SAFETY, time, kind, int(source), int(target), cause, message)


RUN = [
    mission(10.0, K.KIND_MISSION_STARTED, P.IDLE, P.SELF_TEST, "mission 'tank-demo' started"),
    mission(10.6, K.KIND_PHASE_CHANGED, P.SELF_TEST, P.MODE_SWITCH, 'self-test passed'),
    mission(11.2, K.KIND_MODE_SWITCHED, P.MODE_SWITCH, P.DESCENT, 'wing at 90.0 deg'),
    mission(60.3, K.KIND_PHASE_CHANGED, P.DESCENT, P.PARK, '3.82 m'),
    safety(90.0, K.KIND_ABORT, P.PARK, P.ABORT, 'abort latched: leak detected', 'leak'),
    mission(90.1, K.KIND_ABORT, P.PARK, P.ABORT,
            'park -> abort: safety supervisor: leak detected', 'leak'),
]


def shifted(transitions, seconds):
    """Return the transitions ``seconds`` later."""
    return [dataclasses.replace(t, time=t.time + seconds) for t in transitions]


def test_kind_names_follow_the_message_numbering():
    constants = {name[len('KIND_'):].lower(): value for name, value in vars(K).items()
                 if name.startswith('KIND_')}
    assert {name: KIND_NAMES.index(name) for name in KIND_NAMES} == constants
    assert kind_name(K.KIND_INFLECTION) == 'inflection'
    assert kind_name(200) == 'kind 200'


def test_a_mission_event_message_becomes_a_transition_on_its_stamp():
    event = MissionEvent(kind=K.KIND_PHASE_CHANGED, from_phase=int(P.DESCENT),
                         to_phase=int(P.PARK), message='3.82 m', cause='')
    event.header.stamp.sec, event.header.stamp.nanosec = 1234, 500_000_000
    transition = transition_of(MISSION, event)
    assert transition == mission(1234.5, K.KIND_PHASE_CHANGED, P.DESCENT, P.PARK, '3.82 m')
    assert transition.describe(1200.0) == 't=34.50 s mission phase_changed descent -> park: 3.82 m'


def test_the_same_run_within_the_tolerance_is_the_same():
    result = compare(RUN, shifted(RUN, 0.15), tolerance=0.2)
    assert result.same
    assert result.matched == {MISSION: 5, SAFETY: 1}
    assert result.largest_offset == pytest.approx(0.15)
    assert result.ignored == 0


def test_messages_are_not_compared():
    replayed = [dataclasses.replace(t, message=t.message.replace('3.82', '3.83')) for t in RUN]
    assert compare(RUN, replayed, tolerance=0.2).same


def test_a_transition_too_late_is_a_divergence_naming_the_offset():
    replayed = RUN[:3] + shifted(RUN[3:4], 0.5) + RUN[4:]
    divergence = compare(RUN, replayed, tolerance=0.2).divergence
    assert (divergence.stream, divergence.index) == (MISSION, 3)
    assert divergence.reason == '+0.50 s apart (tolerance 0.2 s)'
    assert divergence.time == pytest.approx(60.3)
    report = divergence.describe(origin=10.0)
    assert report.splitlines() == [
        'first divergence at t=50.30 s, mission event #4: +0.50 s apart (tolerance 0.2 s)',
        '  recorded: t=50.30 s mission phase_changed descent -> park: 3.82 m',
        '  replayed: t=50.80 s mission phase_changed descent -> park: 3.82 m']


def test_another_cause_or_phase_is_a_different_transition():
    replayed = list(RUN)
    replayed[4] = dataclasses.replace(RUN[4], cause='over_depth')
    divergence = compare(RUN, replayed, tolerance=0.2).divergence
    assert (divergence.stream, divergence.index, divergence.reason) == (
        SAFETY, 0, 'different transition')
    replayed = list(RUN)
    replayed[3] = dataclasses.replace(RUN[3], to_phase=int(P.HOLD))
    assert compare(RUN, replayed, tolerance=0.2).divergence.recorded == RUN[3]


def test_the_earliest_difference_of_the_two_streams_is_reported():
    replayed = list(RUN)
    replayed[4] = dataclasses.replace(RUN[4], cause='stale')       # safety, t=90
    replayed[3] = dataclasses.replace(RUN[3], time=61.0)           # mission, t=60.3
    divergence = compare(RUN, replayed, tolerance=0.2).divergence
    assert (divergence.stream, divergence.index) == (MISSION, 3)


def test_a_dropped_transition_and_an_extra_one_diverge():
    dropped = compare(RUN, RUN[:2] + RUN[3:], tolerance=0.2).divergence
    assert (dropped.index, dropped.recorded, dropped.replayed) == (2, RUN[2], RUN[3])
    missing = compare(RUN, RUN[:-1], tolerance=0.2).divergence
    assert (missing.reason, missing.recorded, missing.replayed) == ('not replayed', RUN[-1], None)
    extra = mission(95.0, K.KIND_RESET, P.ABORT, P.IDLE)
    divergence = compare(RUN, RUN + [extra], tolerance=0.2).divergence
    assert (divergence.reason, divergence.recorded, divergence.replayed) == (
        'extra transition', None, extra)


def test_what_happened_after_the_replay_ended_is_ignored():
    result = compare(RUN, RUN[:3], tolerance=0.2, until=60.4)
    assert result.same
    assert result.ignored == 3
    late_extra = mission(60.35, K.KIND_PHASE_CHANGED, P.DESCENT, P.PARK)
    assert compare(RUN[:3], RUN[:3] + [late_extra], tolerance=0.2, until=60.4).same
    assert not compare(RUN[:3], RUN[:3] + [late_extra], tolerance=0.2, until=61.0).same


def test_operator_commands_are_read_back_from_the_events():
    aborted = [
        mission(10.0, K.KIND_MISSION_STARTED, P.IDLE, P.SELF_TEST),
        safety(50.0, K.KIND_ABORT, P.PARK, P.ABORT, 'abort latched: tank trial over',
               'commanded'),
        mission(50.1, K.KIND_ABORT, P.PARK, P.ABORT,
                'park -> abort: safety supervisor: tank trial over', 'commanded'),
        safety(80.0, K.KIND_RESET, P.ABORT, P.IDLE, 'reset (was: tank trial over)',
               'commanded'),
        mission(80.0, K.KIND_RESET, P.ABORT, P.IDLE, 'abort -> idle: reset by the operator'),
        mission(90.0, K.KIND_MISSION_STARTED, P.IDLE, P.SELF_TEST),
        mission(95.0, K.KIND_ABORT, P.SELF_TEST, P.ABORT,
                'self_test -> abort: operator abort', 'commanded'),
    ]
    mission_events = [t for t in aborted if t.stream == MISSION]
    safety_events = [t for t in aborted if t.stream == SAFETY]
    commands = operator_commands(mission_events, safety_events, [PLAN, 'name: second\n'])
    assert [(c.time, c.service, c.argument) for c in commands] == [
        (10.0, 'mission/start', PLAN),
        (50.0, 'safety/abort', 'tank trial over'),
        (80.0, 'safety/reset', ''),
        (80.0, 'mission/reset', ''),
        (90.0, 'mission/start', 'name: second\n'),
        (95.0, 'mission/abort', 'operator abort')]
    assert commands[0].describe(origin=5.0) == 't=5.00 s mission/start (mission tank-demo)'


def test_a_safety_abort_is_not_an_operator_command():
    assert [c.service for c in operator_commands(RUN[:4] + RUN[5:], RUN[4:5], [PLAN])] == [
        'mission/start']


def test_a_start_without_its_mission_text_cannot_be_replayed():
    with pytest.raises(ReplayError, match=r'1 mission starts but 0 mission texts'):
        operator_commands(RUN, [], [])


def test_the_tolerance_is_two_control_periods_a_clock_step_and_the_recorded_lateness():
    assert default_tolerance(control_period=0.1, clock_step=0.05) == pytest.approx(0.25)
    assert default_tolerance(0.1, 0.05, recorded_lateness=0.3) == pytest.approx(0.55)


def test_lateness_is_the_oldest_reading_a_node_held_beyond_the_sampling_period():
    samples = [(0.1 * i, 1.0 + 0.01 * i) for i in range(50)]     # 10 Hz, all different
    at_once = [(0.1 * i + 0.05, 1.0 + 0.01 * i) for i in range(49)]
    assert lateness(samples, at_once) == 0.0
    late = list(at_once)
    late[20] = (late[20][0] + 0.4, late[20][1])       # held reading 20 until 0.45 s after it
    assert lateness(samples, late) == pytest.approx(0.35)
    assert lateness(samples, [(9.0, 7.0)]) == 0.0     # a value never sampled
    recurring = late + [(20.0, samples[3][1])]        # that depth again, long after
    assert lateness(samples, recurring) == pytest.approx(0.35)
    assert lateness([], []) == 0.0


def test_a_stall_is_the_longest_gap_between_reports_beyond_their_period():
    steady = [0.5 * i for i in range(20)]
    assert stall(steady) == 0.0
    with_transitions = sorted(steady + [3.1, 6.2])     # extra reports at two transitions
    assert stall(with_transitions) == pytest.approx(0.0, abs=1e-9)
    starved = [t for t in steady if not 4.0 < t < 6.0]     # quiet from 4.0 s to 6.0 s
    assert stall(starved) == pytest.approx(1.5)
    assert stall([1.0]) == stall([]) == 0.0
