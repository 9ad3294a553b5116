"""The mission summary read from a real bag: phases, depth, distance, yo angles, aborts, faults."""
import math

from buoy_log.reader import BagReader
from buoy_log.summary import constants, format_summary, leg_angle, steady_samples, summarize
import numpy as np

START_NS = 1_000_000_000        # the bag's first message, on a simulation clock
PERIOD_NS = 100_000_000        # 10 Hz truth
DIVE_ANGLE = 35.0              # deg below the horizontal, the synthetic dive's path
CLIMB_ANGLE = 25.0


def yo_messages(ramp=5.0, climb_steady=True):
    """
    Return a mission: idle 1 s, self test 2 s, glide dive 20 s, glide climb 20 s, abort.

    Each leg starts with a pump ramp of ``ramp`` s (ballast off its target, the speed
    growing from a tenth of the steady speed, the path steeper), then flies steady;
    ``climb_steady`` False keeps the climb's pump off its target throughout.
    """
    from buoy_msgs.msg import BallastState, MissionEvent, MissionState, PlantState
    from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
    out = []
    x = z = 0.0
    phases = ([MissionState.PHASE_IDLE] * 10 + [MissionState.PHASE_SELF_TEST] * 20
              + [MissionState.PHASE_GLIDE_DIVE] * 200
              + [MissionState.PHASE_GLIDE_CLIMB] * 200 + [MissionState.PHASE_ABORT] * 10)
    leg_start = 0
    for i, phase in enumerate(phases):
        t = START_NS + i * PERIOD_NS
        if i and phase != phases[i - 1]:
            leg_start = i
        elapsed = (i - leg_start) * PERIOD_NS * 1e-9
        gliding = phase in (MissionState.PHASE_GLIDE_DIVE, MissionState.PHASE_GLIDE_CLIMB)
        ramping = gliding and (elapsed < ramp or (
            phase == MissionState.PHASE_GLIDE_CLIMB and not climb_steady))
        forward = down = 0.0
        if gliding:
            angle = DIVE_ANGLE if phase == MissionState.PHASE_GLIDE_DIVE else CLIMB_ANGLE
            sign = 1.0 if phase == MissionState.PHASE_GLIDE_DIVE else -1.0
            share = min(1.0, 0.1 + 0.9 * elapsed / ramp) if ramp else 1.0
            path = math.radians(angle + (1.0 - share) * 40.0)   # steeper while it speeds up
            forward, down = 0.1 * share * math.cos(path), 0.1 * share * math.sin(path) * sign
        x, z = x + forward * 0.1, z + down * 0.1
        out.append((t, '/plant/state', 'buoy_msgs/msg/PlantState',
                    PlantState(x=x, z=z, u=forward, w=down)))
        out.append((t, '/ballast/state', 'buoy_msgs/msg/BallastState',
                    BallastState(volume=0.0, target_volume=1e-4 if ramping else 0.0)))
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
    truth = [m for _, topic, _, m in yo_messages() if topic == '/plant/state']
    assert math.isclose(summary['max_depth'], max(m.z for m in truth), abs_tol=0.01)
    assert math.isclose(summary['horizontal_distance'], truth[-1].x, abs_tol=0.01)
    (yo,) = summary['yos']
    assert math.isclose(yo['dive_angle_deg'], DIVE_ANGLE, abs_tol=0.01)
    assert math.isclose(yo['climb_angle_deg'], CLIMB_ANGLE, abs_tol=0.01)
    assert 13.0 <= yo['dive_steady_s'] <= 15.0     # 20 s less the 5 s ramp, less the span
    assert 'glide_angle_deg' not in yo and 'dive_model_deg' not in yo
    assert summary['aborts'] == [{'time': 43.0, 'reason': 'leak detected', 'cause': 'leak'}]
    assert summary['driver_faults'] == {'hull_driver: hull': {'ERROR': 1}}
    yo['dive_steady_model_deg'] = 30.0
    table = format_summary(summary)
    assert 'glide climb' in table and '43.0 s leak: leak detected' in table and '30.00' in table


def test_the_old_middle_of_the_leg_slope_still_holds_the_ramp(tmp_path, write_bag):
    """The bias the steady part removes: over ground, 20-80 % of the leg, the ramp counts."""
    messages = yo_messages(ramp=8.0)
    path = tmp_path / 'yo'
    write_bag(path, messages)
    (yo,) = summarize(BagReader(path))['yos']
    assert math.isclose(yo['dive_angle_deg'], DIVE_ANGLE, abs_tol=0.01)
    dive = [(m.x, m.z) for _, topic, _, m in messages[:]
            if topic == '/plant/state' and 0 < m.w][:200]
    begin, end = int(len(dive) * 0.2), int(len(dive) * 0.8)
    old = math.degrees(math.atan2(dive[end][1] - dive[begin][1], dive[end][0] - dive[begin][0]))
    assert old > DIVE_ANGLE + 1.0


def test_a_leg_without_a_steady_part_says_so(tmp_path, write_bag):
    path = tmp_path / 'yo'
    write_bag(path, yo_messages(climb_steady=False))
    summary = summarize(BagReader(path))
    (yo,) = summary['yos']
    assert yo['climb_angle_deg'] is None and yo['climb_steady_s'] == 0.0
    assert math.isclose(yo['dive_angle_deg'], DIVE_ANGLE, abs_tol=0.01)
    assert 'no steady part' in format_summary(summary)


def test_the_model_is_flown_through_each_leg_and_measured_the_same_way(tmp_path, write_bag):
    path = tmp_path / 'yo'
    write_bag(path, yo_messages())
    flights = []

    def drifting_model(state, wing_angles, ballast_volumes, dt):
        """Keep the start's speed through the water, its direction turned by 1 deg."""
        flights.append((state.copy(), len(wing_angles), dt))
        history = np.tile(state, (len(wing_angles), 1))
        speed, angle = math.hypot(state[3], state[4]), math.atan2(state[4], state[3])
        turned = angle + math.copysign(math.radians(1.0), angle)
        history[:, 3], history[:, 4] = speed * math.cos(turned), speed * math.sin(turned)
        return history
    (yo,) = summarize(BagReader(path), drifting_model)['yos']
    assert len(flights) == 2 and all(dt == 0.05 for _, _, dt in flights)
    assert 380 <= flights[0][1] <= 400          # 20 s of leg at 0.05 s
    # The model starts from the leg's first state (the ramp's slow, steep start): its
    # angle is that start turned by 1 deg, measured on the same steady samples.
    start_angle = math.degrees(math.atan2(flights[0][0][4], flights[0][0][3]))
    assert math.isclose(yo['dive_model_deg'], start_angle + 1.0, abs_tol=1e-6)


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


def test_a_steady_part_shorter_than_the_minimum_is_none():
    times = np.arange(0.0, 20.0, 0.1)
    forward, heave = np.full(times.size, 0.1), np.full(times.size, 0.05)
    steady = steady_samples(times, heave, np.ones(times.size, bool), times > 16.0)
    assert math.isnan(leg_angle(times, forward, heave, steady)[0])
    steady = steady_samples(times, heave, np.ones(times.size, bool), times > 10.0)
    assert math.isclose(leg_angle(times, forward, heave, steady)[0],
                        math.degrees(math.atan2(0.05, 0.1)))
