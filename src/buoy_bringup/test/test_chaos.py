"""Chaos runs: the seed decides the kill, and a run passes only on a safe, recorded end."""
from buoy_bringup.chaos import (CHAOS_NODES, ChaosPlan, ChaosRun, COMPLETE, counts, format_table,
                                judge_run, KILL_WINDOW, LATCHED, plan_run)
import pytest

PLAN = ChaosPlan(seed=7, node='safety', at=120.0)


def test_a_seed_always_makes_the_same_run_within_the_window():
    plans = [plan_run(seed, 500.0) for seed in range(200)]
    assert plans == [plan_run(seed, 500.0) for seed in range(200)]
    assert all(p.seed == seed for seed, p in enumerate(plans))
    assert {p.node for p in plans} == set(CHAOS_NODES)
    assert all(KILL_WINDOW[0] * 500.0 <= p.at <= KILL_WINDOW[1] * 500.0 for p in plans)
    assert len({p.at for p in plans}) > 150          # moments spread, not a few fixed ones
    assert 'recorder' not in CHAOS_NODES and 'plant' not in CHAOS_NODES
    assert plan_run(3, 100.0, nodes=('mission',)).node == 'mission'


@pytest.mark.parametrize('duration, nodes, message', [
    (0.0, CHAOS_NODES, 'mission duration must be positive'),
    (100.0, (), 'no node to kill'),
])
def test_a_plan_needs_a_duration_and_a_node(duration, nodes, message):
    with pytest.raises(ValueError, match=message):
        plan_run(1, duration, nodes=nodes)


def run(**kwargs):
    values = {'killed': True, 'phase': 'park', 'depth': 3.2, 'bag_error': '',
              'bag_mission_events': 12}
    values.update(kwargs)
    return ChaosRun(PLAN, **values)


@pytest.mark.parametrize('seen, failure', [
    (run(outcome=COMPLETE, bag_completed=True), None),
    (run(outcome=LATCHED, cause='heartbeat_lost', surface_after=40.0,
         bag_aborts=['heartbeat_lost']), None),
    (run(killed=False, outcome=COMPLETE, bag_completed=True),
     'the mission ended before the kill at 120 s'),
    (run(), 'the mission neither completed nor latched'),
    (run(outcome=LATCHED, cause='stale', bag_aborts=['stale']),
     'latched stale but never surfaced'),
    (run(outcome=COMPLETE, bag_error='no .mcap file'), 'bag: no .mcap file'),
    (run(outcome=COMPLETE, bag_completed=True, bag_mission_events=0), 'bag: no mission events'),
    (run(outcome=COMPLETE), 'bag: no mission complete event'),
    (run(outcome=LATCHED, cause='stale', surface_after=40.0, bag_aborts=['leak']),
     'bag: no abort with cause stale (aborts: leak)'),
])
def test_judge_run_passes_only_a_complete_or_a_latched_and_surfaced_mission_in_an_intact_bag(
        seen, failure):
    failures = judge_run(seen)
    assert (not failures) == (failure is None), failures
    if failure is not None:
        assert failure in failures
    line = format_table([seen]).splitlines()[2]
    assert line.startswith('7     safety') and line.endswith('FAIL' if failure else 'PASS')


def test_counts_and_the_table_add_up():
    runs = [run(outcome=COMPLETE, bag_completed=True),
            run(outcome=LATCHED, cause='stale', surface_after=30.0, bag_aborts=['stale']),
            run(outcome=LATCHED, cause='stale', surface_after=30.0, bag_aborts=['stale']),
            run(notes=['the recorder wrote 3 of the 4 mission events seen'])]
    assert counts(runs) == {'runs': 4, 'complete': 1, 'latched_surfaced': 2, 'failed': 1}
    table = format_table(runs)
    assert table.endswith('4 runs: 1 complete, 2 latched and surfaced, 1 failed')
    assert 'seed 7: the mission neither completed nor latched' in table
    assert 'seed 7: note: the recorder wrote 3 of the 4 mission events seen' in table
    assert len([line for line in table.splitlines() if line.endswith('PASS')]) == 3
