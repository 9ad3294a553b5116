"""The engine's contract: determinism, clear errors for bad specs, the time limit."""
import subprocess
import sys

from buoy_campaign.engine import FaultSpec, fly, RunSpec, RunSpecError
import numpy as np
import pytest


def short(example, **fields):
    return RunSpec(example('hold_at_depth.yaml'), time_limit=60.0, keep_trajectory=True,
                   **fields)


def test_the_same_seed_gives_the_same_result_and_another_seed_another(example):
    first, again = fly(short(example, seed=3)), fly(short(example, seed=3))
    other = fly(short(example, seed=4))
    assert first.events == again.events and first.measures.keys() == again.measures.keys()
    for key, value in first.measures.items():
        assert repr(value) == repr(again.measures[key]), key
    for key, values in first.trajectory.items():
        assert np.array_equal(values, again.trajectory[key]), key
    assert not np.array_equal(first.trajectory['depth'], other.trajectory['depth'])


def test_a_run_that_does_not_end_within_its_limit_is_lost(example):
    result = fly(short(example))
    assert result.outcome == 'lost' and result.trajectory['time'][-1] <= 60.0 + 0.1


@pytest.mark.parametrize('fields, named', [
    ({'faults': (FaultSpec('melt', 'hull', 'hold'),)},
     "faults[0].kind: unknown fault kind 'melt'"),
    ({'faults': (FaultSpec('leak', 'wing', 'hold'),)}, 'faults[0].target: leak does not apply'),
    ({'faults': (FaultSpec('leak', 'hull'),)}, 'faults[0]: give at least one of'),
    ({'faults': (FaultSpec('leak', 'hull', 'parking'),)}, 'faults[0].at_phase: unknown phase'),
    ({'faults': (FaultSpec('leak', 'hull', 'hold', duration=-1.0),)}, 'faults[0].duration'),
    ({'plant_overrides': {'vehicle.masss': 14.0}}, 'unknown key vehicle.masss'),
    ({'plant_overrides': {'environment.current': 9.0}}, 'environment.current = 9 is out of'),
    ({'seed': -1}, 'seed: must be an integer'),
])
def test_a_bad_spec_is_refused_naming_what_is_wrong(example, fields, named):
    with pytest.raises(RunSpecError) as error:
        fly(RunSpec(example('hold_at_depth.yaml'), **fields))
    assert named in str(error.value)


def test_a_bad_control_parameters_file_is_refused_naming_the_key(example, tmp_path):
    params = tmp_path / 'control.yaml'
    params.write_text('mission:\n  ros__parameters:\n    control_rat: 5.0\n')
    with pytest.raises(ValueError) as error:
        fly(RunSpec(example('hold_at_depth.yaml'), control_params_file=str(params)))
    assert str(params) in str(error.value) and 'mission.control_rat' in str(error.value)


def test_the_pure_engine_does_not_import_the_generated_messages():
    imported = subprocess.run(
        [sys.executable, '-c', 'import sys, buoy_campaign.engine; '
         'print(sorted(m for m in sys.modules if m.split(".")[0] in ("buoy_msgs", "rclpy")))'],
        capture_output=True, text=True, check=True)
    assert imported.stdout.strip() == '[]'
