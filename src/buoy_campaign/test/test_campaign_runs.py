"""
Flying campaigns: one table for any number of workers, and each run alone again.

The same table for 1 and 2 workers and on a Dask cluster, ``--run N`` reproducing row N with
a bag, the outputs readable, a run that raises named with its rerun.
"""
import os

from buoy_campaign import cli
from buoy_campaign.outputs import read_results
from buoy_log.reader import BagReader
from buoy_log.summary import summarize
from buoy_model.energy import PowerModel
import pandas as pd
import pytest
import xarray as xr

CAMPAIGNS = os.path.join(os.path.dirname(__file__), 'campaigns')
TINY = os.path.join(CAMPAIGNS, 'tiny.yaml')


def fly(tmp_path, name, *args, campaign=TINY):
    out = tmp_path / name
    status = cli.main([campaign, '--out', str(out), *args])
    return status, out


@pytest.fixture(scope='module')
def serial(tmp_path_factory):
    """Fly the tiny campaign in this process, with trajectories; returns its directory."""
    status, out = fly(tmp_path_factory.mktemp('serial'), 'out', '--workers', '1',
                      '--trajectories')
    assert status == cli.EXIT_OK
    return out


def test_the_results_are_the_same_for_one_and_two_workers(serial, tmp_path):
    status, out = fly(tmp_path, 'two', '--workers', '2')
    assert status == cli.EXIT_OK
    assert (out / 'results.csv').read_bytes() == (serial / 'results.csv').read_bytes()


def test_the_results_are_the_same_on_a_dask_cluster(serial, tmp_path):
    from distributed import LocalCluster
    with LocalCluster(n_workers=2, processes=True, threads_per_worker=1,
                      dashboard_address=None) as cluster:
        status, out = fly(tmp_path, 'dask', '--dask', cluster.scheduler_address)
    assert status == cli.EXIT_OK
    assert (out / 'results.csv').read_bytes() == (serial / 'results.csv').read_bytes()


def test_the_outputs_exist_and_parse(serial):
    frame = read_results(serial)
    assert list(frame['run']) == list(range(6))
    assert set(frame['outcome']) <= {'complete', 'aborted', 'lost'}
    assert {'plant.environment.current', 'fault.kind', 'max_depth', 'energy_J'} <= set(frame)
    parquet = pd.read_parquet(serial / 'results.parquet')
    assert list(parquet['seed']) == list(frame['seed'])
    table = (serial / 'outcomes.txt').read_text()
    assert 'plant.environment.current' in table and 'fault.kind' in table
    for index in range(6):
        with xr.open_dataset(serial / 'trajectories' / f'run-{index:05d}.nc',
                             engine='scipy') as data:
            assert data['depth'].attrs['units'] == 'm'
            assert data['depth'].attrs['positive'] == 'down'
            assert data.attrs['run'] == index and data.attrs['Conventions'] == 'CF-1.8'
            assert float(data['depth'].max()) == pytest.approx(frame['max_depth'][index])
    for name in ('depth_envelopes', 'measures', 'outcomes'):
        assert (serial / 'plots' / f'{name}.png').read_bytes()[:4] == b'\x89PNG'


def test_run_n_alone_reproduces_its_row_and_writes_a_bag(serial, tmp_path):
    status, out = fly(tmp_path, 'run4', '--run', '4')
    assert status == cli.EXIT_OK
    alone, whole = read_results(out), read_results(serial)
    pd.testing.assert_frame_equal(alone, whole.iloc[[4]].reset_index(drop=True),
                                  check_dtype=False)
    reader = BagReader(out / 'bag')
    topics, _, _ = reader.topics()
    assert {'/plant/state', '/depth', '/imu/data', '/wing/state', '/ballast/state',
            '/mission/state', '/mission/events'} <= set(topics)
    assert topics['/mission/state'].type == 'buoy_msgs/msg/MissionState'
    assert not reader.problems
    # the bag's actuator states give the energy the engine integrated, by the same model
    energy = summarize(reader, power=PowerModel.load())['energy']
    assert energy['energy_J'] == pytest.approx(alone['energy_J'][0], rel=0.03)
    assert energy['energy_pump_J'] > 0.0 and energy['energy_servo_J'] > 0.0
    assert sum(value for key, value in energy.items() if key.startswith('energy_') and key not in (
        'energy_J', 'energy_pump_J', 'energy_servo_J', 'energy_hotel_J',
        'energy_per_cycle_J')) == pytest.approx(energy['energy_J'], abs=0.05)
    assert energy['cycles'] == 0 and energy['energy_per_cycle_J'] is None


def test_the_bag_of_a_run_aborted_at_the_surface_holds_its_abort(tmp_path):
    status, out = fly(tmp_path, 'surface', '--run', '0',
                      campaign=os.path.join(CAMPAIGNS, 'surface_leak.yaml'))
    assert status == cli.EXIT_OK
    row = read_results(out).iloc[0]
    assert (row['outcome'], row['cause']) == ('aborted', 'leak')
    aborts = summarize(BagReader(out / 'bag'))['aborts']
    assert [abort['cause'] for abort in aborts] == ['leak']


def test_a_run_that_raises_is_named_with_its_rerun(tmp_path, capsys):
    status, out = fly(tmp_path, 'bad', '--workers', '1',
                      campaign=os.path.join(CAMPAIGNS, 'one_bad_run.yaml'))
    assert status == cli.EXIT_RUN_FAILED
    frame = read_results(out)
    assert list(frame['outcome'] == 'error') == [False, False, False, True]
    assert 'wing.chord' in frame['cause'][3]
    err = capsys.readouterr().err
    assert 'FAILED run 3 (seed ' in err and 'plant.vehicle.span=0.5, plant.wing.chord=0.2' in err
    assert '--run 3' in err
    assert 'ParameterError' in (out / 'errors' / 'run-00003.txt').read_text()


def test_bad_arguments_and_files_exit_2(tmp_path, capsys):
    assert fly(tmp_path, 'x', '--run', '6')[0] == cli.EXIT_USAGE
    assert 'runs 0..5' in capsys.readouterr().err
    status, _ = fly(tmp_path, 'y', campaign=os.path.join(CAMPAIGNS, 'bad.yaml'))
    assert status == cli.EXIT_USAGE
    assert 'bad.yaml:2: runs:' in capsys.readouterr().err
