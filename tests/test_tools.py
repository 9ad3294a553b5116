"""The developer tools behind ``./buoy test`` and ``./buoy bench`` (tools/, not installed)."""
import importlib.util
import pathlib
import sys

REPO = pathlib.Path(__file__).resolve().parents[1]


def test_a_test_run_that_collects_nothing_fails(processes):
    run = processes.start(
        [
            sys.executable,
            str(REPO / 'tools/test_runner.py'),
            '-q',
            '-p',
            'no:randomly',
            'tests/test_tools.py',
            '-k',
            'no_test_has_this_name',
        ],
        name='runner',
    )
    assert processes.exit_status(run, 120) == 1, processes.output(run)
    assert 'no test was collected: that is a failure' in processes.output(run)


def test_bench_names_an_unknown_benchmark_and_the_available_ones(processes):
    run = processes.start(
        [sys.executable, str(REPO / 'tools/bench.py'), 'no_such_bench'], name='bench'
    )
    assert processes.exit_status(run, 60) == 2, processes.output(run)
    output = processes.output(run)
    assert 'unknown benchmark no_such_bench' in output and 'dynamics' in output


def test_the_robots_install_holds_no_developer_tool():
    assert importlib.util.find_spec('buoy_bringup.launcher') is not None
    for tool in ('test_runner', 'bench'):
        assert importlib.util.find_spec(f'buoy_bringup.{tool}') is None, tool
