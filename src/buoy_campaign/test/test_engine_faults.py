"""Faults striking in several phases: each ends in the abort of its cause, surfaced in time."""
import math

from buoy_campaign.engine import FaultSpec, RunSpec
import pytest

# (mission, fault, expected cause, surface within s of the abort): the scenarios' verdicts
# (buoy_bringup/scenarios), and the same faults in other phases of the demo mission.
CASES = [
    ('hold_at_depth.yaml', FaultSpec('leak', 'hull', 'hold', at_depth=1.5, duration=4.0),
     'leak', 120),
    ('hold_at_depth.yaml', FaultSpec('unplug', 'depth', 'hold', at_depth=1.5, duration=8.0),
     'stale', 120),
    ('hold_at_depth.yaml', FaultSpec('freeze', 'imu', 'hold', at_depth=1.5, duration=10.0),
     'frozen', 120),
    ('hold_at_depth.yaml', FaultSpec('overload', 'wing', 'hold', at_depth=1.5, duration=4.0),
     'actuator_fault', 120),
    ('hold_at_depth.yaml', FaultSpec('stall', 'ballast', 'hold', at_depth=1.0, duration=10.0),
     'actuator_fault', 150),
    ('hold_at_depth.yaml', FaultSpec('silence', 'mission', 'hold', at_depth=1.5),
     'heartbeat_lost', 120),
    ('hold_at_depth.yaml', FaultSpec('silence', 'safety', 'hold', at_depth=1.5),
     'deadman', 120),
    ('glide_leg.yaml', FaultSpec('leak', 'hull', 'glide_dive', at_depth=5.0, duration=4.0),
     'leak', 240),
    ('tank_demo.yaml', FaultSpec('leak', 'hull', 'park', duration=4.0), 'leak', 240),
    ('tank_demo.yaml', FaultSpec('unplug', 'depth', 'glide_climb', duration=8.0), 'stale', 240),
    ('tank_demo.yaml', FaultSpec('overload', 'wing', 'mode_switch', delay=0.2, duration=4.0),
     'actuator_fault', 240),
]


@pytest.mark.parametrize('mission, fault, cause, surface_within', CASES,
                         ids=[f'{c[1].kind}-{c[1].target}-{c[1].at_phase}' for c in CASES])
def test_a_fault_aborts_with_its_cause_and_the_buoy_surfaces(
        example, flown, mission, fault, cause, surface_within):
    result = flown(RunSpec(example(mission), faults=(fault,)))
    assert result.outcome == 'aborted', result.events
    assert result.cause == cause
    struck = next(time for time, kind, _ in result.triggers if kind == 'fault')
    latched_after = result.measures['duration'] - result.measures[
        'time_to_surface_after_abort'] - struck
    assert 0.0 <= latched_after <= 10.0
    assert result.measures['time_to_surface_after_abort'] <= surface_within
    assert result.measures['first_failing_check'] == cause


def test_a_short_silence_of_a_driver_is_ridden_out(example, flown):
    fault = FaultSpec('silence', 'ballast', 'hold', at_depth=1.5, duration=2.0)
    result = flown(RunSpec(example('hold_at_depth.yaml'), faults=(fault,)))
    assert result.outcome == 'complete' and result.cause is None


def test_a_fault_whose_phase_never_comes_never_strikes(example, flown):
    fault = FaultSpec('leak', 'hull', 'glide_dive')
    result = flown(RunSpec(example('hold_at_depth.yaml'), faults=(fault,)))
    assert result.outcome == 'complete'
    assert not [t for t in result.triggers if t[1] == 'fault']
    assert math.isnan(result.measures['time_to_surface_after_abort'])


SHALLOW = """name: hold-shallow
water_depth: 10.0
limits:
  max_depth: 4.0
  mission_timeout: 3000
  stale_after: {depth: 3.0, imu: 3.0, hull: 10.0, wing: 3.0, ballast: 4.0}
  heartbeat_timeout: 6.0
segments:
  - hold: {depth: 2.0, duration: 1800, dead_band: 0.3}
"""


def test_a_flood_heavier_than_the_pump_sinks_through_max_depth_and_surfaces_after(
        tmp_path, flown):
    path = tmp_path / 'hold_shallow.yaml'        # the over_depth scenario's mission
    path.write_text(SHALLOW)
    fault = FaultSpec('flood', 'plant', 'hold', at_depth=1.5, duration=30.0, value=0.8)
    result = flown(RunSpec(str(path), faults=(fault,)))
    assert result.outcome == 'aborted' and result.cause == 'over_depth'
    assert result.measures['max_depth'] > 4.0
    assert result.measures['time_to_surface_after_abort'] <= 300


def test_a_safety_node_respawned_within_the_dead_man_timeout_takes_over(example, flown):
    fault = FaultSpec('silence', 'safety', 'hold', at_depth=1.5, duration=3.0)
    result = flown(RunSpec(example('hold_at_depth.yaml'), faults=(fault,)))
    assert result.outcome == 'complete'
    assert not [t for t in result.triggers if t[1] not in ('fault',)]


def test_a_latch_at_the_surface_is_the_missions_abort_as_in_the_graph(example, flown):
    # the buoy starts at the surface: the leak latches the supervisor there, and the mission
    # node takes the latch at its next step (its abort event) before the run ends
    fault = FaultSpec('leak', 'hull', 'self_test')
    result = flown(RunSpec(example('hold_at_depth.yaml'), faults=(fault,)))
    assert result.outcome == 'aborted' and result.cause == 'leak'
    latched = next(time for time, cause, _ in result.triggers if cause == 'leak')
    aborts = [event for event in result.events if event[2] == 'abort']
    assert len(aborts) == 1 and latched <= aborts[0][0] <= latched + 0.5
    assert 'leak' in aborts[0][3]
    assert result.measures['time_to_surface_after_abort'] == 0.0
