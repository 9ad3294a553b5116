"""The shipped missions flown on the engine: the machine's behaviour against the plant."""
from buoy_campaign.engine import RunSpec
from buoy_control.mission import load_mission_file
from buoy_control.phases import Phase
import numpy as np


def mission_run(name, example, flown):
    path = example(name)
    return load_mission_file(path), flown(RunSpec(path, keep_trajectory=True))


def phases_of(result):
    order = []
    for _, _, target, _ in result.events:
        if not order or order[-1] != target:
            order.append(target)
    return order


def test_argo_cycle_against_the_plant_holds_park_in_its_dead_band(example, flown):
    mission, result = mission_run('argo_cycle.yaml', example, flown)
    assert phases_of(result) == ['self_test', 'mode_switch', 'descent', 'park',
                                 'profile_descent', 'ascent', 'surface', 'complete']
    assert result.outcome == 'complete' and result.cause is None
    segment = mission.segments[0].values
    track = result.trajectory
    park = track['phase'] == int(Phase.PARK)
    times, depths = track['time'][park], track['depth'][park]
    settled = times[np.argmax(np.abs(depths - segment.park_depth) <= 0.1)]
    late = depths[times > settled + 20.0]
    assert late.size and np.max(np.abs(late - segment.park_depth)) <= segment.park_dead_band
    assert segment.profile_depth - 0.5 < track['depth'].max() < mission.limits.max_depth
    assert result.measures['park_max'] <= segment.park_dead_band + 0.5
    assert not result.triggers


def test_glide_leg_against_the_plant_advances_x_through_every_yo(example, flown):
    mission, result = mission_run('glide_leg.yaml', example, flown)
    track = result.trajectory
    glide = np.isin(track['phase'], [int(Phase.GLIDE_DIVE), int(Phase.INFLECT),
                                     int(Phase.GLIDE_CLIMB)])
    x, depth, phase = track['x'][glide], track['depth'][glide], track['phase'][glide]
    first_inflection = np.argmax(phase == int(Phase.INFLECT))
    targets = [target for _, _, target, _ in result.events]
    assert targets.count('inflect') == 5 and targets[-1] == 'complete'
    backwards = np.max(x[:-1] - x[1:])
    assert backwards < 0.01, f'the buoy flew backwards {backwards:.3f} m in one sample'
    v = mission.segments[0].values
    assert depth[first_inflection:].min() > v.top - 0.6
    assert depth.max() < v.bottom + 0.6
    assert x[-1] - x[0] > 3 * 5.0
    assert result.measures['yos'] == v.yos
    assert 10.0 < result.measures['glide_angle'] < 80.0
    assert not result.triggers


def test_demo_mission_against_the_plant_switches_modes_and_completes(example, flown):
    _, result = mission_run('tank_demo.yaml', example, flown)
    sources = [source for _, source, _, _ in result.events]
    assert sources.count('mode_switch') == 3 and result.events[-1][2] == 'complete'
    assert result.outcome == 'complete' and not result.triggers
    assert result.trajectory['phase'][-1] not in (int(Phase.ABORT),)
    assert result.measures['yos'] == 3.0 and result.measures['distance'] > 10.0
