"""
The chaos run of `./buoy chaos`: the demo mission with one node SIGKILLed, two seeds.

Seeds 19 and 20 kill the safety supervisor, in the Argo descent (about 50 s in) and in the
glide yos (about 340 s in): the supervisor respawns and takes the running mission's plan and
start, and the drivers' dead-man covers the gap. Each run starts a sim graph of its own and
must end with the mission complete, or latched and surfaced, and its bag readable with the
mission's events and the outcome in it.
"""
import json
import sys

from buoy_bringup.demo import DEFAULT_SPEED
import pytest

SPEED = DEFAULT_SPEED   # the runner's own default
SEEDS = (19, 2)     # first seed, runs
WAIT = 1500.0       # wall s for both runs on a loaded 2-core machine


@pytest.mark.slow
@pytest.mark.timeout(WAIT + 120)
def test_a_node_killed_at_random_leaves_the_mission_complete_or_surfaced_and_the_bag_intact(
        processes, wait_until, tmp_path):
    out = tmp_path / 'chaos'
    first, runs = SEEDS
    runner = processes.start([sys.executable, '-m', 'buoy_bringup.chaos_runner',
                              '--runs', str(runs), '--seed', str(first), '--speed', str(SPEED),
                              '--out', str(out)], name='chaos')
    assert wait_until(lambda: runner.poll() is not None, timeout=WAIT), \
        processes.output(runner)[-6000:]
    output = processes.output(runner)
    assert runner.returncode == 0, output[-6000:]
    report = json.loads((out / 'results.json').read_text())
    assert report['error'] is None
    assert [run['seed'] for run in report['runs']] == list(range(first, first + runs))
    assert report['counts']['runs'] == runs and report['counts']['failed'] == 0, output[-6000:]
    for run in report['runs']:
        assert run['killed'] and run['node'] == 'safety' and run['passed'], run
        assert run['outcome'] in ('complete', 'latched') and run['bag_mission_events'] > 0
        assert run['bag_completed'] if run['outcome'] == 'complete' else (
            run['cause'] in run['bag_aborts'] and run['surface_after'] is not None)
    assert f'{runs} runs: ' in output
