"""Scenario files: the shipped ones load, bad ones name file, line and key; pass/fail logic."""
import pathlib

from buoy_bringup.scenario import (BagOutcomes, Expect, Fault, format_table, judge,
                                   load_scenario, load_scenario_file, load_scenarios,
                                   Observation, read_outcomes, Scenario, ScenarioError, Strike)
from buoy_bringup.scenario_runner import time_ranges
from buoy_control.phases import Phase
from buoy_control.safety import FROZEN, HEARTBEAT_LOST, LEAK, OVER_DEPTH, STALE
from buoy_log.interfaces import DefinitionStore
from buoy_log.metadata import TopicInfo
from buoy_log.qos import QosProfile
from buoy_log.reader import BagError
from buoy_log.writer import BagWriter, WriterOptions
import pytest

PACKAGE = pathlib.Path(__file__).resolve().parents[1]
SHIPPED = PACKAGE / 'scenarios'
MISSIONS = PACKAGE.parent / 'buoy_control' / 'missions'
EVENT = 'buoy_msgs/msg/MissionEvent'
DIAGNOSTICS = 'diagnostic_msgs/msg/DiagnosticArray'
NODES = {'depth_driver', 'imu_driver', 'hull_driver', 'wing_driver', 'ballast_driver',
         'safety', 'mission', 'recorder'}
HOLD = """name: hold
water_depth: 10.0
limits: {max_depth: 9.0, mission_timeout: 3000}
segments:
  - hold: {depth: 2.0, duration: 100}
"""


def load(text, **kwargs):
    kwargs.setdefault('killable', NODES)
    return load_scenario(text, 'bad.yaml', **kwargs)


def problems(text):
    with pytest.raises(ScenarioError) as error:
        load(text)
    return str(error.value).splitlines()


def test_the_shipped_scenarios_load_and_cover_every_fault_of_the_issue():
    scenarios = load_scenarios(SHIPPED, mission_dirs=[MISSIONS], killable=NODES)
    outcomes = {s.name: s.expect.describe() for s in scenarios}
    assert outcomes == {'leak': LEAK, 'depth_unplugged': STALE, 'imu_frozen': FROZEN,
                        'servo_overload': 'actuator_fault', 'pump_stall': 'actuator_fault',
                        'driver_killed': STALE, 'mission_killed': HEARTBEAT_LOST,
                        'over_depth': OVER_DEPTH, 'glide_dive_leak': LEAK,
                        'wide_ballast_range': LEAK, 'descent_leak': LEAK,
                        'park_imu_frozen': FROZEN, 'inflection_leak': LEAK,
                        'glide_climb_imu_frozen': FROZEN, 'ascent_leak': LEAK,
                        'safety_killed': 'complete',
                        'safety_killed_no_respawn': 'surfaced +deadman'}
    # Beyond the shallow hold: a fault in every phase of a dive, deep.
    beyond = {s.strike.phase: s.strike.depth for s in scenarios if s.strike.phase != Phase.HOLD}
    assert set(beyond) == {Phase.DESCENT, Phase.PARK, Phase.GLIDE_DIVE, Phase.INFLECT,
                           Phase.GLIDE_CLIMB, Phase.ASCENT}
    assert all(depth >= 1.5 for depth in beyond.values()), beyond
    by_name = {s.name: s for s in scenarios}
    assert by_name['safety_killed'].fault == Fault(kill='safety')
    assert not by_name['safety_killed'].own_graph
    assert by_name['safety_killed_no_respawn'].respawn == (('safety', False),)
    assert by_name['safety_killed_no_respawn'].own_graph
    assert by_name['mission_killed'].fault == Fault(kill='mission')
    assert by_name['over_depth'].fault == Fault('plant', 'flood', 30.0, 0.8)
    assert by_name['over_depth'].mission_name == 'hold-shallow'        # inline
    assert by_name['leak'].mission_name == 'hold-at-depth'             # a shipped file
    assert by_name['leak'].strike == Strike(phase=Phase.HOLD, depth=1.5)
    assert by_name['glide_dive_leak'].strike.phase == Phase.GLIDE_DIVE
    assert [s.name for s in load_scenarios(SHIPPED, ['over_depth', 'leak'],
                                           mission_dirs=[MISSIONS])] == ['over_depth', 'leak']


def test_every_problem_is_reported_at_once_with_line_and_key():
    lines = problems("""name: bad
mission: {name: m, water_depth: 10.0, limits: {max_depth: 12.0, mission_timeout: 10},
          segments: [hold: {depth: 2.0, duration: 5}]}
strike: {phase: sinking, depth: -1, when: 3}
fault: {device: hull, fault: freeze, duration: forever}
expect: {cause: gremlins, latch_within: 0}
colour: red
""")
    expected = [
        'bad.yaml:2: mission.limits.max_depth: 12 m is deeper than the water',
        'bad.yaml:4: strike.depth: -1 m is outside 0..12000 m',
        "bad.yaml:4: strike.phase: 'sinking' is not one of: descent, park",
        'bad.yaml:4: strike.when: unknown key (allowed: after, phase, depth, timeout)',
        "bad.yaml:5: fault.duration: must be a number (s), got 'forever'",
        "bad.yaml:5: fault.fault: 'freeze' is not one of: corrupt_checksum, garbage, leak,",
        "bad.yaml:6: expect.cause: 'gremlins' is not one of: over_depth,",
        'bad.yaml:6: expect.latch_within: 0 s is outside 0.1..100000 s',
        'bad.yaml:7: colour: unknown key (allowed: name, description, mission, strike, fault, '
        'expect, graph_overrides)',
    ]
    assert len(lines) >= len(expected), lines
    for prefix in expected:
        assert any(line.startswith(prefix) for line in lines), (prefix, lines)


@pytest.mark.parametrize('text, message', [
    ('', 'bad.yaml:1: (file): empty file: a scenario needs mission, strike, fault, expect'),
    ('mission: [a\n', 'bad.yaml:2: (file): not valid YAML'),
    ('- a\n', 'bad.yaml:1: (file): must be a mapping'),
    ('name: x\n', 'bad.yaml:1: mission: missing (required)'),
    ('mission: none.yaml\nstrike: {{after: 1}}\nfault: {{kill: mission}}\n'
     'expect: {cause: stale}\n', "bad.yaml:1: mission: no mission file 'none.yaml'"),
    ('mission: [1, 2]\n', 'bad.yaml:1: mission: must be a non-empty string'),
    ('mission:\n  name: m\n  water_depth: 10.0\n', 'bad.yaml:2: mission.limits: missing'),
    ('strike: {timeout: 5}\n', 'bad.yaml:1: strike: needs at least one of after, phase, depth'),
    ('fault: {kill: plant}\n', "bad.yaml:1: fault.kill: 'plant' is not one of: ballast_driver"),
    ('fault: {kill: mission, device: hull}\n', 'bad.yaml:1: fault.kill: a kill takes no device'),
    ('fault: {duration: 3}\n', 'bad.yaml:1: fault.device: missing (required, or give kill'),
    ('fault: {device: sonar, fault: leak}\n', "bad.yaml:1: fault.device: 'sonar' is not one of"),
    ('fault: {device: plant, fault: leak}\n', "bad.yaml:1: fault.fault: 'leak' is not one of: "
     'flood'),
    ('expect: {latch_within: 5}\n', 'bad.yaml:1: expect.cause: missing (required, or give '
     'complete: true or deadman: true)'),
    ('expect: {deadman: false}\n', 'bad.yaml:1: expect.cause: missing (required'),
    ('expect: {cause: leak, complete: true}\n', 'bad.yaml:1: expect.complete: a mission that '
     'completes latches no cause'),
    ('expect: {deadman: yes please}\n', 'bad.yaml:1: expect.deadman: must be true or false, '
     "got 'yes please'"),
    ('graph_overrides: {respawn: {safety: false}, nodes: 3}\n', 'bad.yaml:1: '
     'graph_overrides.nodes: unknown key (allowed: respawn)'),
    ('graph_overrides: {}\n', 'bad.yaml:1: graph_overrides.respawn: missing'),
    ('graph_overrides: {respawn: [safety]}\n', 'bad.yaml:1: graph_overrides.respawn: must be a '
     'non-empty mapping'),
    ('graph_overrides:\n  respawn: {plant: false}\n', 'bad.yaml:2: '
     "graph_overrides.respawn.plant: no node 'plant' that may respawn (there are: "
     'ballast_driver'),
    ('graph_overrides:\n  respawn: {safety: 0}\n', 'bad.yaml:2: graph_overrides.respawn.safety: '
     'must be true or false, got 0'),
    ('expect: {cause: stale, cause: leak}\n', 'bad.yaml:1: expect.cause: duplicate key'),
    ('name: 3\n', 'bad.yaml:1: name: must be a non-empty string, got 3'),
])
def test_bad_scenario_files_name_the_problem(text, message):
    lines = problems(text)
    assert any(line.startswith(message) for line in lines), lines


def test_a_mission_beside_the_scenario_is_found_and_a_missing_file_named(tmp_path):
    (tmp_path / 'missions').mkdir()
    (tmp_path / 'missions' / 'hold.yaml').write_text(HOLD)
    path = tmp_path / 'hold_leak.yaml'
    path.write_text('mission: missions/hold.yaml\nstrike: {after: 10}\n'
                    'fault: {device: hull, fault: leak}\nexpect: {cause: leak}\n')
    scenario = load_scenario_file(path)
    assert scenario.name == 'hold_leak' and scenario.mission_yaml == HOLD
    assert scenario.expect == Expect(LEAK, 30.0, 300.0, 0.4)
    assert scenario.strike == Strike(after=10.0)
    with pytest.raises(ScenarioError, match='missing.yaml:1: .file.: cannot read'):
        load_scenario_file(tmp_path / 'missing.yaml')
    (tmp_path / 'copy.yaml').write_text(path.read_text().replace('mission:', 'name: hold_leak\n'
                                                                 'mission:'))
    with pytest.raises(ValueError, match="scenario name 'hold_leak' in both"):
        load_scenarios(tmp_path)
    with pytest.raises(ValueError, match="no scenario 'nope'"):
        load_scenarios(SHIPPED, ['nope'], mission_dirs=[MISSIONS])


def test_strike_conditions_must_all_hold():
    strike = Strike(after=5.0, phase=Phase.HOLD, depth=1.5)
    assert strike.holds(6.0, Phase.HOLD, 1.6)
    assert not strike.holds(4.0, Phase.HOLD, 1.6)
    assert not strike.holds(6.0, Phase.DESCENT, 1.6)
    assert not strike.holds(6.0, Phase.HOLD, 1.4)
    assert not strike.holds(6.0, Phase.HOLD, None)
    assert Strike(phase=Phase.HOLD).holds(0.0, Phase.HOLD, None)
    assert strike.describe() == '5 s in, in hold, at 1.5 m'


SCENARIO = Scenario('leak', '', HOLD, 'hold', Strike(depth=1.5), Fault('hull', 'leak', 4.0),
                    Expect(LEAK, latch_within=10.0, surface_within=100.0))


@pytest.mark.parametrize('seen, failure', [
    (Observation(struck=True, cause=LEAK, latch_after=1.5, surface_after=20.0,
                 bag_causes=[LEAK]), None),
    (Observation(early_cause=STALE, bag_causes=[STALE]), 'aborted (stale) before the fault'),
    (Observation(bag_causes=[]), 'the strike conditions (at 1.5 m) never came within 600 s'),
    (Observation(struck=True, bag_causes=[]), 'no abort latched within 10 s of the fault'),
    (Observation(struck=True, cause=STALE, latch_after=1.0, surface_after=20.0,
                 bag_causes=[STALE]), 'latched stale, expected leak'),
    (Observation(struck=True, cause=LEAK, latch_after=12.0, surface_after=20.0,
                 bag_causes=[LEAK]), 'latched after 12.0 s > 10 s'),
    (Observation(struck=True, cause=LEAK, latch_after=1.0, bag_causes=[LEAK]),
     'not at the surface (< 0.4 m) within 100 s of the latch'),
    (Observation(struck=True, cause=LEAK, latch_after=1.0, surface_after=101.0,
                 bag_causes=[LEAK]), 'surfaced after 101.0 s > 100 s'),
    (Observation(struck=True, cause=LEAK, latch_after=1.0, surface_after=20.0,
                 bag_causes=['stale']), 'bag: no abort with cause leak'),
    (Observation(struck=True, cause=LEAK, latch_after=1.0, surface_after=20.0),
     'bag: not read'),
    (Observation(struck=True, cause=LEAK, latch_after=1.0, surface_after=20.0,
                 bag_error='no .mcap file'), 'bag: no .mcap file'),
])
def test_judge_passes_only_the_expected_outcome(seen, failure):
    verdict = judge(SCENARIO, seen)
    assert verdict.passed == (failure is None)
    if failure is not None:
        assert any(f.startswith(failure) for f in verdict.failures), verdict.failures
    table = format_table([(SCENARIO, seen, verdict)])
    assert ('PASS' if failure is None else 'FAIL') in table.splitlines()[2]
    assert table.endswith(f'{int(verdict.passed)} of 1 scenarios passed')


COMPLETES = Scenario('safety_killed', '', HOLD, 'hold', Strike(depth=1.5), Fault(kill='safety'),
                     Expect('', complete=True, complete_within=200.0))
SURFACES = Scenario('safety_killed_no_respawn', '', HOLD, 'hold', Strike(depth=1.5),
                    Fault(kill='safety'), Expect('', surface_within=100.0, deadman=True),
                    respawn=(('safety', False),))


@pytest.mark.parametrize('scenario, seen, failure', [
    (COMPLETES, Observation(struck=True, completed_after=150.0, bag_causes=[],
                            bag_completed=True), None),
    (COMPLETES, Observation(struck=True, completed_after=150.0, deadman_after=6.0,
                            bag_causes=[], bag_completed=True), None),
    (COMPLETES, Observation(struck=True, bag_causes=[]),
     'the mission did not complete within 200 s of the fault'),
    (COMPLETES, Observation(struck=True, completed_after=201.0, bag_causes=[],
                            bag_completed=True), 'completed after 201.0 s > 200 s'),
    (COMPLETES, Observation(struck=True, cause='stuck', latch_after=10.0, bag_causes=['stuck']),
     'latched stuck, expected the mission to complete'),
    (COMPLETES, Observation(struck=True, completed_after=150.0, bag_causes=[]),
     'bag: no mission complete event in its time range'),
    (COMPLETES, Observation(struck=True, completed_after=150.0, bag_causes=['stuck'],
                            bag_completed=True), 'bag: aborts (stuck) in its time range'),
    (SURFACES, Observation(struck=True, surface_after=60.0, deadman_after=5.1, bag_causes=[],
                           bag_deadman=['ballast_driver', 'wing_driver']), None),
    (SURFACES, Observation(struck=True, deadman_after=5.1, bag_causes=[],
                           bag_deadman=['wing_driver']),
     'not at the surface (< 0.4 m) within 100 s of the fault'),
    (SURFACES, Observation(struck=True, surface_after=101.0, deadman_after=5.1, bag_causes=[],
                           bag_deadman=['wing_driver']), 'surfaced after 101.0 s > 100 s'),
    (SURFACES, Observation(struck=True, surface_after=60.0, bag_causes=[],
                           bag_deadman=['wing_driver']),
     'no dead-man trip of wing_driver or ballast_driver after the fault'),
    (SURFACES, Observation(struck=True, surface_after=60.0, deadman_after=5.1, bag_causes=[]),
     'bag: no dead-man trip in its time range'),
    (SURFACES, Observation(surface_after=60.0, bag_causes=[]),
     'the strike conditions (at 1.5 m) never came'),
])
def test_judge_passes_a_completion_or_a_dead_man_surfacing_only_as_expected(
        scenario, seen, failure):
    verdict = judge(scenario, seen)
    assert verdict.passed == (failure is None), verdict.failures
    if failure is not None:
        assert any(f.startswith(failure) for f in verdict.failures), verdict.failures
    row = format_table([(scenario, seen, verdict)]).splitlines()[2]
    assert f'{scenario.name}  {scenario.expect.describe()}  ' in row
    assert row.endswith('PASS' if failure is None else 'FAIL')


def driver_status(name, trips):
    from diagnostic_msgs.msg import DiagnosticStatus, KeyValue
    return DiagnosticStatus(name=f'{name}: {name.split("_")[0]}', values=[
        KeyValue(key='deadman', value='tripped' if trips else 'off'),
        KeyValue(key='deadman_trips', value=str(trips))])


def test_read_outcomes_reads_aborts_completions_and_dead_man_trips(tmp_path):
    from buoy_msgs.msg import MissionEvent
    from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
    from rclpy.serialization import serialize_message

    store = DefinitionStore()
    writer = BagWriter(tmp_path / 'bag', WriterOptions(fsync=False))
    for topic in ('/safety/events', '/mission/events'):
        writer.add_topic(TopicInfo(topic, EVENT, [QosProfile()]), store.definition(EVENT))
    writer.add_topic(TopicInfo('/diagnostics', DIAGNOSTICS, [QosProfile()]),
                     store.definition(DIAGNOSTICS))
    for seconds, topic, kind, cause in [
            (1.0, '/safety/events', MissionEvent.KIND_SAFETY_TRIGGER, LEAK),
            (1.5, '/safety/events', MissionEvent.KIND_ABORT, LEAK),
            (2.0, '/mission/events', MissionEvent.KIND_ABORT, 'mission'),
            (5.0, '/mission/events', MissionEvent.KIND_MISSION_COMPLETE, ''),
            (9.0, '/safety/events', MissionEvent.KIND_ABORT, STALE)]:
        message = MissionEvent(kind=kind, cause=cause, message=f'{cause}!')
        writer.write(topic, serialize_message(message), int(seconds * 1e9))
    # The wing driver trips at 3 s (0 -> 1), stays tripped, trips again at 7 s; the ballast
    # driver starts at 1 (a trip before the bag began counts when it is first seen).
    for seconds, statuses in [
            (2.0, [driver_status('wing_driver', 0), DiagnosticStatus(name='safety: armed')]),
            (3.0, [driver_status('wing_driver', 1), driver_status('depth_driver', 4)]),
            (4.0, [driver_status('wing_driver', 1)]),
            (6.0, [driver_status('ballast_driver', 1)]),
            (7.0, [driver_status('wing_driver', 2), driver_status('ballast_driver', 1)])]:
        writer.write('/diagnostics', serialize_message(DiagnosticArray(status=statuses)),
                     int(seconds * 1e9))
    writer.close()
    assert read_outcomes(tmp_path / 'bag') == BagOutcomes(
        aborts=[(1.5, LEAK), (9.0, STALE)], completions=[5.0], mission_events=2,
        deadman_trips=[(3.0, 'wing_driver'), (6.0, 'ballast_driver'), (7.0, 'wing_driver')])
    with pytest.raises(BagError, match='no such bag'):
        read_outcomes(tmp_path / 'nothing')
    (tmp_path / 'empty').mkdir()
    with pytest.raises(BagError, match='no .mcap file'):
        read_outcomes(tmp_path / 'empty')


def test_read_outcomes_needs_both_event_topics(tmp_path):
    writer = BagWriter(tmp_path / 'bag', WriterOptions(fsync=False))
    writer.add_topic(TopicInfo('/safety/events', EVENT, [QosProfile()]),
                     DefinitionStore().definition(EVENT))
    writer.close()
    with pytest.raises(BagError, match='no /mission/events topic'):
        read_outcomes(tmp_path / 'bag')


def test_each_scenario_owns_its_time_range_and_the_first_its_graphs_start_up():
    # A dead-man trip logged while a graph of its own started was outside the old range,
    # which began at the scenario's own start.
    assert time_ranges([5.0], 90.0) == [(0.0, 90.0)]
    assert time_ranges([5.0, 40.0, 70.0], 90.0) == [(0.0, 40.0), (40.0, 70.0), (70.0, 90.0)]
