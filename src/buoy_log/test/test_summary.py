"""The mission summary read from a real bag: phases, depth, distance, yo angles, aborts, faults."""
import math

from buoy_log.reader import BagReader
from buoy_log.summary import constants, format_summary, leg_angle, summarize

START_NS = 1_000_000_000        # the bag's first message, on a simulation clock
PERIOD_NS = 100_000_000        # 10 Hz truth
DIVE_ANGLE = 35.0              # deg below the horizontal, the synthetic dive's path
CLIMB_ANGLE = 25.0


def yo_messages():
    """Return a mission: idle 1 s, self test 2 s, glide dive 20 s, glide climb 20 s, abort."""
    from buoy_msgs.msg import MissionEvent, MissionState, PlantState
    from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
    out = []
    x = z = 0.0
    phases = ([MissionState.PHASE_IDLE] * 10 + [MissionState.PHASE_SELF_TEST] * 20
              + [MissionState.PHASE_GLIDE_DIVE] * 200
              + [MissionState.PHASE_GLIDE_CLIMB] * 200 + [MissionState.PHASE_ABORT] * 10)
    for i, phase in enumerate(phases):
        t = START_NS + i * PERIOD_NS
        if phase == MissionState.PHASE_GLIDE_DIVE:
            x, z = x + 0.01, z + 0.01 * math.tan(math.radians(DIVE_ANGLE))
        elif phase == MissionState.PHASE_GLIDE_CLIMB:
            x, z = x + 0.01, z - 0.01 * math.tan(math.radians(CLIMB_ANGLE))
        out.append((t, '/plant/state', 'buoy_msgs/msg/PlantState', PlantState(x=x, z=z)))
        out.append((t, '/mission/state', 'buoy_msgs/msg/MissionState',
                    MissionState(phase=phase, mission_name='yo', depth=z)))
        if i and phase != phases[i - 1]:
            kind = (MissionEvent.KIND_ABORT if phase == MissionState.PHASE_ABORT
                    else MissionEvent.KIND_PHASE_CHANGED)
            out.append((t, '/mission/events', 'buoy_msgs/msg/MissionEvent', MissionEvent(
                kind=kind, from_phase=phases[i - 1], to_phase=phase,
                message='leak detected' if kind == MissionEvent.KIND_ABORT else '',
                cause='leak' if kind == MissionEvent.KIND_ABORT else '')))
        if i % 10 == 0:
            level = DiagnosticStatus.ERROR if i == 310 else DiagnosticStatus.OK
            out.append((t, '/diagnostics', 'diagnostic_msgs/msg/DiagnosticArray', DiagnosticArray(
                status=[DiagnosticStatus(level=level, name='hull_driver: hull')])))
    return out


def test_summary_of_a_recorded_yo(tmp_path, write_bag):
    path = tmp_path / 'yo'
    write_bag(path, yo_messages())
    reader = BagReader(path)
    summary = summarize(reader)
    assert reader.problems == []
    assert summary['mission'] == 'yo'
    phases = [p['phase'] for p in summary['phases']]
    assert phases == ['self test', 'glide dive', 'glide climb', 'abort'], 'idle before is not'
    assert [p['start'] for p in summary['phases']] == [1.0, 3.0, 23.0, 43.0]
    assert summary['phases'][1]['duration'] == 20.0
    assert summary['final_phase'] == 'abort'
    deepest = 2.0 * math.tan(math.radians(DIVE_ANGLE))
    assert math.isclose(summary['max_depth'], deepest, abs_tol=0.02)
    assert math.isclose(summary['horizontal_distance'], 4.0, abs_tol=0.02)
    (yo,) = summary['yos']
    assert math.isclose(yo['dive_angle_deg'], DIVE_ANGLE, abs_tol=0.1)
    assert math.isclose(yo['climb_angle_deg'], CLIMB_ANGLE, abs_tol=0.1)
    assert math.isclose(yo['glide_angle_deg'], (DIVE_ANGLE + CLIMB_ANGLE) / 2, abs_tol=0.1)
    assert summary['aborts'] == [{'time': 43.0, 'reason': 'leak detected', 'cause': 'leak'}]
    assert summary['driver_faults'] == {'hull_driver: hull': {'ERROR': 1}}
    table = format_summary(summary, [30.0])
    assert 'glide climb' in table and '43.0 s leak: leak detected' in table and '30.00' in table


def test_a_bag_without_a_mission_summarises_what_it_has(tmp_path, mission_messages, write_bag):
    path = tmp_path / 'plain'
    write_bag(path, [m for m in mission_messages() if m[1] != '/mission/state'])
    summary = summarize(BagReader(path))
    assert summary['mission'] == '' and summary['phases'] == [] and summary['yos'] == []
    assert summary['max_depth'] > 4.9 and summary['aborts'] == []


def test_phase_names_come_from_the_definition_text_only():
    text = ('uint8 phase\nuint8 PHASE_IDLE = 0\nuint8 PHASE_GLIDE_DIVE = 11\n' + '=' * 80
            + '\nMSG: other/Type\nuint8 PHASE_ELSEWHERE = 3\n')
    assert constants(text, 'PHASE') == {0: 'idle', 11: 'glide dive'}


def test_leg_angle_skips_the_ends_and_refuses_a_vertical_leg():
    bent = [(0.0, 0.0), (0.0, 1.0)] + [(0.1 * i, 1.0 + 0.1 * i) for i in range(20)] + [(2.0, 9.0)]
    assert math.isclose(leg_angle(bent), 45.0, abs_tol=1e-6)
    assert math.isnan(leg_angle([(0.0, 0.1 * i) for i in range(20)]))
    assert math.isnan(leg_angle([(0.0, 0.0), (1.0, 1.0)]))
