"""``./buoy mission check``: the plan, the rehearsed timeline, warnings near a timeout."""
from buoy_campaign.rehearsal import main
import pytest

TIGHT = """name: tight-hold
water_depth: 10.0
limits:
  max_depth: 9.0
  mission_timeout: {timeout}
segments:
  - hold: {{depth: 2.0, duration: 60, dead_band: 0.3}}
"""


def check(capsys, *paths):
    with pytest.raises(SystemExit) as status:
        main([str(path) for path in paths])
    return status.value.code, capsys.readouterr()


def test_a_good_file_prints_its_plan_then_the_rehearsed_timeline(example, capsys):
    status, output = check(capsys, example('argo_cycle.yaml'))
    assert status == 0
    text = output.out
    assert text.index('expected duration') < text.index('rehearsal on the engine')
    for phase in ('descent', 'park', 'profile_descent', 'ascent', 'surface', 'complete'):
        assert f' {phase} ' in text
    assert 'outcome: complete' in text and 'energy' in text and 'warning' not in text


def test_a_timeout_within_a_fifth_of_the_prediction_is_a_warning(tmp_path, capsys):
    path = tmp_path / 'tight.yaml'
    path.write_text(TIGHT.format(timeout=100))
    status, output = check(capsys, path)
    assert status == 0
    assert 'warning: the mission is predicted to take' in output.out
    path.write_text(TIGHT.format(timeout=400))
    assert 'warning' not in check(capsys, path)[1].out


def test_a_bad_file_is_reported_and_not_rehearsed(example, capsys):
    bad = example('argo_cycle.yaml').replace('argo_cycle', 'no_such_mission')
    status, output = check(capsys, bad, example('argo_cycle.yaml'))
    assert status == 1
    assert 'cannot read' in output.err and output.out.count('rehearsal on the engine') == 1
