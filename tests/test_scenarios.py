"""
Every shipped fault scenario, flown on the sim graph by the runner of `./buoy scenarios`.

The scenario files (src/buoy_bringup/scenarios) are the one place the closed-loop fault
cases are defined: leak, depth sensor unplugged, IMU frozen, servo overload, pump stall, a
driver process killed, the mission node SIGKILLed, over-depth, faults in every phase of a
deep dive (descent, park, glide dive, inflection, glide climb, ascent), and the safety
supervisor SIGKILLed in a glide dive with respawn on and (on a graph of its own) off. The
runner starts the `sim` graph (plant, the real drivers over ptys, safety, mission, recorder)
on simulation time at SPEED, strikes each fault mid-mission, and passes a scenario only if
its outcome came in time and the bag shows it: the abort latched with the expected cause and
the buoy surfaced; the mission completed (supervisor respawned); or, with no supervisor left,
the drivers' dead-man tripped and the buoy surfaced.
"""
import json
import sys

from buoy_bringup.scenario_runner import DEFAULT_SPEED
import pytest

SPEED = DEFAULT_SPEED   # the runner's own default
WAIT = 3000.0    # wall s for the whole run on a loaded 2-core machine
CAUSES = {'leak', 'stale', 'frozen', 'actuator_fault', 'heartbeat_lost', 'over_depth'}
PHASES = {'descent', 'park', 'glide_dive', 'inflect', 'glide_climb', 'ascent'}


@pytest.mark.slow
@pytest.mark.timeout(WAIT + 120)
def test_every_scenario_ends_as_expected_and_its_bag_shows_it(
        processes, wait_until, tmp_path):
    out = tmp_path / 'run'
    runner = processes.start([sys.executable, '-m', 'buoy_bringup.scenario_runner',
                              '--speed', str(SPEED), '--out', str(out)], name='scenarios')
    assert wait_until(lambda: runner.poll() is not None, timeout=WAIT), \
        processes.output(runner)[-6000:]
    output = processes.output(runner)
    assert runner.returncode == 0, output[-6000:]
    report = json.loads((out / 'results.json').read_text())
    scenarios = report['scenarios']
    assert len(scenarios) >= 17 and all(s['passed'] for s in scenarios), output[-6000:]
    latching = [s for s in scenarios if s['expected_cause']]
    assert {s['expected_cause'] for s in latching} == CAUSES
    assert {s['strike'].split(', ')[0].removeprefix('in ') for s in latching} >= PHASES
    kills = {s['fault'] for s in scenarios if s['fault'].startswith('SIGKILL')}
    assert kills == {'SIGKILL mission', 'SIGKILL ballast_driver', 'SIGKILL safety'}
    for scenario in latching:
        assert scenario['seen_cause'] == scenario['expected_cause']
        assert scenario['expected_cause'] in scenario['bag_causes']
    by_name = {s['name']: s for s in scenarios}
    respawned = by_name['safety_killed']
    assert respawned['completed_after'] is not None and respawned['seen_cause'] is None
    assert respawned['bag_completed'] and respawned['bag_causes'] == []
    alone = by_name['safety_killed_no_respawn']
    assert alone['respawn'] == {'safety': False} and alone['seen_cause'] is None
    assert alone['deadman_after'] is not None and alone['surface_after'] is not None
    assert alone['bag_deadman'] and alone['bag'] != respawned['bag']
    assert report['graph_status'] == 0 and report['error'] is None
